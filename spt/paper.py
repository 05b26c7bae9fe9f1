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
OVERALL = {"VIN (paper)": 80.00, "GPPN (paper)": 92.31, "SPT (paper)": 99.41, "SPT (reproduction)": 84.74}
