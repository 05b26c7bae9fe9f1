# The reproduction's ablation grids (navigation M=15) under the local recipe (the lean recipe with the 2-D ALiBi
# attention bias, the cpu profile's SPT recipe when the grid started; since then local_l1): one field varied per point, every point on the first 20 000
# training maps for one epoch, validated on the first 500 validation maps, three seeds each, scored on the test
# split of its own data. Under the lean recipe the same budget leaves every point at the obstacle-blind heuristic
# (sweeps/ablations.yaml); under this one the default point is past it (98.5 % validation action, 61 % hard cells,
# sweeps/archive/attn_bias_levers.yaml), so an axis can show what it buys once SPT plans. The two paper-recipe points are
# sweeps/ablations.yaml's runs, reused.
# Run: spt sweep --workers 2 sweeps/ablations_local.yaml   (about 2.5 hours on 2 cores, resumable; writes data/sweeps/ablations_local.csv)
train: {task: nav, map_size: 15, profile: cpu}
seeds: [0, 1, 2]
points:
  - {label: "default", recipe: local, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "encoder_depth 4", recipe: local, encoder_depth: 4, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "encoder_depth 8", recipe: local, encoder_depth: 8, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "d_model 32", recipe: local, d_model: 32, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "d_model 128", recipe: local, d_model: 128, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "heads 8", recipe: local, heads: 8, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "heads 16", recipe: local, heads: 16, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "layers 8", recipe: local, layers: 8, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "layers 12", recipe: local, layers: 12, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "layers 12, paper recipe (post-norm, SGD lr 1.0)", layers: 12, recipe: paper, norm: post, pos_encoding: repro_1d, heads: 8, ff: 512, attn_dropout: 0.0, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "layers 5, paper recipe (the control: does depth or the recipe collapse?)", layers: 5, recipe: paper, norm: post, pos_encoding: repro_1d, heads: 8, ff: 512, attn_dropout: 0.0, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "max_obstacles 10", recipe: local, max_obstacles: 10, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "max_obstacles 15", recipe: local, max_obstacles: 15, train_maps: 20000, epochs: 1, val_maps: 500}
