# The reproduction's ablation grid (navigation M=15) where the default has learned to plan: every axis of
# the seed report varied one at a time from the profile's recipe (detour_2head: 2 heads, d_model 64, 5 layers,
# encoder depth 2, 0-5 obstacles), plus 1 and 4 heads, and the reproduction's combined best (8 encoder layers,
# d_model 128, 4 heads, 8 layers); each point gets the work of the profile's M=15 cell (that cell trained 19
# CPU-minutes on two threads, about 37 core-minutes, and reaches 92.51 % hard cells on the test split): 38
# CPU-minutes of one core here, so two points train at once, on the same 70 000 training maps, validated on the
# first 1 000 validation maps, three seeds each. The 12-layer collapse is re-tested under the paper's recipe with
# the reproduction's effective batch (batch 20, 10 micro-batches accumulated, SGD lr 1.0), with 5 layers as its
# control. Per-axis differences against the default get a Holm correction in the ablations chapter.
# Run: spt sweep --workers 2 sweeps/ablations_protocol.yaml   (48 runs x 38 CPU-minutes: about 15 hours on 2 cores,
# resumable across sittings; writes data/sweeps/ablations_protocol.csv)
train: {task: nav, map_size: 15, profile: cpu}
seeds: [0, 1, 2]
points:
  - {label: "default", recipe: detour_2head, budget_minutes: 38, threads: 1, train_maps: 70000, epochs: 4, val_maps: 1000}
  - {label: "encoder_depth 4", recipe: detour_2head, encoder_depth: 4, budget_minutes: 38, threads: 1, train_maps: 70000, epochs: 4, val_maps: 1000}
  - {label: "encoder_depth 8", recipe: detour_2head, encoder_depth: 8, budget_minutes: 38, threads: 1, train_maps: 70000, epochs: 4, val_maps: 1000}
  - {label: "d_model 32", recipe: detour_2head, d_model: 32, budget_minutes: 38, threads: 1, train_maps: 70000, epochs: 4, val_maps: 1000}
  - {label: "d_model 128", recipe: detour_2head, d_model: 128, budget_minutes: 38, threads: 1, train_maps: 70000, epochs: 4, val_maps: 1000}
  - {label: "heads 1", recipe: detour_2head, heads: 1, budget_minutes: 38, threads: 1, train_maps: 70000, epochs: 4, val_maps: 1000}
  - {label: "heads 4", recipe: detour_2head, heads: 4, budget_minutes: 38, threads: 1, train_maps: 70000, epochs: 4, val_maps: 1000}
  - {label: "heads 8", recipe: detour_2head, heads: 8, budget_minutes: 38, threads: 1, train_maps: 70000, epochs: 4, val_maps: 1000}
  - {label: "heads 16", recipe: detour_2head, heads: 16, budget_minutes: 38, threads: 1, train_maps: 70000, epochs: 4, val_maps: 1000}
  - {label: "layers 8", recipe: detour_2head, layers: 8, budget_minutes: 38, threads: 1, train_maps: 70000, epochs: 4, val_maps: 1000}
  - {label: "layers 12", recipe: detour_2head, layers: 12, budget_minutes: 38, threads: 1, train_maps: 70000, epochs: 4, val_maps: 1000}
  - {label: "max_obstacles 10", recipe: detour_2head, max_obstacles: 10, budget_minutes: 38, threads: 1, train_maps: 70000, epochs: 4, val_maps: 1000}
  - {label: "max_obstacles 15", recipe: detour_2head, max_obstacles: 15, budget_minutes: 38, threads: 1, train_maps: 70000, epochs: 4, val_maps: 1000}
  - {label: "the reproduction's combined best", recipe: detour_2head, encoder_depth: 8, d_model: 128, heads: 4, layers: 8, budget_minutes: 38, threads: 1, train_maps: 70000, epochs: 4, val_maps: 1000}
  - {label: "layers 12, paper recipe, effective batch 200", recipe: paper, layers: 12, grad_accumulation: 10, budget_minutes: 38, threads: 1, train_maps: 70000, epochs: 4, val_maps: 1000}
  - {label: "layers 5, paper recipe, effective batch 200 (the control)", recipe: paper, layers: 5, grad_accumulation: 10, budget_minutes: 38, threads: 1, train_maps: 70000, epochs: 4, val_maps: 1000}
