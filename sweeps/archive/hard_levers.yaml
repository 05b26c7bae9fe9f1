# Hard cells at the lever sweep's budget: navigation M=15, the lean recipe on the first 20 000 cpu-profile training
# maps for one epoch (the ablation grid's default point, seed 0), with the hard cells' squared errors weighted more.
# Chosen on the first 500 validation maps; the test split only scores.
# Run: spt sweep --workers 2 sweeps/archive/hard_levers.yaml   (about 8 minutes on 2 cores; writes data/sweeps/hard_levers.csv)
train: {task: nav, map_size: 15, profile: cpu}
points:
  - {label: "lean recipe (hard weight 5)", recipe: lean, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "hard weight 20", recipe: lean, hard_weight: 20.0, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "hard weight 50", recipe: lean, hard_weight: 50.0, train_maps: 20000, epochs: 1, val_maps: 500}
