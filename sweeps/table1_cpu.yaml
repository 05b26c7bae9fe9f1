# Table 1 of the cpu profile as a sweep like the rest: the three planners at the five settings, each sized by the
# profile (spt/recipes.py, PROFILE_PER_SETTING) and fine-tuned from its own run one size down where the profile says
# so (the executor trains parents first). Its CSV, data/sweeps/table1_cpu.csv, freezes which run answers each cell.
# Run: spt sweep sweeps/table1_cpu.yaml   (every cell is stored: it writes the CSV; `make table1` trains the same runs)
train: {profile: cpu}
points:
  - {label: SPT nav15, model: spt, task: nav, map_size: 15}
  - {label: SPT nav30, model: spt, task: nav, map_size: 30}
  - {label: SPT nav50, model: spt, task: nav, map_size: 50}
  - {label: SPT manip18, model: spt, task: manip, map_size: 18}
  - {label: SPT manip36, model: spt, task: manip, map_size: 36}
  - {label: VIN nav15, model: vin, task: nav, map_size: 15}
  - {label: VIN nav30, model: vin, task: nav, map_size: 30}
  - {label: VIN nav50, model: vin, task: nav, map_size: 50}
  - {label: VIN manip18, model: vin, task: manip, map_size: 18}
  - {label: VIN manip36, model: vin, task: manip, map_size: 36}
  - {label: GPPN nav15, model: gppn, task: nav, map_size: 15}
  - {label: GPPN nav30, model: gppn, task: nav, map_size: 30}
  - {label: GPPN nav50, model: gppn, task: nav, map_size: 50}
  - {label: GPPN manip18, model: gppn, task: manip, map_size: 18}
  - {label: GPPN manip36, model: gppn, task: manip, map_size: 36}
