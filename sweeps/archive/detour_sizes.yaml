# The detour recipe across map sizes, as the cpu profile's SPT cells go: navigation M=15 from scratch to the
# fast goal's 19-minute budget (sweeps/archive/fast_goal.yaml's sixth point, reused), then fine-tuned for 29 CPU-minutes at
# M=30 and again at M=50, each from the size below (the cpu profile's fine-tune sizing; both warm up over a tenth of
# their budget). These runs are the cpu profile's SPT navigation cells since the detour recipe became its recipe
# (spt/config.py gives the same configurations); the models chapter scores the M=15 run unchanged and each fine-tune
# on the larger settings' test splits.
# Run alone (the budgets are CPU-minutes of both cores): spt sweep sweeps/archive/detour_sizes.yaml   (about 20 + 30 + 30 minutes)
train: {task: nav, profile: cpu}
seeds: [0]
points:
  - {label: "M=15", map_size: 15, recipe: detour, budget_minutes: 19}
  - {label: "M=30", map_size: 30, recipe: detour, warmup_frac: 0.1, init_from: {point: "M=15"}}
  - {label: "M=50", map_size: 50, recipe: detour, init_from: {point: "M=30"}}
