"""Floor 4, training: the loop that trains and validates one run under a budget (loop), the entry point that
trains, resumes or reads a run from the store (train), the mapper's trainer (mapper_train), and checks of what a
planner learns at initialisation (checks)."""
