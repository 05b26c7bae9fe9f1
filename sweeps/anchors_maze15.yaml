# The baselines against their authors' own anchors: GPPN's repository reports %Opt 99.7 (GPPN) and 92.6
# (VIN) on 15x15 mazes after 30 epochs of 100 000 mazes. Here each baseline trains on GPPN-style mazes at M=15
# (`--task maze`, 100 000 training mazes) for 60 CPU-minutes of one core under the authors' recipe (GPPN's code:
# RMSprop lr 1e-3, eps 1e-6, batch 32, clip 40; VIN 150 hidden and 600 Q-maps, K 30, F 3; GPPN an LSTM of 150,
# K 30, F 11), GPPN also with the forget-gate bias that keeps the map in its state (forget_bias 1); validated on the
# first 500 validation mazes 8 times, the learning curves on a CPU-minute axis say at what budget the trend would
# reach the anchors if the runs do not. `epochs` only caps the data: the budget ends every run first.
# Run: spt sweep --workers 2 sweeps/anchors_maze15.yaml   (3 runs x 60 CPU-minutes: about 2 hours on 2 cores)
train: {task: maze, map_size: 15, profile: cpu}
points:
  - {label: GPPN authors, model: gppn, hidden: 150, forget_bias: 0.0, budget_minutes: 60, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: VIN authors, model: vin, hidden: 150, q_channels: 600, budget_minutes: 60, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: GPPN authors with forget bias 1, model: gppn, hidden: 150, forget_bias: 1.0, budget_minutes: 60, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
