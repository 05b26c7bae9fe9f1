"""The choices the command line offers before anything heavy is imported (``spt --help`` loads no torch)."""
TASKS = ("nav", "manip", "maze")  # maze: GPPN-style mazes (Claim 2's harder family)
MODELS = ("spt", "vin", "gppn", "repro_spt", "mapper")
PROFILES = ("smoke", "cpu", "paper")
TABLE1_MODELS = ("spt", "vin", "gppn")
