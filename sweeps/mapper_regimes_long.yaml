# Claim 3 where mapping is hard, at the budget sweeps/mapper_levers_budget.yaml chose on validation: the
# handicaps of sweeps/mapper_regimes.yaml (depth noise, pose noise, fewer positions with views, RGB only), each
# mapper trained 4x as long (16 epochs over the same 2 000 maps with views), one thread a run, 3 seeds. The
# planning-loss points come first (Claim 3's own question; the most telling handicaps first), then map supervision,
# the upper bound, under the same handicaps. Classical mapping is scored on the same observations by the chapter.
# Run: spt sweep --workers 2 sweeps/mapper_regimes_long.yaml   (about 14 CPU-minutes a run; resumable)
train: {task: nav, map_size: 15, profile: cpu, model: mapper}
seeds: [0, 1, 2]
points:
  - {label: "planning loss, no handicap", mapper_loss: planning, mapper_init: 0.25, mapper_pool: flatten, epochs: 16, threads: 1}
  - {label: "planning loss, depth noise 0.5 cells", mapper_loss: planning, depth_noise: 0.5, mapper_init: 0.25, mapper_pool: flatten, epochs: 16, threads: 1}
  - {label: "planning loss, depth noise 1.0 cells", mapper_loss: planning, depth_noise: 1.0, mapper_init: 0.25, mapper_pool: flatten, epochs: 16, threads: 1}
  - {label: "planning loss, pose noise 0.25 cells 5°", mapper_loss: planning, pose_noise: 0.25, heading_noise: 5, mapper_init: 0.25, mapper_pool: flatten, epochs: 16, threads: 1}
  - {label: "planning loss, 8 positions with views", mapper_loss: planning, views_per_map: 8, mapper_init: 0.25, mapper_pool: flatten, epochs: 16, threads: 1}
  - {label: "planning loss, RGB only", mapper_loss: planning, mapper_inputs: rgb, mapper_init: 0.25, mapper_pool: flatten, epochs: 16, threads: 1}
  - {label: "planning loss, depth noise 0.25 cells", mapper_loss: planning, depth_noise: 0.25, mapper_init: 0.25, mapper_pool: flatten, epochs: 16, threads: 1}
  - {label: "planning loss, pose noise 0.1 cells 0°", mapper_loss: planning, pose_noise: 0.1, mapper_init: 0.25, mapper_pool: flatten, epochs: 16, threads: 1}
  - {label: "planning loss, pose noise 0.25 cells 0°", mapper_loss: planning, pose_noise: 0.25, mapper_init: 0.25, mapper_pool: flatten, epochs: 16, threads: 1}
  - {label: "planning loss, pose noise 0.0 cells 5°", mapper_loss: planning, heading_noise: 5, mapper_init: 0.25, mapper_pool: flatten, epochs: 16, threads: 1}
  - {label: "planning loss, 4 positions with views", mapper_loss: planning, views_per_map: 4, mapper_init: 0.25, mapper_pool: flatten, epochs: 16, threads: 1}
  - {label: "planning loss, 16 positions with views", mapper_loss: planning, views_per_map: 16, mapper_init: 0.25, mapper_pool: flatten, epochs: 16, threads: 1}
  - {label: "planning loss, 32 positions with views", mapper_loss: planning, views_per_map: 32, mapper_init: 0.25, mapper_pool: flatten, epochs: 16, threads: 1}
  - {label: "map supervision, no handicap", mapper_loss: map, mapper_pool: flatten, epochs: 16, threads: 1}
  - {label: "map supervision, depth noise 0.5 cells", mapper_loss: map, depth_noise: 0.5, mapper_pool: flatten, epochs: 16, threads: 1}
  - {label: "map supervision, depth noise 1.0 cells", mapper_loss: map, depth_noise: 1.0, mapper_pool: flatten, epochs: 16, threads: 1}
  - {label: "map supervision, pose noise 0.25 cells 5°", mapper_loss: map, pose_noise: 0.25, heading_noise: 5, mapper_pool: flatten, epochs: 16, threads: 1}
  - {label: "map supervision, 8 positions with views", mapper_loss: map, views_per_map: 8, mapper_pool: flatten, epochs: 16, threads: 1}
  - {label: "map supervision, RGB only", mapper_loss: map, mapper_inputs: rgb, mapper_pool: flatten, epochs: 16, threads: 1}
  - {label: "map supervision, depth noise 0.25 cells", mapper_loss: map, depth_noise: 0.25, mapper_pool: flatten, epochs: 16, threads: 1}
  - {label: "map supervision, pose noise 0.1 cells 0°", mapper_loss: map, pose_noise: 0.1, mapper_pool: flatten, epochs: 16, threads: 1}
  - {label: "map supervision, pose noise 0.25 cells 0°", mapper_loss: map, pose_noise: 0.25, mapper_pool: flatten, epochs: 16, threads: 1}
  - {label: "map supervision, pose noise 0.0 cells 5°", mapper_loss: map, heading_noise: 5, mapper_pool: flatten, epochs: 16, threads: 1}
  - {label: "map supervision, 4 positions with views", mapper_loss: map, views_per_map: 4, mapper_pool: flatten, epochs: 16, threads: 1}
  - {label: "map supervision, 16 positions with views", mapper_loss: map, views_per_map: 16, mapper_pool: flatten, epochs: 16, threads: 1}
  - {label: "map supervision, 32 positions with views", mapper_loss: map, views_per_map: 32, mapper_pool: flatten, epochs: 16, threads: 1}
