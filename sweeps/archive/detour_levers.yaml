# The detour output, for issue 10's size goals: the cpu profile's SPT trained at navigation M=15 goes wrong zero-shot
# at M=30 mostly far from the goal, beyond the distances it saw at M=15 (the models chapter shows accuracy by distance
# to the goal). With `output_scale: goal_l1` the decoder's output is added
# to each cell's unit-step distance to the goal, so the network predicts only the detour obstacles add; on an empty
# map the untrained model is already exact, at any size. Both points train as the bias-shape sweep's "unit-step
# distance" point does (the local recipe with the unit-step bias, i.e. local_l1: the first 20 000 navigation M=15
# training maps for one epoch, chosen on the first 500 validation maps; three seeds), whose runs are reused.
# The models chapter scores each run on the validation maps at M=15, and unchanged at M=30 and M=50.
# Run: spt sweep --workers 2 sweeps/archive/detour_levers.yaml   (about 10 minutes on 2 cores; writes data/sweeps/detour_levers.csv)
train: {task: nav, map_size: 15, profile: cpu}
seeds: [0, 1, 2]
points:
  - {label: "distance in steps (local_l1)", recipe: local, attn_bias: alibi_l1, train_maps: 20000, epochs: 1, val_maps: 500}
  - {label: "detour beyond the unit-step distance", recipe: local, attn_bias: alibi_l1, output_scale: goal_l1, train_maps: 20000, epochs: 1, val_maps: 500}
