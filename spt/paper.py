"""Published numbers the book compares against (not results of ours).

Sources: the reproduction's report (``../shared/seed/``, Table 1), which quotes the paper's Table 1;
collected in ``../shared/reference/anchors.md``.
"""
SETTINGS = [("nav", 15), ("nav", 30), ("nav", 50), ("manip", 18), ("manip", 36)]
SETTING_LABELS = {("nav", 15): "Nav M=15", ("nav", 30): "Nav M=30", ("nav", 50): "Nav M=50",
                  ("manip", 18): "Manip M=18", ("manip", 36): "Manip M=36"}

# Planning accuracy (%) as in the paper's Table 1 (quoted by the reproduction), and the reproduction's own row.
TABLE1 = {
    "VIN (paper)": [86.19, 83.62, 80.84, 75.06, 74.27],
    "GPPN (paper)": [97.10, 96.17, 91.97, 89.06, 87.23],
    "SPT (paper)": [99.07, 99.56, 99.42, 99.24, 99.78],
    "SPT (reproduction)": [84.40, 84.83, None, 86.49, None],
}
# The reproduction's draft reported 83.33 % at navigation M=30 (its final report: 84.83); its Overall, 84.74, is the
# mean of its three cells with the draft's figure: (84.40 + 83.33 + 86.49) / 3.
REPRO_DRAFT_NAV30 = 83.33
OVERALL = {"VIN (paper)": 80.00, "GPPN (paper)": 92.31, "SPT (paper)": 99.41, "SPT (reproduction)": 84.74}

# The reproduction's ablations (its Tables 2-4): navigation M=15, one seed each, its own (flawed) accuracy
# function, and its validation loss. {field: {value: (accuracy %, validation loss)}}; the base run is
# encoder depth 2, d_model 64, 8 heads, 5 layers, 5 obstacles.
REPRO_ABLATIONS = {
    "encoder_depth": {2: (84.40, 1.537), 4: (84.88, 1.166), 8: (84.90, 1.033)},
    "d_model": {32: (84.76, 1.201), 64: (84.40, 1.537), 128: (85.00, 0.79)},
    "max_obstacles": {5: (84.40, 1.537), 10: (84.31, 2.327), 15: (84.67, 1.614)},
    "heads": {4: (84.65, 1.471), 8: (84.40, 1.537), 16: (84.24, 1.762)},
    "layers": {5: (84.40, 1.537), 8: (84.96, 1.009), 12: (52.33, 40.469)},
}
