# The reproduction's ablation grids (navigation M=15), honestly run: one field varied from the cpu profile's
# SPT recipe of the time (lean) per point, every point on the first 20 000 training maps for one epoch, validated on the first
# 500 validation maps, three seeds each, scored on the test split of its own data.
# Run: spt sweep sweeps/ablations.yaml   (about 2 hours on 2 cores; writes data/sweeps/ablations.csv)
train: {task: nav, map_size: 15, profile: cpu}
seeds: [0, 1, 2]
points:
  - {label: "default", recipe: lean, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "encoder_depth 4", recipe: lean, encoder_depth: 4, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "encoder_depth 8", recipe: lean, encoder_depth: 8, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "d_model 32", recipe: lean, d_model: 32, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "d_model 128", recipe: lean, d_model: 128, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "heads 8", recipe: lean, heads: 8, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "heads 16", recipe: lean, heads: 16, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "layers 8", recipe: lean, layers: 8, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "layers 12", recipe: lean, layers: 12, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "layers 12, paper recipe (post-norm, SGD lr 1.0)", layers: 12, recipe: paper, norm: post, pos_encoding: repro_1d, heads: 8, ff: 512, attn_dropout: 0.0, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "layers 5, paper recipe (the control: does depth or the recipe collapse?)", layers: 5, recipe: paper, norm: post, pos_encoding: repro_1d, heads: 8, ff: 512, attn_dropout: 0.0, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "max_obstacles 10", recipe: lean, max_obstacles: 10, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "max_obstacles 15", recipe: lean, max_obstacles: 15, train_maps: 20000, epochs: 1, val_maps: 500}
