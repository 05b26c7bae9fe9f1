# Claim 3's planning-loss collapse: through the profile SPT the planning-loss mapper ends with an empty map
# in every handicap (obstacle IoU 0). spt.evaluation.landscape shows why: between an empty map and one with every
# cell at ~0.2 obstacle probability the planning loss is flat, and its gradient there points away from obstacles,
# while at ~0.25-0.3 it is negative at obstacle cells and positive at free ones (the "live zone"); a mapper at
# PyTorch's initialisation starts at ~0.5 where a view reaches, where the loss is two orders of magnitude larger and
# every cell's gradient is positive, so the first steps push the whole map into the flat part. The lever: start every
# cell in the live zone (`mapper_init`, the initial obstacle probability), at the recipe's rate and (from 0.25) a third of it.
# Chosen on validation (hard-cell accuracy, then obstacle IoU); seed 0, no handicap, the cpu mapper budget.
# The map-supervised mapper, the planning loss's upper bound, reaches only ~73 % obstacle IoU where classical mapping
# reaches ~95 % from the same depth: each view's features are averaged over the image, which forgets which pixel
# column saw the wall. The second lever keeps the last feature map whole (`mapper_pool: flatten`).
# Run: spt sweep --workers 2 sweeps/mapper_levers.yaml   (8 points; about 2.5 CPU-minutes a run)
train: {task: nav, map_size: 15, profile: cpu, model: mapper}
points:
  - {label: "planning loss, PyTorch's initialisation", mapper_loss: planning}
  - {label: "planning loss, init 0.25", mapper_loss: planning, mapper_init: 0.25}
  - {label: "planning loss, init 0.3", mapper_loss: planning, mapper_init: 0.3}
  - {label: "planning loss, init 0.25, lr 3e-4", mapper_loss: planning, mapper_init: 0.25, lr: 0.0003}
  - {label: "map supervision", mapper_loss: map}
  - {label: "map supervision, view features flattened", mapper_loss: map, mapper_pool: flatten}
  - {label: "planning loss, view features flattened, init 0.25", mapper_loss: planning, mapper_pool: flatten, mapper_init: 0.25}
  - {label: "planning loss, view features flattened, init 0.3", mapper_loss: planning, mapper_pool: flatten, mapper_init: 0.3}
