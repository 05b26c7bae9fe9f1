"""The reproduction's ablation grids, re-run with seeds (``sweeps/ablations.yaml``): one row per axis value,
the reproduction's one-seed numbers beside our mean ± 95 % t-interval over seeds, cost per point."""
from __future__ import annotations

import math

import pandas as pd

from ..paper import REPRO_ABLATIONS
from ..store import RunStore
from .glue import seeds_cell

SWEEP = "ablations"


def _parameters(cfg) -> int:
    from ..models import build_model, model_kwargs
    return sum(p.numel() for p in build_model(cfg.model, cfg.map_size, **model_kwargs(cfg)).parameters())


def ablation_points(name: str = SWEEP, store: RunStore | None = None) -> pd.DataFrame:
    """Every planned point of the sweep, one row per seed: its axis and value, and its run's results if stored."""
    from .matched import SWEEP_DIR
    from ..sweep import load_spec, sweep_configs
    store = store or RunStore()
    spec = load_spec(SWEEP_DIR / f"{name}.yaml")
    rows = []
    for point, cfg in zip(spec["points"], sweep_configs(spec)):
        label = point.get("label", "")
        axis = next((k for k in REPRO_ABLATIONS if label.startswith(k)), None)  # labels name their axis
        rec = store.run(cfg)
        done = rec is not None and rec.complete
        rows.append(dict(label=label, axis=axis, value=point.get(axis) if axis else None, seed=cfg.seed,
                         recipe=cfg.recipe, run=cfg.run_name, status=rec.status.value if rec else "not run",
                         parameters=_parameters(cfg), minutes=rec.minutes if done else math.nan,
                         action_accuracy=rec.metric("action_accuracy") if rec else math.nan,
                         hard_action_accuracy=rec.metric("hard_action_accuracy") if rec else math.nan,
                         pct_opt=rec.metric("pct_opt") if rec else math.nan,
                         val_loss=rec.best_point.get("val_loss", math.nan) if done else math.nan))
    return pd.DataFrame(rows)


def ablation_table(points: pd.DataFrame) -> pd.DataFrame:
    """Per axis value: the reproduction's accuracy and validation loss, our seeds, action, hard-cell and %Opt
    as mean ± half-width, validation loss, minutes and parameters. The default point stands in every axis
    at the default's value."""
    from ..config import make_config
    base = make_config("nav", 15, "cpu")
    default = points[points.label == "default"]
    rows = []
    for axis, values in REPRO_ABLATIONS.items():
        for value, (acc, loss) in values.items():
            if value == getattr(base, axis):
                g = default
            else:
                g = points[(points.axis == axis) & (points.value == value) & (points.recipe == base.recipe)]
            done = g.dropna(subset=["action_accuracy"])
            row = {"axis": axis, "value": value, "reproduction accuracy %": acc, "reproduction val loss": loss,
                   "seeds": f"{len(done)} of {len(g)}" if len(g) else "not in the grid"}
            for m, label in (("action_accuracy", "action %"), ("hard_action_accuracy", "hard-cell %"),
                             ("pct_opt", "%Opt")):
                row[label] = seeds_cell(done[m])
            row["val loss"] = done["val_loss"].mean() if len(done) else math.nan
            row["minutes per run"] = done["minutes"].mean() if len(done) else math.nan
            row["parameters"] = int(g["parameters"].iloc[0]) if len(g) else None
            rows.append(row)
    return pd.DataFrame(rows)


def paper_recipe_points(points: pd.DataFrame) -> pd.DataFrame:
    """The points trained under another recipe than the grid's (the 12-layer paper-recipe question), per seed."""
    from ..config import make_config
    other = points[points.recipe != make_config("nav", 15, "cpu").recipe]
    return other[["seed", "status", "action_accuracy", "hard_action_accuracy", "val_loss", "minutes", "run"]].rename(
        columns={"action_accuracy": "action %", "hard_action_accuracy": "hard-cell %", "val_loss": "val loss"})


def total_cpu_hours(points: pd.DataFrame) -> float:
    """The stored runs' training clocks, summed, in hours."""
    return float(points["minutes"].sum(skipna=True) / 60)
