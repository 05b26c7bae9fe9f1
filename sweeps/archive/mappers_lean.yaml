# Claim 3's first sweep, archived: the mappers through the `lean`-recipe SPT spt-nav15-cpu-3b6071e2f4b2 (the frozen
# planner before the profile's Table 1 cell became it; its CSV freezes which runs answer each point).
# The mapper (first-person views -> obstacle map -> the frozen navigation M=15 SPT -> distances),
# three seeds for each supervision and two robustness variants, at the cpu profile's mapper budget
# (2 000 rendered training maps x 4 epochs, 100 validation and 500 test maps; views rendered once and cached).
# The mapping chapter's table reads these runs; the classical and true-map baselines need no training.
# Run: spt sweep sweeps/archive/mappers_lean.yaml   (writes data/sweeps/mappers_lean.csv)
train: {task: nav, map_size: 15, profile: cpu, model: mapper}
seeds: [0, 1, 2]
points:
  - {label: "planning loss (no map labels)", mapper_loss: planning}
  - {label: "map supervision (upper bound)", mapper_loss: map}
  - {label: "planning loss, sparse paths", mapper_loss: sparse}
  - {label: "planning loss, noisy distances", mapper_loss: noisy, label_noise: 1.0}
  - {label: "planning loss, depth noise 0.5 cells", mapper_loss: planning, depth_noise: 0.5}
  - {label: "planning loss, RGB only", mapper_loss: planning, mapper_inputs: rgb}
