# The fast goal: at least 99 % action and 90 % hard-cell accuracy on navigation M=15 from scratch within 20 minutes
# of training on 2 cores. Both points train at the cpu profile's M=15 budget (70 000 maps x 2 epochs, chosen on 1 000
# validation maps, one run using both cores): the lean recipe (the cpu profile's earlier Table 1 run, reused),
# and the `local` recipe (the cpu profile's Table 1 run since), the lean one with the fixed 2-D ALiBi attention bias (sweeps/attn_bias_levers.yaml). The models chapter
# takes the point a validation choice takes, together with the curriculum sweep's, and scores it on the test split.
# Run alone (its minutes are the goal): spt sweep sweeps/fast_goal.yaml   (about 20 minutes a point on 2 cores)
train: {task: nav, map_size: 15, profile: cpu}
seeds: [0]
points:
  - {label: "the lean recipe", recipe: lean}
  - {label: "the local recipe: the lean recipe + 2-D ALiBi attention bias", recipe: local}
