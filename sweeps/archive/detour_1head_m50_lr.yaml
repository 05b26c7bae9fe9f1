# The one-head recipe's M=50 fine-tune at half the learning rate. sweeps/archive/detour_1head_sizes.yaml's M=50 fine-tune
# (learning rate 2e-3, the recipe's) scored 98.26 % action accuracy on the test split, under issue 10's 98.5 % size
# goal, and its validation loss fell most while the learning rate decayed (16.6 after the warm-up, 7.4 at the end):
# the fine-tune may be undoing at the start what the M=30 weights carry. The last points fine-tune the same M=30 run
# (the first three points are detour_1head_sizes.yaml's, reused) with a peak learning rate of 1e-3, then 5e-4 (added
# after 1e-3 did better on validation), for the same 29 CPU-minutes. Chosen on the validation maps each run
# validates on as it trains (its last validation, the checkpoint it keeps).
# Run alone (the budget is minutes of both cores): spt sweep sweeps/archive/detour_1head_m50_lr.yaml   (about 32 minutes a point)
train: {task: nav, profile: cpu}
seeds: [0]
points:
  - {label: "M=15", map_size: 15, recipe: detour_1head, budget_minutes: 19}
  - {label: "M=30", map_size: 30, recipe: detour_1head, warmup_frac: 0.1, init_from: {point: "M=15"}}
  - {label: "M=50, learning rate 2e-3 (the recipe's)", map_size: 50, recipe: detour_1head, init_from: {point: "M=30"}}
  - {label: "M=50, learning rate 1e-3", map_size: 50, recipe: detour_1head, lr: 0.001, init_from: {point: "M=30"}}
  - {label: "M=50, learning rate 5e-4", map_size: 50, recipe: detour_1head, lr: 0.0005, init_from: {point: "M=30"}}
