# Two heads under the detour recipe across sizes, as the cpu profile's navigation cells train (M=15 from scratch to
# the fast goal's 19 minutes, then 29 CPU-minutes at M=30 and at M=50, each from the size below). The reach sweeps
# (sweeps/archive/detour_1head_reach.yaml) found that one head cannot both stay local at M=15 and reach across M=50: a gentler
# slope or a far kernel buys action accuracy at M=50 and loses the hard cells. Two heads have the slopes 1 and 1/16,
# one of each; the training benchmark measures them at 0.48 of the fp32 matmul peak (one head 0.59, four 0.42).
# Run alone (the budgets are minutes of both cores): spt sweep sweeps/archive/detour_2head_sizes.yaml   (about 20 + 30 + 30 minutes)
train: {task: nav, profile: cpu}
seeds: [0]
points:
  - {label: "M=15", map_size: 15, recipe: detour, heads: 2}
  - {label: "M=30", map_size: 30, recipe: detour, heads: 2, init_from: {point: "M=15"}}
  - {label: "M=50", map_size: 50, recipe: detour, heads: 2, init_from: {point: "M=30"}}
