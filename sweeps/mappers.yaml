# Claim 3: the mapper (first-person views -> obstacle map -> the frozen profile SPT, the cpu profile's
# Table 1 navigation M=15 cell -> distances), three seeds for each supervision and two robustness variants, at the
# cpu profile's mapper budget (2 000 rendered training maps x 4 epochs, 100 validation and 500 test maps; views
# rendered once and cached). Every kind starts as sweeps/mapper_levers.yaml chose on validation: view features flattened (mapper_pool: flatten) and, under the planning losses, every cell starting at obstacle probability 0.25 (mapper_init: 0.25).
# The mapping chapter's table reads these runs; the classical and true-map baselines need no training. The planning
# loss, map supervision, depth-noise and RGB-only points are sweeps/mapper_regimes.yaml's too: one run serves both.
# Claim 3's first sweep, through the old `lean` SPT, is sweeps/archive/mappers_lean.yaml.
# Run: spt sweep --workers 2 sweeps/mappers.yaml   (writes data/sweeps/mappers.csv)
train: {task: nav, map_size: 15, profile: cpu, model: mapper}
seeds: [0, 1, 2]
points:
  - {label: "planning loss (no map labels)", mapper_loss: planning, mapper_init: 0.25, mapper_pool: flatten}
  - {label: "map supervision (upper bound)", mapper_loss: map, mapper_pool: flatten}
  - {label: "planning loss, sparse paths", mapper_loss: sparse, mapper_init: 0.25, mapper_pool: flatten}
  - {label: "planning loss, noisy distances", mapper_loss: noisy, label_noise: 1.0, mapper_init: 0.25, mapper_pool: flatten}
  - {label: "planning loss, depth noise 0.5 cells", mapper_loss: planning, depth_noise: 0.5, mapper_init: 0.25, mapper_pool: flatten}
  - {label: "planning loss, RGB only", mapper_loss: planning, mapper_inputs: rgb, mapper_init: 0.25, mapper_pool: flatten}
