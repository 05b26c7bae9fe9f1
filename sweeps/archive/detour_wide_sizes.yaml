# Two heads, with a wider feed-forward. Two heads under the detour recipe meet every accuracy goal across sizes
# (sweeps/archive/detour_2head_sizes.yaml: 99.69 / 91.91 at M=15 in 16.8 minutes, 99.16 / 82.03 at M=30, 98.60 / 64.64 at M=50)
# but the training benchmark measures them at 0.48 of the fp32 matmul peak, under the goal of 0.5; one head over the
# layers instead (sweeps/archive/detour_1head_layers.yaml) lost the hard cells at M=15. The detour_wide recipe keeps the two
# heads and doubles the feed-forward (512): more of each step in larger products (the training benchmark's
# heads_2_ff_512 lever measures the fraction of the peak it reaches), fewer maps/s at M=15, less change at M=50 where
# attention dominates. The chain trains as the profile's cells would under that recipe (config.RECIPE_PER_SETTING): M=15 from
# scratch to the fast goal's 19 minutes, then 29 CPU-minutes at M=30 (a tenth of it warmup) and at M=50, each from the
# size below. Should the recipe become the cpu profile's, these runs are its navigation cells.
# Run alone (the budgets are minutes of both cores): spt sweep sweeps/archive/detour_wide_sizes.yaml   (about 20 + 30 + 30 minutes)
train: {task: nav, profile: cpu}
seeds: [0]
points:
  - {label: "M=15", map_size: 15, recipe: detour_wide}
  - {label: "M=30", map_size: 30, recipe: detour_wide, init_from: {point: "M=15"}}
  - {label: "M=50", map_size: 50, recipe: detour_wide, init_from: {point: "M=30"}}
