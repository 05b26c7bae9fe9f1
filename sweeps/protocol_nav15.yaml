# Claim 1's protocol at navigation M=15: every planner from scratch for the same 40 CPU-minutes of one
# core (one thread per run, process CPU time, validation included), on the cpu profile's 100 000 training maps,
# validated on the first 500 validation maps 8 times at even fractions of the budget, the best of those checkpoints
# scored on the test split; 3 seeds each. SPT trains under the profile's recipe (detour_2head); VIN and GPPN get the
# best two points of sweeps/tune_baselines_nav15.yaml on validation (their runs are that sweep's seed 0 and
# sweeps/tune_baselines_nav15_seeds.yaml's seeds 1 and 2: the same runs), so that every planner has had a tuning
# sweep at this budget; the comparison takes each baseline's better point on validation over its seeds. `epochs` only caps the data a run could reach: the budget ends
# every run first.
# Run: spt sweep --workers 2 sweeps/protocol_nav15.yaml   (40 CPU-minutes a run, two at a time; resumable)
train: {task: nav, map_size: 15, profile: cpu}
seeds: [0, 1, 2]
points:
  - {label: SPT, model: spt, recipe: detour_2head, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 4, val_maps: 500}
  - {label: GPPN 64 fb1 K20 F5, model: gppn, hidden: 64, forget_bias: 1.0, iterations: 20, kernel: 5, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: GPPN 150 fb1 K20 F9, model: gppn, hidden: 150, forget_bias: 1.0, iterations: 20, kernel: 9, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: VIN q10, model: vin, hidden: 150, q_channels: 10, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: VIN q10 lr3e-3, model: vin, hidden: 150, q_channels: 10, lr: 0.003, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
