# Claim 1's protocol, step 2: the two points of each baseline best on validation hard-cell accuracy in
# sweeps/tune_baselines_nav15.yaml, seeds 1 and 2 (seed 0 is the tuning run itself), at the same 40 CPU-minutes of one
# core. The models chapter marks the chosen points (`chosen`) from the tuning sweep's stored runs; with all 16 of its
# points in, the best two of each are GPPN 64 fb1 K20 F5 and GPPN 150 fb1 K20 F9, VIN q10 and VIN q10 lr3e-3 (the
# VIN points with 32 Q-maps or more are being retrained on the product path, sweeps/tune_vin_product.yaml: re-check
# the choice once they are in). The best point of each runs first. The same runs are the baselines' arms of
# sweeps/protocol_nav15.yaml (same data, budget and seeds: one run serves both).
# Run: spt sweep --workers 2 sweeps/tune_baselines_nav15_seeds.yaml   (8 runs x 40 CPU-minutes: about 2.7 hours)
train: {task: nav, map_size: 15, profile: cpu}
seeds: [1, 2]
points:
  - {label: GPPN 64 fb1 K20 F5, model: gppn, hidden: 64, forget_bias: 1.0, iterations: 20, kernel: 5, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: VIN q10, model: vin, hidden: 150, q_channels: 10, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: GPPN 150 fb1 K20 F9, model: gppn, hidden: 150, forget_bias: 1.0, iterations: 20, kernel: 9, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: VIN q10 lr3e-3, model: vin, hidden: 150, q_channels: 10, lr: 0.003, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
