# Why SPT on manipulation M=18 (a torus) learns from scratch with the lean recipe and not with the old fast one:
# every point trains from scratch on the same first 10 000 cpu-profile training maps for one epoch and is chosen on
# the first 500 validation maps; point 1 is the lean recipe, each later point reverts one of its levers to the fast
# recipe's choice, and the last reverts them all.
# Run: spt sweep --workers 2 sweeps/archive/manip_levers.yaml   (about 15 minutes on 2 cores; writes data/sweeps/manip_levers.csv)
train: {task: manip, map_size: 18, profile: cpu, model: spt}
points:
  - {label: "lean recipe", recipe: lean, train_maps: 10000, epochs: 1, val_maps: 500}
  - {label: "1-D encoding over the flattened index", recipe: lean, pos_encoding: repro_1d, train_maps: 10000, epochs: 1, val_maps: 500}
  - {label: "absolute 2-D sin-cos encoding", recipe: lean, pos_encoding: sincos_2d, train_maps: 10000, epochs: 1, val_maps: 500}
  - {label: "post-norm", recipe: lean, norm: post, train_maps: 10000, epochs: 1, val_maps: 500}
  - {label: "no hard-cell weight", recipe: lean, hard_weight: 0.0, train_maps: 10000, epochs: 1, val_maps: 500}
  - {label: "learning rate 1e-3", recipe: lean, lr: 0.001, train_maps: 10000, epochs: 1, val_maps: 500}
  - {label: "8 heads, feed-forward 512", recipe: lean, heads: 8, ff: 512, train_maps: 10000, epochs: 1, val_maps: 500}
  - {label: "all of them: the fast recipe", recipe: fast, heads: 8, ff: 512, norm: post, pos_encoding: repro_1d, lr: 0.001, hard_weight: 0.0, train_maps: 10000, epochs: 1, val_maps: 500}
