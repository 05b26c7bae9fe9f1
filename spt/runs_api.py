"""Loading and plotting a stored run from a notebook: one record type, ``spt.store.RunRecord``.

    import spt
    rec = spt.load_run("spt-nav15-cpu-0960a5afcab0")   # a name or a unique prefix of one
    rec.config.lr, rec.metrics["action_accuracy"]       # the frozen config and the test metrics
    rec.history_frame                                  # the validation history as a DataFrame
    spt.plot_history(rec)                              # its curves (a matplotlib figure)
"""
from __future__ import annotations

from spt.errors import SPTError
from spt.store import RunRecord, RunStore
from spt.report.figures import plot_learning_curves


def load_run(run, store: RunStore | None = None) -> RunRecord:
    """The typed record of a stored run, from its name (or a unique prefix), a ``run.json`` dict or a record."""
    if isinstance(run, RunRecord):
        return run
    if isinstance(run, dict):
        return RunRecord.from_dict(run)
    if not isinstance(run, str):
        raise SPTError(f"load_run takes a run name, a run.json dict or a RunRecord, not {type(run).__name__}")
    store = store or RunStore()
    return RunRecord.from_dict(store.get(run))


def plot_history(*runs, metrics=("val_action_accuracy", "val_hard_action_accuracy", "val_loss"), store=None):
    """Validation curves of one or more stored runs (names, dicts or records) against training minutes."""
    if not runs:
        raise SPTError("plot_history needs at least one run")
    recs = [load_run(r, store) for r in runs]
    return plot_learning_curves({r.name: r.history_frame for r in recs}, metrics=metrics)
