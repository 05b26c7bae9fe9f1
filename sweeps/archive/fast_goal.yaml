# The fast goal: at least 99 % action and 90 % hard-cell accuracy on navigation M=15 from scratch within 20 minutes
# of training on 2 cores. Every point is one run using both cores, chosen on the same 1 000 validation maps. The
# first two train at the cpu profile's M=15 budget (70 000 maps x 2 epochs): the lean recipe (the cpu profile's
# earlier Table 1 run, reused) and the `local` recipe (the lean one with the fixed 2-D ALiBi attention bias,
# sweeps/archive/attn_bias_levers.yaml; the cpu profile's Table 1 run since). The next two take the levers that beat the
# local recipe on validation in sweeps/archive/bias_shape_levers.yaml: the unit-step distance in the bias alone, on the same
# maps; and the `local2` recipe, the unit-step distance with 2 heads of dimension 32 (about 1.26x per step: spt
# bench train, lever heads_2), on 80 000 maps x 2 epochs, 14 % more maps in about 10 % fewer minutes.
# A budget in CPU-minutes would buy a different number of maps in each sitting (one core's matmul speed, as the runs
# of a single sitting recorded it, ranged 47-90 GFLOP/s), so each point is sized in maps, and its minutes, with the
# core speed the run recorded, say how fast its sitting was.
# The fifth point sizes the run in minutes instead: local_l1 (the third point's fields) trained to a budget of 19
# CPU-minutes of the 2 cores, so that its cosine schedule ends within the goal's 20 minutes (the third point, at 20
# minutes, was half-way through its schedule); the maps it sees depend on its sitting, and it records them.
# The sixth point is the fifth with the detour output (output_scale goal_l1, sweeps/archive/detour_levers.yaml): the
# network predicts only what obstacles add to each cell's unit-step distance to the goal (the cpu profile's cell).
# The seventh is the sixth with learning rate 3e-3 instead of 2e-3: an untrained detour model already starts at the
# obstacle-blind solution, and a 19-minute cosine schedule spends most of its steps below its peak rate.
# The eighth is the sixth with 1 head of dimension 64 instead of 4 of dimension 16: about 1.5x the maps per
# CPU-second (spt bench train, lever heads_1), and as accurate per map as 4 heads at M=15 and unchanged at M=30 and
# M=50 in sweeps/archive/detour_heads.yaml; to the same 19-minute budget it sees about half as many maps again.
# The models chapter takes the point a validation choice takes, together with the curriculum sweep's, and scores it
# on the test split.
# Run alone (its minutes are the goal): spt sweep sweeps/archive/fast_goal.yaml   (about 20 minutes a point on 2 cores)
train: {task: nav, map_size: 15, profile: cpu}
seeds: [0]
points:
  - {label: "the lean recipe", recipe: lean}
  - {label: "the local recipe: the lean recipe + 2-D ALiBi attention bias", recipe: local}
  - {label: "the local recipe with the unit-step distance in the bias", recipe: local, attn_bias: alibi_l1}
  - {label: "the local2 recipe: unit-step distance and 2 heads of dimension 32, 80 000 maps x 2 epochs", recipe: local2, train_maps: 80000, epochs: 2}
  - {label: "the local_l1 recipe to a 19-minute budget (its cosine schedule ends within the goal)", recipe: local_l1, budget_minutes: 19}
  - {label: "the detour recipe (local_l1 predicting the detour beyond the unit-step distance) to a 19-minute budget", recipe: detour, budget_minutes: 19}
  - {label: "the detour recipe with learning rate 3e-3 to a 19-minute budget", recipe: detour, lr: 0.003, budget_minutes: 19}
  - {label: "the detour recipe with 1 head of dimension 64 to a 19-minute budget", recipe: detour, heads: 1, budget_minutes: 19}
