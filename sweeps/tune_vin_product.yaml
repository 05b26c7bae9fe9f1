# Issue 35: the VIN points of sweeps/tune_baselines_nav15.yaml with 32 Q-maps or more, retrained on VIN's product
# path (spt.models.vin, commit 6469fab: the same function, several times faster at 600 Q-maps). Their first runs
# trained on the convolutions and saw fewer maps in the same 40 CPU-minutes, which a fair tuning cannot keep.
# The points are the tuning sweep's own (same fields, so the same runs): retraining replaces their records, and the
# tuning sweep and the models chapter read the new ones.
# Run: spt sweep --workers 2 --retrain-before 2026-12-24T03:15 sweeps/tune_vin_product.yaml   (3 runs x 40 CPU-minutes)
train: {task: nav, map_size: 15, profile: cpu}
points:
  - {label: VIN authors, model: vin, hidden: 150, q_channels: 600, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: VIN q40 lr3e-3, model: vin, hidden: 150, q_channels: 40, lr: 0.003, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
  - {label: VIN q150 lr1e-3, model: vin, hidden: 150, q_channels: 150, budget_minutes: 40, threads: 1, train_maps: 0, epochs: 30, val_maps: 500}
