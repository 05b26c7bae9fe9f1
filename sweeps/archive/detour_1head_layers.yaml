# Two slopes at one head's cost. One head cannot both stay local at M=15 and reach across M=50
# (sweeps/archive/detour_1head_reach.yaml); two heads with the slopes 1 and 1/16 can (sweeps/archive/detour_2head_sizes.yaml) but
# measure 0.48 of the fp32 matmul peak in the training benchmark against one head's 0.59: the fused CPU attention
# kernel's cost grows with the head count at a fixed width. Here the one head takes the two slopes in turn over the
# layers (attn_bias alibi_l1_layers: slope 1 in layers 1, 3 and 5, 1/16 in layers 2 and 4; the detour_layers
# recipe), so every layer computes as one head does. The chain trains as the profile's cells would under that recipe
# (its sizing is in config.RECIPE_PER_SETTING): M=15 from scratch to the fast goal's 19 minutes, then 29 CPU-minutes
# at M=30 and at M=50, each from the size below, M=30 with a tenth of its budget as warmup and M=50 at the learning
# rate the one-head fine-tune chose on validation (1e-3, sweeps/archive/detour_1head_m50_lr.yaml). Should the recipe become
# the cpu profile's, these runs are its navigation cells.
# Run alone (the budgets are minutes of both cores): spt sweep sweeps/archive/detour_1head_layers.yaml   (about 20 + 30 + 30 minutes)
train: {task: nav, profile: cpu}
seeds: [0]
points:
  - {label: "M=15", map_size: 15, recipe: detour_layers}
  - {label: "M=30", map_size: 30, recipe: detour_layers, init_from: {point: "M=15"}}
  - {label: "M=50", map_size: 50, recipe: detour_layers, init_from: {point: "M=30"}}
