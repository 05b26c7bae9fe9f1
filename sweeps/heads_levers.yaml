# Fewer heads of a larger dimension: the same attention FLOPs in fewer, larger matrix products, which the training
# benchmark measures as faster on this CPU (spt bench train: levers heads_2, heads_1). Faster per step is worth
# having only if the model learns as well per map: each point trains as the ablation grid's default point does
# (the lean recipe, 4 heads of dimension 16, on the first 20 000 navigation M=15 training maps for one epoch,
# chosen on the first 500 validation maps; three seeds), so the grid's default runs are its reference.
# Run: spt sweep --workers 2 sweeps/heads_levers.yaml   (about 15 minutes on 2 cores; writes data/sweeps/heads_levers.csv)
train: {task: nav, map_size: 15, profile: cpu}
seeds: [0, 1, 2]
points:
  - {label: "4 heads of dimension 16 (the lean recipe)", recipe: lean, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "2 heads of dimension 32", recipe: lean, heads: 2, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "1 head of dimension 64", recipe: lean, heads: 1, train_maps: 20000, epochs: 1, val_maps: 500}
