# SPT here trains with the lean recipe, the cpu profile's when this sweep ran; the 15-minute sweep
# (sweeps/matched_maze15_long.yaml) trains it with local_l1, the profile's recipe since.
# Claim 2's harder family: GPPN-style mazes M=15, where the obstacle-blind heuristic fails. As in the
# matched-compute sweeps of Claim 1, SPT, VIN and GPPN each trained for the same 5 CPU-minutes
# of one core (one thread per run, process CPU time, validation included; two runs at a time on two
# cores) on the same cpu-profile training maps,
# validated on the same first 500 validation maps 8 times at even fractions of the budget, the best of
# those checkpoints scored on the test split; three seeds each. Each planner keeps its own recipe and the
# cpu profile's model size (SPT lean; VIN 10 Q channels, GPPN 64 hidden, both with the GPPN code's recipe).
# `epochs` only caps the data a run could reach: the budget ends every run first.
# Run: spt sweep --workers 2 sweeps/matched_maze15.yaml   (about 30 minutes on 2 cores; writes data/sweeps/matched_maze15.csv)
train: {task: maze, map_size: 15, profile: cpu}
seeds: [0, 1, 2]
points:
  - {label: SPT, model: spt, recipe: lean, budget_minutes: 5, threads: 1, train_maps: 0, epochs: 1, val_maps: 500}
  - {label: VIN, model: vin, q_channels: 10, budget_minutes: 5, threads: 1, train_maps: 0, epochs: 4, val_maps: 500}
  - {label: GPPN, model: gppn, hidden: 64, budget_minutes: 5, threads: 1, train_maps: 0, epochs: 1, val_maps: 500}
