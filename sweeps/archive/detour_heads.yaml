# Fewer heads of a larger dimension under the detour recipe, for issue 10's throughput goal: the training benchmark
# (spt bench train, levers heads_2 and heads_1) measures fewer heads closer to the fp32 matmul peak on this CPU, one
# head of dimension 64 closest, because the fused CPU attention kernel is slowest at small head dimensions. With the unit-step ALiBi bias the head count also sets the heads' reach: the slopes run
# 2^(-8h/H), so 4 heads penalise a step by 1, 1/4, 1/16 and 1/64, 2 heads by 1 and 1/16, and 1 head by 1 only.
# Faster per step is worth having only if the model learns as well per map. Every point trains as detour_levers.yaml's
# detour point does (the first 20 000 navigation M=15 training maps for one epoch, chosen on the first 500 validation
# maps; three seeds), whose runs are reused as the 4-head point.
# The models chapter scores each run on the validation maps at M=15, and unchanged at M=30 and M=50.
# Run: spt sweep --workers 2 sweeps/archive/detour_heads.yaml   (about 25 minutes on 2 cores; writes data/sweeps/detour_heads.csv)
train: {task: nav, map_size: 15, profile: cpu}
seeds: [0, 1, 2]
points:
  - {label: "4 heads of dimension 16 (the detour recipe)", recipe: local, attn_bias: alibi_l1, output_scale: goal_l1, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "2 heads of dimension 32", recipe: local, attn_bias: alibi_l1, output_scale: goal_l1, heads: 2, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "1 head of dimension 64", recipe: local, attn_bias: alibi_l1, output_scale: goal_l1, heads: 1, train_maps: 20000, epochs: 1, val_maps: 500}
