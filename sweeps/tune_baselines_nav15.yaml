# Claim 1's protocol, step 1: a validation-only tuning sweep for each baseline at the per-run budget the comparison
# uses (40 CPU-minutes of one core from scratch at navigation M=15, one thread per run, validated on the first 500
# validation maps 8 times at even fractions of the budget). Eight points per baseline, seed 0: the authors' recipe
# (GPPN's code: RMSprop lr 1e-3, eps 1e-6, batch 32, clip 40; VIN 150 hidden and 600 Q-maps, K 30, F 3; GPPN an LSTM
# of 150, K 30, F 11) and its levers: width, learning rate, K and F, and for GPPN the LSTM's forget-gate bias at
# initialisation (at PyTorch's 0 the map washes out of the state over K steps: the output is the same at every cell
# of a torus and no gradient reaches the input; spt.training.checks). The choice reads validation hard-cell accuracy;
# the best two points of each baseline then train 3 seeds (sweeps/tune_baselines_nav15_seeds.yaml).
# `epochs` only caps the data a run could reach: the budget ends every run first.
# Run: spt sweep --workers 2 sweeps/tune_baselines_nav15.yaml   (16 runs x 40 CPU-minutes: about 5.5 hours on 2 cores,
# resumable across sittings; writes data/sweeps/tune_baselines_nav15.csv)
train: {task: nav, map_size: 15, profile: cpu}
points:
  - {label: GPPN authors, model: gppn, hidden: 150, forget_bias: 0.0, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: VIN authors, model: vin, hidden: 150, q_channels: 600, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: GPPN 150 fb1, model: gppn, hidden: 150, forget_bias: 1.0, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: VIN q10, model: vin, hidden: 150, q_channels: 10, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: GPPN 64 fb1, model: gppn, hidden: 64, forget_bias: 1.0, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: VIN q10 lr3e-3, model: vin, hidden: 150, q_channels: 10, lr: 0.003, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: GPPN 64 fb1 lr3e-3, model: gppn, hidden: 64, forget_bias: 1.0, lr: 0.003, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: VIN q40 lr3e-3, model: vin, hidden: 150, q_channels: 40, lr: 0.003, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: GPPN 64 fb3, model: gppn, hidden: 64, forget_bias: 3.0, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: VIN q10 lr1e-2, model: vin, hidden: 150, q_channels: 10, lr: 0.01, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: GPPN 150 fb1 K20 F9, model: gppn, hidden: 150, forget_bias: 1.0, iterations: 20, kernel: 9, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: VIN q10 F5 lr3e-3, model: vin, hidden: 150, q_channels: 10, kernel: 5, lr: 0.003, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: GPPN 64 fb1 K20 F5, model: gppn, hidden: 64, forget_bias: 1.0, iterations: 20, kernel: 5, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: VIN q10 K20 lr3e-3, model: vin, hidden: 150, q_channels: 10, iterations: 20, lr: 0.003, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: GPPN 64 fb1 lr3e-4, model: gppn, hidden: 64, forget_bias: 1.0, lr: 0.0003, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: VIN q150 lr1e-3, model: vin, hidden: 150, q_channels: 150, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
