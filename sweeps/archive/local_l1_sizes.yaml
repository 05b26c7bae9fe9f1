# The cpu profile's SPT cells across navigation sizes before the detour recipe replaced them: the local_l1 recipe at
# nav M=15 from scratch on 70 000 maps x 2 epochs (the fast-goal sweep's third point; about 40 minutes in its
# sitting), fine-tuned for 29 CPU-minutes at M=30 and again at M=50. The runs are stored; the models chapter shows
# the chain beside the detour recipe's, which the profile trains now (sweeps/archive/detour_sizes.yaml).
# Run alone (the budgets are CPU-minutes of both cores): spt sweep sweeps/archive/local_l1_sizes.yaml   (about 40 + 30 + 30 minutes)
train: {task: nav, profile: cpu}
seeds: [0]
points:
  - {label: "M=15", map_size: 15, recipe: local, attn_bias: alibi_l1}
  - {label: "M=30", map_size: 30, recipe: local_l1, init_from: {point: "M=15"}}
  - {label: "M=50", map_size: 50, recipe: local_l1, init_from: {point: "M=30"}}
