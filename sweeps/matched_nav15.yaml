# Claim 1 at matched compute, navigation M=15: SPT, VIN and GPPN each trained for the same 10 CPU-minutes
# of one core (one thread per run, process CPU time, validation included; two runs at a time on two
# cores) on the same cpu-profile training maps,
# validated on the same first 500 validation maps 8 times at even fractions of the budget, the best of
# those checkpoints scored on the test split; three seeds each. Each planner keeps its own recipe and the
# cpu profile's model size (SPT local, the cpu profile's recipe when the sweep ran: lean plus the 2-D attention bias; VIN 10 Q channels, GPPN 64 hidden, both with the GPPN code's recipe).
# `epochs` only caps the data a run could reach: the budget ends every run first. Why 10 minutes: at 5
# minutes of one core, SPT under the lean recipe scored its first two seeds at the obstacle-blind heuristic (about 97.7 %).
# Run: spt sweep --workers 2 sweeps/matched_nav15.yaml   (about 50 minutes on 2 cores; writes data/sweeps/matched_nav15.csv)
train: {task: nav, map_size: 15, profile: cpu}
seeds: [0, 1, 2]
points:
  - {label: SPT, model: spt, recipe: local, budget_minutes: 10, threads: 1, train_maps: 0, epochs: 1, val_maps: 500}
  - {label: VIN, model: vin, budget_minutes: 10, threads: 1, train_maps: 0, epochs: 6, val_maps: 500}
  - {label: GPPN, model: gppn, budget_minutes: 10, threads: 1, train_maps: 0, epochs: 1, val_maps: 500}
