# The detour_1head recipe (the detour recipe with 1 head of dimension 64) across map sizes, as the cpu profile's SPT
# navigation cells go: M=15 from scratch to the fast goal's 19-minute budget, then fine-tuned for 29 CPU-minutes at
# M=30 and again at M=50, each from the size below (both warm up over a tenth of their budget), as
# sweeps/archive/detour_sizes.yaml trains the 4-head detour recipe. Its M=15 run has the fields of sweeps/archive/fast_goal.yaml's
# eighth point under the new recipe's name: the same configuration and seed in another sitting.
# Run alone (the budgets are minutes of both cores): spt sweep sweeps/archive/detour_1head_sizes.yaml   (about 20 + 30 + 30 minutes)
train: {task: nav, profile: cpu}
seeds: [0]
points:
  - {label: "M=15", map_size: 15, recipe: detour_1head, budget_minutes: 19}
  - {label: "M=30", map_size: 30, recipe: detour_1head, warmup_frac: 0.1, init_from: {point: "M=15"}}
  - {label: "M=50", map_size: 50, recipe: detour_1head, init_from: {point: "M=30"}}
