# A fixed 2-D attention bias (ALiBi in two dimensions): each head's attention logit between two cells is lowered by
# the head's slope (1, 1/4, 1/16, 1/64 with 4 heads) times their Euclidean distance, so one head looks at its
# neighbours, another across the map. Planning is local propagation (a cell's distance is one more than its best
# neighbour's); the bias gives attention that locality at any map size, costs no parameter, and keeps the fused
# CPU attention kernel. Each point trains as the ablation grid's default point does (the lean recipe on the first
# 20 000 navigation M=15 training maps for one epoch, chosen on the first 500 validation maps; three seeds), so the
# grid's default runs are its reference.
# Run: spt sweep --workers 2 sweeps/archive/attn_bias_levers.yaml   (about 15 minutes on 2 cores; writes data/sweeps/attn_bias_levers.csv)
train: {task: nav, map_size: 15, profile: cpu}
seeds: [0, 1, 2]
points:
  - {label: "no attention bias (the lean recipe)", recipe: lean, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "2-D ALiBi attention bias", recipe: lean, attn_bias: alibi_2d, train_maps: 20000, epochs: 1, val_maps: 500}
