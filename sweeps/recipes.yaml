# The paper's recipe against our fast CPU recipe, on the same 10 000
# navigation M=15 maps and budget.
# Run: spt sweep sweeps/recipes.yaml
#   (about 20 minutes on 2 cores: the paper recipe keeps attention-weight
#   dropout, which is slow on a CPU; writes data/sweeps/recipes.csv)
train: {task: nav, map_size: 15, profile: cpu}
points:
  - {recipe: paper, num_train: 10000, train_maps: 0, val_maps: 0,
     epochs: 2, evals_per_epoch: 4}
  - {recipe: fast, num_train: 10000, train_maps: 0, val_maps: 0,
     epochs: 2, evals_per_epoch: 4}
