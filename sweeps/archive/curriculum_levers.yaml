# A size curriculum for issue 10's goal (navigation M=15 from scratch, >= 99 % action and >= 90 % hard-cell
# accuracy in <= 20 minutes): the lean recipe's goal-relative 2-D encoding has no table tied to M, so a model
# can learn the local rules of planning on small maps, where a step costs a fraction of one at M=15
# (100 tokens against 225: attention about 5 times cheaper), then carry them to M=15. Both arms get the same
# 20 CPU-minutes of one core (threads 1, process CPU time, validation included), seed 0, chosen on the first
# 500 validation maps of their own size; the test split only scores.
# Run: spt sweep --workers 2 sweeps/archive/curriculum_levers.yaml   (about 25 minutes on 2 cores; writes data/sweeps/curriculum_levers.csv)
train: {task: nav, map_size: 15, profile: cpu}
points:
  - {label: "M=15 from scratch, 20 CPU-minutes", recipe: lean, budget_minutes: 20, threads: 1, train_maps: 0, epochs: 3, val_maps: 500}
  - {label: "stage 1: M=10, 5 CPU-minutes", recipe: lean, map_size: 10, budget_minutes: 5, threads: 1, train_maps: 0, epochs: 3, val_maps: 500}
  - {label: "curriculum: M=10 for 5, then M=15 for 15 CPU-minutes", recipe: lean, init_from: {point: "stage 1: M=10, 5 CPU-minutes"}, budget_minutes: 15, threads: 1, train_maps: 0, epochs: 3, val_maps: 500}
