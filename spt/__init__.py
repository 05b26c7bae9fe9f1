"""spt: a re-executable reproduction of *Differentiable Spatial Planning using Transformers*.

The public API, for notebooks and scripts (imported on first use, so ``import spt`` stays quick)::

    import spt
    data = spt.generate("nav", 15, 1000, seed=0)                 # maps, goals, true distances
    spt.evaluate_predictions(spt.load_predictor("euclidean")(data), data)
    cfg = spt.make_config("nav", 15, "smoke")                    # one frozen config per run
    rec = spt.train_run(cfg)                                     # trained, resumed or read from the store
    spt.RunStore().list()                                        # every stored run
    rec = spt.load_run("spt-nav15-cpu-0960a5afcab0")               # one run: config, metrics, rec.history_frame
    spt.plot_history(rec)                                        # its validation curves
"""
__version__ = "0.1.0"

_API = {
    "generate": "data.datasets", "load": "data.datasets", "PlanningData": "data.datasets",
    "make_config": "recipes", "TrainConfig": "config",
    "train_run": ("training.train", "train"),
    "RunStore": "store", "Status": "store", "RunRecord": "store",
    "evaluate_predictions": "evaluation.scoring", "evaluate_model": "evaluation.scoring",
    "load_predictor": "evaluation.scoring", "score": "evaluation.scoring",
    "build_model": "models",
    "load_run": "runs_api", "plot_history": "runs_api",
    "table1": "report.tables", "metrics_table": "report.tables",
    "SPTError": "errors",
}
__all__ = sorted(_API)


def __getattr__(name):
    if name in _API:
        import importlib  # the API loads on first use: `import spt` stays quick
        module, attr = _API[name] if isinstance(_API[name], tuple) else (_API[name], name)
        return getattr(importlib.import_module(f".{module}", __name__), attr)
    raise AttributeError(f"module 'spt' has no attribute {name!r}")


def __dir__():
    return sorted(list(globals()) + __all__)
