# What made SPT fast on two cores: navigation M=15, every point trained on the same first 20 000 cpu-profile
# training maps for one epoch and chosen on the first 500 validation maps (the test split only scores).
# Points 1-6 add one lever each to the one before; points 7-11 each add one more lever to point 6.
# Run: spt sweep sweeps/archive/fast_levers.yaml   (about 35 minutes on 2 cores; writes data/sweeps/fast_levers.csv)
train: {task: nav, map_size: 15, profile: cpu}
points:
  - {label: "old fast recipe (8 heads of dim 8, ff 512, post-norm, 1-D encoding)", recipe: fast, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "+ 4 heads (head dim 16)", recipe: fast, heads: 4, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "+ feed-forward 256", recipe: fast, heads: 4, ff: 256, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "+ pre-norm", recipe: fast, heads: 4, ff: 256, norm: pre, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "+ goal-relative 2-D encoding", recipe: fast, heads: 4, ff: 256, norm: pre, pos_encoding: goal_2d, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "+ learning rate 2e-3", recipe: fast, heads: 4, ff: 256, norm: pre, pos_encoding: goal_2d, lr: 0.002, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "+ D8 augmentation", recipe: fast, heads: 4, ff: 256, norm: pre, pos_encoding: goal_2d, lr: 0.002, augment: d8, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "+ hard-cell weight 5", recipe: fast, heads: 4, ff: 256, norm: pre, pos_encoding: goal_2d, lr: 0.002, hard_weight: 5.0, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "+ neighbour-difference loss", recipe: fast, heads: 4, ff: 256, norm: pre, pos_encoding: goal_2d, lr: 0.002, diff_weight: 1.0, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "+ targets scaled by M", recipe: fast, heads: 4, ff: 256, norm: pre, pos_encoding: goal_2d, lr: 0.002, output_scale: map_size, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "+ batch 64", recipe: fast, heads: 4, ff: 256, norm: pre, pos_encoding: goal_2d, lr: 0.002, batch_size: 64, train_maps: 20000, epochs: 1, val_maps: 500}
