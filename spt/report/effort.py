"""How much tuning each planner got: the runs in the store and their CPU-hours, and the baselines' tuning sweep."""
from __future__ import annotations

import math

import pandas as pd

from spt.store import RunStore
from spt.runs.sweep import load_results

PLANNERS = {"spt": "SPT", "vin": "VIN", "gppn": "GPPN"}
TUNING_SWEEP = "tune_baselines_nav15"


def _cpu_hours(rec: dict) -> float:
    """A run's CPU-hours: its CPU seconds over the threads it used times those threads (one core's time each),
    its training clock where an older record lacks CPU time."""
    cfg = rec.get("config") or {}
    seconds = rec.get("cpu_seconds") or rec.get("train_seconds") or 0.0
    threads = cfg.get("threads") or (1 if cfg.get("budget_minutes") else 2)
    return seconds * threads / 3600 if isinstance(seconds, (int, float)) and math.isfinite(seconds) else 0.0


def tuning_effort(store: RunStore | None = None, profile: str = "cpu") -> pd.DataFrame:
    """Per planner: the finished runs of the profile in the store (every recipe search, lever, sweep point and
    Table 1 cell counts as tuning effort), the distinct recipes among them, and their CPU-hours."""
    stored = (store or RunStore()).list()  # read once: every planner's runs come from the same listing
    rows = []
    for model, label in PLANNERS.items():
        runs = [r for r in stored if r["config"].get("model") == model and r["config"].get("profile") == profile
                and r["status"] in ("complete", "diverged")]
        rows.append({"planner": label, "runs": len(runs),
                     "recipes or widths tried": len({(r["config"].get("recipe"), r["config"].get("hidden"),
                                                      r["config"].get("q_channels"), r["config"].get("heads"),
                                                      r["config"].get("lr")) for r in runs}),
                     "CPU-hours": round(sum(_cpu_hours(r) for r in runs), 1)})
    return pd.DataFrame(rows)


def tuning_sweep_table() -> pd.DataFrame | None:
    """The baselines' tuning sweep as it stands (points not yet trained say so): validation scores only."""
    df = load_results(TUNING_SWEEP)
    if df is None:
        return None
    cols = {"label": "point", "status": "status", "val_action_accuracy": "val action %",
            "val_hard_action_accuracy": "val hard-cell %", "val_pct_opt": "val %Opt"}
    out = df[[c for c in cols if c in df.columns]].rename(columns=cols)
    out["status"] = out["status"].replace({"not stored": "not trained yet"})
    if "cpu_seconds" in df:
        out["CPU-minutes"] = (df["cpu_seconds"] / 60).round(1)
    return out
