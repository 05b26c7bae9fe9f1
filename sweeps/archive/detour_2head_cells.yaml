# The detour_2head recipe's navigation cells, under the recipe's name, as the cpu profile trains them: M=15 from scratch
# to the fast goal's 19 minutes, then 29 CPU-minutes at M=30 (a tenth of it warmup) and at M=50, each from the size
# below. sweeps/archive/detour_2head_sizes.yaml trained the same configuration under the detour recipe's name with heads 2
# (names include the recipe), so this is a second sitting of it; should the recipe become the cpu profile's, these
# runs are its navigation cells (config.RECIPE_PER_SETTING sizes them).
# Run alone (the budgets are minutes of both cores): spt sweep sweeps/archive/detour_2head_cells.yaml   (about 20 + 30 + 30 minutes)
train: {task: nav, profile: cpu}
seeds: [0]
points:
  - {label: "M=15", map_size: 15, recipe: detour_2head}
  - {label: "M=30", map_size: 30, recipe: detour_2head, init_from: {point: "M=15"}}
  - {label: "M=50", map_size: 50, recipe: detour_2head, init_from: {point: "M=30"}}
