"""Floor 3, evaluation: the metrics (metrics), the reference predictors (predictors: oracle, heuristics, chance),
scoring a predictor or a stored run on a test split and caching the score in data/evals (scoring), and the test
splits described against fresh draws (splits)."""
