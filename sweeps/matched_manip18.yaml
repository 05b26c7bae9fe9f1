# Claim 1 at matched compute, manipulation M=18: SPT, VIN and GPPN each trained for the same 5 CPU-minutes
# of one core (one thread per run, process CPU time, validation included; two runs at a time on two
# cores) on the same cpu-profile training maps,
# validated on the same first 500 validation maps 8 times at even fractions of the budget, the best of
# those checkpoints scored on the test split; three seeds each. Each planner keeps its own recipe and the
# cpu profile's model size (SPT detour_2head, the cpu profile's recipe; VIN 10 Q channels, GPPN 64 hidden, both with the GPPN code's recipe).
# Until 2026-12-18 SPT trained here with the local recipe (lean plus the 2-D attention bias); those runs stay in the store.
# SPT trains from scratch (init_from "": the profile's M=18 cell is from scratch too).
# `epochs` only caps the data a run could reach: the budget ends every run first.
# Run: spt sweep --workers 2 sweeps/matched_manip18.yaml   (about 30 minutes on 2 cores; writes data/sweeps/matched_manip18.csv)
# SPT warms its learning rate up over the first tenth of its budget (warmup_frac 0.1): its recipe's 300-step
# warm-up took between a third and all of a budget of minutes in the first sitting (the results chapter shows the share).
train: {task: manip, map_size: 18, profile: cpu}
seeds: [0, 1, 2]
points:
  - {label: SPT, model: spt, recipe: detour_2head, init_from: "", warmup_frac: 0.1, budget_minutes: 5, threads: 1, train_maps: 0, epochs: 1, val_maps: 500}
  - {label: VIN, model: vin, budget_minutes: 5, threads: 1, train_maps: 0, epochs: 2, val_maps: 500}
  - {label: GPPN, model: gppn, budget_minutes: 5, threads: 1, train_maps: 0, epochs: 1, val_maps: 500}
