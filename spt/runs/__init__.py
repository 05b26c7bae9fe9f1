"""Floor 5, runs: experiments as data. Sweep files and their frozen CSV manifests (sweep), where a sweep's points
train, locally, on workers or on a Dask cluster (executor), the order Table 1's runs train in (plan), and
re-scoring committed checkpoints (verify)."""
