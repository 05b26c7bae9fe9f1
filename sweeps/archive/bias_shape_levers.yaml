# The shape of the fixed attention bias, for issue 10's goals (navigation M=15 at >= 90 % hard-cell accuracy
# within 20 minutes; M=50 within 30): each point changes one thing about the local recipe's 2-D ALiBi bias and
# trains as the ablation grid's default point does (the first 20 000 navigation M=15 training maps for one
# epoch, chosen on the first 500 validation maps; three seeds), so the local recipe's runs are its reference.
# - unit-step distance: the agent moves in 4 directions, so |dr| + |dc| is the distance on an empty map;
# - slopes halving per head (1, 1/2, 1/4, 1/8) instead of quartering (1, 1/4, 1/16, 1/64): more local heads;
# - 2 heads of dimension 32 (slopes 1 and 1/16): the benchmark's fastest model lever (about 1.3x per step),
#   worth having only if it learns as well per map with the bias;
# - a batch of 64 maps: larger matrix products per step, half the optimiser steps per map.
# Run: spt sweep --workers 2 sweeps/archive/bias_shape_levers.yaml   (about 35 minutes on 2 cores; writes data/sweeps/bias_shape_levers.csv)
train: {task: nav, map_size: 15, profile: cpu}
seeds: [0, 1, 2]
points:
  - {label: "Euclidean distance, slopes quartering per head (the local recipe)", recipe: local, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "unit-step distance", recipe: local, attn_bias: alibi_l1, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "slopes halving per head", recipe: local, attn_bias: alibi_2d_steep, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "2 heads of dimension 32", recipe: local, heads: 2, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "a batch of 64 maps", recipe: local, batch_size: 64, train_maps: 20000, epochs: 1, val_maps: 500}
