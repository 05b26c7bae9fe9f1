# Claim 3 where mapping is hard: the mapper trained through the frozen profile SPT (the cpu profile's Table 1
# navigation M=15 cell) against classical mapping with exact planning on exactly the same observations, under one
# handicap at a time (spt.data.handicaps; the views are rendered at the true poses and cached once):
#   depth noise (cells), pose noise (odometry: the believed position's error in cells and heading's in degrees),
#   fewer positions with views per map (the default is 24), and RGB only (classical mapping then estimates depth
#   from where the floor's colour ends in each pixel column, on the ground plane).
# The planning loss (no map labels) answers the claim; map supervision is the mapper's upper bound. Every point
# starts as sweeps/mapper_levers.yaml chose on validation: view features flattened (mapper_pool: flatten) and, under
# the planning loss, every cell at obstacle probability 0.25 (mapper_init: 0.25; PyTorch's initialisation lets the
# planning loss empty the map: spt.evaluation.landscape). Three seeds a
# point, at the cpu profile's mapper budget (2 000 rendered training maps x 4 epochs, 500 test maps; about 2.5
# CPU-minutes a run). The no-handicap, depth-noise 0.5 and RGB-only planning points and the no-handicap map point
# are sweeps/mappers.yaml's too: one run serves both.
# Run: spt sweep --workers 2 sweeps/mapper_regimes.yaml   (78 runs, about 100 minutes on 2 cores; resumable)
train: {task: nav, map_size: 15, profile: cpu, model: mapper}
seeds: [0, 1, 2]
points:
  - {label: "planning loss, no handicap", mapper_loss: planning, mapper_init: 0.25, mapper_pool: flatten}
  - {label: "map supervision, no handicap", mapper_loss: map, mapper_pool: flatten}
  - {label: "planning loss, depth noise 0.25 cells", mapper_loss: planning, depth_noise: 0.25, mapper_init: 0.25, mapper_pool: flatten}
  - {label: "planning loss, depth noise 0.5 cells", mapper_loss: planning, depth_noise: 0.5, mapper_init: 0.25, mapper_pool: flatten}
  - {label: "planning loss, depth noise 1.0 cells", mapper_loss: planning, depth_noise: 1.0, mapper_init: 0.25, mapper_pool: flatten}
  - {label: "planning loss, pose noise 0.1 cells 0°", mapper_loss: planning, pose_noise: 0.1, mapper_init: 0.25, mapper_pool: flatten}
  - {label: "planning loss, pose noise 0.25 cells 0°", mapper_loss: planning, pose_noise: 0.25, mapper_init: 0.25, mapper_pool: flatten}
  - {label: "planning loss, pose noise 0.0 cells 5°", mapper_loss: planning, heading_noise: 5, mapper_init: 0.25, mapper_pool: flatten}
  - {label: "planning loss, pose noise 0.25 cells 5°", mapper_loss: planning, pose_noise: 0.25, heading_noise: 5, mapper_init: 0.25, mapper_pool: flatten}
  - {label: "planning loss, 4 positions with views", mapper_loss: planning, views_per_map: 4, mapper_init: 0.25, mapper_pool: flatten}
  - {label: "planning loss, 8 positions with views", mapper_loss: planning, views_per_map: 8, mapper_init: 0.25, mapper_pool: flatten}
  - {label: "planning loss, 16 positions with views", mapper_loss: planning, views_per_map: 16, mapper_init: 0.25, mapper_pool: flatten}
  - {label: "planning loss, 32 positions with views", mapper_loss: planning, views_per_map: 32, mapper_init: 0.25, mapper_pool: flatten}
  - {label: "planning loss, RGB only", mapper_loss: planning, mapper_inputs: rgb, mapper_init: 0.25, mapper_pool: flatten}
  - {label: "map supervision, depth noise 0.25 cells", mapper_loss: map, depth_noise: 0.25, mapper_pool: flatten}
  - {label: "map supervision, depth noise 0.5 cells", mapper_loss: map, depth_noise: 0.5, mapper_pool: flatten}
  - {label: "map supervision, depth noise 1.0 cells", mapper_loss: map, depth_noise: 1.0, mapper_pool: flatten}
  - {label: "map supervision, pose noise 0.1 cells 0°", mapper_loss: map, pose_noise: 0.1, mapper_pool: flatten}
  - {label: "map supervision, pose noise 0.25 cells 0°", mapper_loss: map, pose_noise: 0.25, mapper_pool: flatten}
  - {label: "map supervision, pose noise 0.0 cells 5°", mapper_loss: map, heading_noise: 5, mapper_pool: flatten}
  - {label: "map supervision, pose noise 0.25 cells 5°", mapper_loss: map, pose_noise: 0.25, heading_noise: 5, mapper_pool: flatten}
  - {label: "map supervision, 4 positions with views", mapper_loss: map, views_per_map: 4, mapper_pool: flatten}
  - {label: "map supervision, 8 positions with views", mapper_loss: map, views_per_map: 8, mapper_pool: flatten}
  - {label: "map supervision, 16 positions with views", mapper_loss: map, views_per_map: 16, mapper_pool: flatten}
  - {label: "map supervision, 32 positions with views", mapper_loss: map, views_per_map: 32, mapper_pool: flatten}
  - {label: "map supervision, RGB only", mapper_loss: map, mapper_inputs: rgb, mapper_pool: flatten}
