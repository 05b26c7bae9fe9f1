# Claim 2's mazes under Claim 1's protocol: GPPN-style mazes M=15, where the obstacle-blind heuristic fails;
# every planner 40 CPU-minutes of one core from scratch (one thread per run, process CPU time, validation included),
# on the same cpu-profile training mazes, validated 8 times on the first 500 validation mazes, the best checkpoint
# scored on the maze test split; 3 seeds each. Each planner under the configuration the protocol gives it at
# navigation M=15 (sweeps/protocol_table1.yaml): SPT its profile recipe (detour_2head), VIN q10 lr3e-3 and GPPN 64
# fb1 K20 F5, the baselines' arms chosen on validation by protocol_nav15 over 3 seeds; no planner is re-tuned on mazes, so all three had the same tuning effort.
# Replaces the 5 and 15 CPU-minute maze sweeps (matched_maze15, matched_maze15_long: SPT under retired recipes) as
# Claim 2's evidence once it has run; those stay readable as history. `epochs` only caps the data.
# Run: spt sweep --workers 2 sweeps/protocol_maze15.yaml   (9 runs x 40 CPU-minutes: about 3 hours on 2 cores,
# resumable; writes data/sweeps/protocol_maze15.csv)
train: {task: maze, map_size: 15, profile: cpu}
seeds: [0, 1, 2]
points:
  - {label: SPT, model: spt, recipe: detour_2head, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 4, val_maps: 500}
  - {label: VIN, model: vin, hidden: 150, q_channels: 10, lr: 0.003, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: GPPN, model: gppn, hidden: 64, forget_bias: 1.0, iterations: 20, kernel: 5, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
