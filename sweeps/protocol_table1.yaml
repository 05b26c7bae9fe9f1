# Claim 1's protocol across Table 1: the three planners at every setting, 3 seeds each, every run one
# thread and one budget of CPU time per setting, validation included: 40 CPU-minutes from scratch at navigation M=15
# and manipulation M=18, 30 more per fine-tuned size (navigation M=30 from the same seed's M=15 run, M=50 from its
# M=30 run, manipulation M=36 from its M=18 run), so a fine-tuned cell's budget counts its earlier stages.
# The navigation M=15 points are sweeps/protocol_nav15.yaml's (same configurations: the same runs, reused from the
# store). The baselines' arms are the protocol's finished choice on validation hard-cell accuracy over 3 seeds
# (spt.report.protocol.protocol_choice): VIN q10 lr3e-3 (over VIN q10, the tuning sweep's seed-0 winner, by 0.2 of
# a point) and GPPN 64 fb1 K20 F5.
# Each planner keeps its cpu-profile size per setting (spt/recipes.py); SPT its profile recipe (detour_2head), with
# the profile's batch and warm-up at M=30 and M=50. GPPN's iterations scale with the map as its tuned point's do at
# M=15 (K = 20 = 4M/3: 24 at M=18, 40 at M=30, 48 at M=36, 67 at M=50; a path across a larger map needs more steps);
# VIN keeps its default K = 2M. Validated 8 times (4 at M=50) on the profile's validation maps,
# the best checkpoint scored on the setting's test split. `epochs` only caps the data: the budget ends every run first.
# Run: spt sweep --workers 2 sweeps/protocol_table1.yaml   (36 new runs, about 1 150 CPU-minutes: some 10 hours on
# 2 cores, resumable across sittings; writes data/sweeps/protocol_table1.csv)
train: {profile: cpu}
seeds: [0, 1, 2]
points:
  # navigation M=15, from scratch (the runs of sweeps/protocol_nav15.yaml)
  - {label: SPT nav15, model: spt, task: nav, map_size: 15, recipe: detour_2head, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 4, val_maps: 500}
  - {label: VIN nav15, model: vin, task: nav, map_size: 15, hidden: 150, q_channels: 10, lr: 0.003, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: GPPN nav15, model: gppn, task: nav, map_size: 15, hidden: 64, forget_bias: 1.0, iterations: 20, kernel: 5, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  # navigation M=30, fine-tuned 30 CPU-minutes from the M=15 run of the same planner and seed
  - {label: SPT nav30, model: spt, task: nav, map_size: 30, recipe: detour_2head, init_from: {point: SPT nav15}, batch_size: 16, warmup_frac: 0.1, budget_minutes: 30, threads: 1, train_maps: 0, epochs: 4, val_maps: 200}
  - {label: VIN nav30, model: vin, task: nav, map_size: 30, hidden: 150, q_channels: 10, lr: 0.003, init_from: {point: VIN nav15}, budget_minutes: 30, threads: 1, train_maps: 0, epochs: 30, val_maps: 200}
  - {label: GPPN nav30, model: gppn, task: nav, map_size: 30, hidden: 64, forget_bias: 1.0, iterations: 40, kernel: 5, init_from: {point: GPPN nav15}, budget_minutes: 30, threads: 1, train_maps: 0, epochs: 30, val_maps: 200}
  # navigation M=50, fine-tuned 30 CPU-minutes from the M=30 run
  - {label: SPT nav50, model: spt, task: nav, map_size: 50, recipe: detour_2head, init_from: {point: SPT nav30}, batch_size: 8, warmup_frac: 0.1, budget_evals: 4, budget_minutes: 30, threads: 1, train_maps: 0, epochs: 4, val_maps: 100}
  - {label: VIN nav50, model: vin, task: nav, map_size: 50, hidden: 150, q_channels: 10, lr: 0.003, init_from: {point: VIN nav30}, budget_evals: 4, budget_minutes: 30, threads: 1, train_maps: 0, epochs: 30, val_maps: 100}
  - {label: GPPN nav50, model: gppn, task: nav, map_size: 50, hidden: 64, forget_bias: 1.0, iterations: 67, kernel: 5, init_from: {point: GPPN nav30}, budget_evals: 4, budget_minutes: 30, threads: 1, train_maps: 0, epochs: 30, val_maps: 100}
  # manipulation M=18, from scratch
  - {label: SPT manip18, model: spt, task: manip, map_size: 18, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 4, val_maps: 500}
  - {label: VIN manip18, model: vin, task: manip, map_size: 18, hidden: 150, q_channels: 10, lr: 0.003, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: GPPN manip18, model: gppn, task: manip, map_size: 18, hidden: 64, forget_bias: 1.0, iterations: 24, kernel: 5, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  # manipulation M=36, fine-tuned 30 CPU-minutes from the M=18 run
  - {label: SPT manip36, model: spt, task: manip, map_size: 36, init_from: {point: SPT manip18}, batch_size: 8, budget_minutes: 30, threads: 1, train_maps: 0, epochs: 4, val_maps: 100}
  - {label: VIN manip36, model: vin, task: manip, map_size: 36, hidden: 150, q_channels: 10, lr: 0.003, init_from: {point: VIN manip18}, budget_minutes: 30, threads: 1, train_maps: 0, epochs: 30, val_maps: 100}
  - {label: GPPN manip36, model: gppn, task: manip, map_size: 36, hidden: 64, forget_bias: 1.0, iterations: 48, kernel: 5, init_from: {point: GPPN manip18}, budget_minutes: 30, threads: 1, train_maps: 0, epochs: 30, val_maps: 100}
