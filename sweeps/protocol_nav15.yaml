# Claim 1's protocol at navigation M=15 (issue 36): every planner from scratch for the same 40 CPU-minutes of one
# core (one thread per run, process CPU time, validation included), on the cpu profile's 100 000 training maps,
# validated on the first 500 validation maps 8 times at even fractions of the budget, the best of those checkpoints
# scored on the test split; 3 seeds each. SPT trains under the profile's recipe (detour_2head); VIN and GPPN get the
# points sweeps/tune_baselines_nav15.yaml chooses on validation (added here when that sweep is done), so that every
# planner has had a tuning sweep at this budget. `epochs` only caps the data a run could reach: the budget ends
# every run first.
# Run: spt sweep --workers 2 sweeps/protocol_nav15.yaml   (40 CPU-minutes a run, two at a time; resumable)
train: {task: nav, map_size: 15, profile: cpu}
seeds: [0, 1, 2]
points:
  - {label: SPT, model: spt, recipe: detour_2head, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 4, val_maps: 500}
