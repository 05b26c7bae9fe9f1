# The detour recipe's learning rate at the fast goal's 19-minute budget (navigation M=15 from scratch, one run on
# both cores): 2e-3 (the recipe's) against 3e-3. Seed 0 of each is a fast_goal.yaml point (its sixth and seventh),
# trained in different sittings, the second about 1.5x faster in maps per second; the later seeds of both points
# train one after the other in one sitting, so that they are compared at about the same speed.
# Chosen on the same 1 000 validation maps as the fast goal.
# Run alone (the budgets are minutes of both cores): spt sweep sweeps/archive/detour_lr.yaml   (about 20 minutes a run)
train: {task: nav, map_size: 15, profile: cpu}
seeds: [0, 1]
points:
  - {label: "learning rate 2e-3 (the detour recipe's)", recipe: detour, budget_minutes: 19}
  - {label: "learning rate 3e-3", recipe: detour, lr: 0.003, budget_minutes: 19}
