# Claim 3, after sweeps/mapper_levers.yaml: the chosen planning-loss start (view features flattened, every
# cell at obstacle probability 0.25) still ends at or under the obstacle-blind heuristic's action accuracy, with an
# obstacle IoU near 11 %, in every handicap. These points ask whether that is the budget or the loss: the same start
# trained 2x and 4x longer (epochs over the same 2 000 maps with views), and at 3x the recipe's learning rate.
# Chosen on validation (hard-cell accuracy, then obstacle IoU); seed 0, no handicap; map supervision at 4x as its
# upper bound at the same budget.
# Run: spt sweep --workers 2 sweeps/mapper_levers_budget.yaml   (about 5, 10, 2.5 and 10 CPU-minutes)
train: {task: nav, map_size: 15, profile: cpu, model: mapper}
points:
  - {label: "planning loss, flattened, init 0.25, 2x epochs", mapper_loss: planning, mapper_pool: flatten, mapper_init: 0.25, epochs: 8}
  - {label: "planning loss, flattened, init 0.25, 4x epochs", mapper_loss: planning, mapper_pool: flatten, mapper_init: 0.25, epochs: 16}
  - {label: "planning loss, flattened, init 0.25, lr 3e-3", mapper_loss: planning, mapper_pool: flatten, mapper_init: 0.25, lr: 0.003}
  - {label: "map supervision, flattened, 4x epochs", mapper_loss: map, mapper_pool: flatten, epochs: 16}
