# The paper's recipe against our fast CPU recipe, on the same 20 000 navigation M=15 maps and budget.
# Run: spt sweep sweeps/recipes.yaml   (about 20 minutes on 2 cores; writes data/sweeps/recipes.csv)
train: {task: nav, map_size: 15, profile: cpu}
points:
  - {recipe: paper, num_train: 20000, epochs: 2, evals_per_epoch: 4}
  - {recipe: fast, num_train: 20000, epochs: 2, evals_per_epoch: 4}
