# The fast goal: at least 99 % action and 90 % hard-cell accuracy on navigation M=15 from scratch within 20 minutes
# of training on 2 cores. The first two points train at the cpu profile's M=15 budget (70 000 maps x 2 epochs, one run
# using both cores): the lean recipe (the cpu profile's earlier Table 1 run, reused) and the `local` recipe (the lean
# one with the fixed 2-D ALiBi attention bias, sweeps/attn_bias_levers.yaml; the cpu profile's Table 1 run since).
# The third turns the benchmark's fastest model lever (2 heads of dimension 32, about 1.26x per step: spt bench train,
# lever heads_2) into maps: the `local2` recipe (the local one with 2 heads) for a budget of 18 CPU-minutes per core
# (two threads, validation included; about 19 minutes on the clock, which ran 7 % ahead of a core's CPU time in the
# local point's run) over the whole 100 000-map training split, validated 8 times at even fractions of the budget.
# Every point is chosen on the same 1 000 validation maps. The models chapter takes the point a validation choice
# takes, together with the curriculum sweep's, and scores it on the test split.
# Run alone (its minutes are the goal): spt sweep sweeps/fast_goal.yaml   (about 20 minutes a point on 2 cores)
train: {task: nav, map_size: 15, profile: cpu}
seeds: [0]
points:
  - {label: "the lean recipe", recipe: lean}
  - {label: "the local recipe: the lean recipe + 2-D ALiBi attention bias", recipe: local}
  - {label: "the local2 recipe (the local one with 2 heads of dimension 32), 18 CPU-minutes on 2 cores", recipe: local2, budget_minutes: 18, threads: 2, train_maps: 0, epochs: 2}
