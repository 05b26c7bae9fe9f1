# The two-head recipe (detour_2head) on manipulation, as the cpu profile's manipulation cells train: M=18 from scratch
# on 50 000 maps, then M=36 fine-tuned from it on 5 000 maps (the profile's sizing; the 4-head detour cells are
# spt-manip18-cpu-708a6dcd3526 and spt-manip36-cpu-b0a33525b57b, the one-head ones sweeps/archive/detour_1head_manip.yaml's).
# These are the cells the profile trains if the two-head recipe becomes its recipe. Sized in maps, so the machine's
# load changes how long they take, not what they learn.
# Run: spt sweep sweeps/archive/detour_2head_manip.yaml   (about 14 + 9 minutes on 2 cores)
train: {task: manip, profile: cpu}
seeds: [0]
points:
  - {label: "M=18", map_size: 18, recipe: detour_2head}
  - {label: "M=36", map_size: 36, recipe: detour_2head, init_from: {point: "M=18"}}
