# Claim 1 at matched compute, navigation M=30. No planner learns M=30 from scratch in minutes on 2 cores, so each
# planner continues from its own matched navigation M=15 run (sweeps/matched_nav15.yaml, same seed: 10 CPU-minutes
# of one core, reused from the store) for 10 more CPU-minutes at M=30: 20 CPU-minutes each in all, stated and
# counted as such. One thread per run, process CPU time, validation included, two runs at a time on two cores; the
# same cpu-profile training maps; validated 8 times on the first 200 validation maps, the best of those
# checkpoints scored on the test split; three seeds each. Each planner keeps its recipe and cpu-profile size.
# Run: spt sweep --workers 2 sweeps/matched_nav30.yaml   (about 35 minutes on 2 cores once matched_nav15 is stored;
# writes data/sweeps/matched_nav30.csv)
train: {task: nav, map_size: 30, profile: cpu}
seeds: [0, 1, 2]
points:
  - {label: SPT M=15, model: spt, recipe: local, map_size: 15, budget_minutes: 10, threads: 1, train_maps: 0, epochs: 1, val_maps: 500}
  - {label: VIN M=15, model: vin, map_size: 15, budget_minutes: 10, threads: 1, train_maps: 0, epochs: 6, val_maps: 500}
  - {label: GPPN M=15, model: gppn, map_size: 15, budget_minutes: 10, threads: 1, train_maps: 0, epochs: 1, val_maps: 500}
  - {label: SPT, model: spt, recipe: local, init_from: {point: SPT M=15}, budget_minutes: 10, threads: 1, train_maps: 0, epochs: 1, val_maps: 200}
  - {label: VIN, model: vin, init_from: {point: VIN M=15}, budget_minutes: 10, threads: 1, train_maps: 0, epochs: 3, val_maps: 200}
  - {label: GPPN, model: gppn, init_from: {point: GPPN M=15}, budget_minutes: 10, threads: 1, train_maps: 0, epochs: 1, val_maps: 200}
