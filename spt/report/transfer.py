"""Across map sizes: a navigation M=15 run unchanged at larger sizes (zero-shot) and fine-tuned there, against the
issue's size goals; and a lever sweep's runs scored zero-shot on larger maps' validation splits."""
from __future__ import annotations

import math

import pandas as pd

from spt.errors import SPTError
from spt.paper import SETTING_LABELS
from spt.report.analysis import goal_verdict
from spt.recipes import make_config
from spt.runs.sweep import sweep_file, sweep_points
from spt.evaluation.scoring import evaluate_predictions, peer_score, score
from spt.store import RunStore, cached_json, data_dir, eval_folder
from spt.evaluation.metrics import heuristic_distance, right_cells
from spt.data.datasets import load_or_make_splits
from spt.models.inference import load_run_model, predict
from spt.report.glue import seeds_cell
from spt.evaluation.metrics import welch_interval


def size_transfer(profile: str = "cpu", source=("nav", 15), targets=(("nav", 30), ("nav", 50)),
                  model: str = "spt") -> pd.DataFrame:
    """The source setting's run at larger sizes: unchanged (zero-shot, its weights rebuilt for the size),
    and the profile's run there (fine-tuned from it), beside the Euclidean heuristic and the reproduction's
    checkpoint where one exists. Every number is a score on the target setting's test split."""
    return transfer_frame(make_config(*source, profile, model).run_name,
                          [make_config(t, M, profile, model) for t, M in targets])


def sweep_transfer(name: str) -> pd.DataFrame:
    """``size_transfer`` for a sweep that chains sizes (``sweeps/archive/detour_sizes.yaml``): its smallest map size's run
    unchanged at each larger point's size, and that point's run, fine-tuned."""
    points = sorted(((c, n) for _, c, n in sweep_points(sweep_file(name))), key=lambda p: p[0].map_size)
    if not points:
        return pd.DataFrame()  # an archived chain with none of its runs in this store
    return transfer_frame(points[0][1], [c for c, _ in points[1:]], [n for _, n in points[1:]])


def transfer_frame(src: str, tuned_cfgs, tuned_runs=None) -> pd.DataFrame:
    """Run ``src`` (a run name) unchanged on each of ``tuned_cfgs``' settings and the runs ``tuned_runs`` there
    (default: those configs' runs), on their test splits (an empty frame until ``src`` is stored; NaN for a
    fine-tune not finished yet)."""
    store = RunStore()
    if store.run(src) is None:
        return pd.DataFrame()
    rows = []
    for cfg, name in zip(tuned_cfgs, tuned_runs or [c.run_name for c in tuned_cfgs]):
        task, M, profile = cfg.task, cfg.map_size, cfg.profile
        zero = score(f"transfer:{src}", task, M, profile)["metrics"]
        tuned = store.run(name)
        euclid = score("euclidean", task, M, profile)["metrics"]
        peer = peer_score(task, M, profile)
        done = tuned is not None and tuned.complete
        rows.append({
            "setting": SETTING_LABELS[(task, M)],
            "zero-shot action %": zero["action_accuracy"], "zero-shot hard %": zero["hard_action_accuracy"],
            "fine-tuned action %": tuned.metric("action_accuracy") if done else float("nan"),
            "fine-tuned hard %": tuned.metric("hard_action_accuracy") if done else float("nan"),
            "fine-tune minutes": tuned.minutes if done else float("nan"),
            "fine-tune CPU-minutes": tuned.cpu_seconds / 60 if done else float("nan"),  # what the 30-minute goal counts
            "fine-tune warm-up %": 100 * tuned.warmup_share if done else float("nan"),
            "Euclidean action %": euclid["action_accuracy"],
            "reproduction's checkpoint action %": peer["metrics"]["action_accuracy"] if peer else float("nan"),
            "reproduction's checkpoint hard %": peer["metrics"]["hard_action_accuracy"] if peer else float("nan"),
        })
    return pd.DataFrame(rows).set_index("setting").round(2)


# issue 10: after at most 30 CPU-minutes of further training per size, on the test split
SIZE_GOAL = {"Nav M=30": dict(action=98.5, hard=60.0), "Nav M=50": dict(action=98.5, hard=50.0), "minutes": 30.0}


def size_goal_md(sizes: pd.DataFrame, goal: dict = SIZE_GOAL, lead: str = "The goal for the fine-tunes — ") -> str:
    """Per larger size, the fine-tuned run against the goal: action and hard-cell accuracy after at most
    ``goal["minutes"]`` CPU-minutes of further training (what is missed, named)."""
    parts = []
    for setting, row in sizes.iterrows():
        want = goal.get(setting)
        if want is None:
            continue
        if math.isnan(row["fine-tuned action %"]):
            parts.append(f"{setting}: not fine-tuned yet")
            continue
        verdict = goal_verdict(action=row["fine-tuned action %"] >= want["action"],
                               hard=row["fine-tuned hard %"] >= want["hard"],
                               minutes=row["fine-tune CPU-minutes"] <= goal["minutes"])
        parts.append(f"{setting}: {row['fine-tuned action %']:.2f} % action, {row['fine-tuned hard %']:.2f} % on hard "
                     f"cells after {row['fine-tune CPU-minutes']:.1f} CPU-minutes against {want['action']:g} % and "
                     f"{want['hard']:g} % within {goal['minutes']:g}: {verdict}")
    return (lead + "; ".join(parts) + ".") if parts else ""


# Zero-shot on validation maps: the sizes a lever sweep's M=15 runs are scored at, and how many maps of each.
ZERO_SHOT_SIZES = (("nav", 30), ("nav", 50))
ZERO_SHOT_MAPS = 200
# Bands of a cell's unit-step distance to the goal: at M=15 no cell is more than 28 steps from it.
DISTANCE_BANDS = ((1, 14), (15, 28), (29, 42), (43, 98))


def accuracy_by_distance(pred, data, bands=DISTANCE_BANDS) -> dict:
    """Action accuracy (%) of a prediction over the counted cells in each band of unit-step distance to the goal,
    with each band's number of cells: ``{"1-14": {"accuracy": …, "cells": …}, …}``."""
    labels = data.labels
    right = right_cells(pred, labels, data.wrap)
    steps = heuristic_distance(data.goals, data.map_size, data.wrap, "manhattan")
    out = {}
    for lo, hi in bands:
        cells = (labels >= 1) & (steps >= lo) & (steps <= hi)
        n = int(cells.sum())
        out[f"{lo}-{hi}"] = dict(accuracy=100.0 * float(right[cells].mean()) if n else float("nan"), cells=n)
    return out


def zero_shot_validation(run: str, task: str, map_size: int, maps: int = ZERO_SHOT_MAPS, profile: str = "cpu") -> dict:
    """A stored run's weights rebuilt for ``map_size`` and scored on the first ``maps`` validation maps of that
    setting (a lever is chosen on validation maps, never the test split), cached in the evaluation store."""
    dcfg = make_config(task, map_size, profile).data

    def compute():
        model = load_run_model(RunStore().resolve(run), map_size=map_size)  # no checkpoint: fails before the data
        val = load_or_make_splits(dcfg, root=data_dir() / "datasets", progress=False)["val"].subset(slice(0, maps))
        pred = predict(model, val)
        return dict(run=run, task=task, map_size=map_size, maps=len(val), data_config=dcfg.__dict__,
                    data_sha256=val.sha256, metrics=evaluate_predictions(pred, val, intervals=False),
                    by_distance=accuracy_by_distance(pred, val))
    return cached_json(eval_folder() / f"zeroshot-val{maps}-{run}-{dcfg.key}.json", compute)


def zero_shot_levers(levers: pd.DataFrame | None, sizes=ZERO_SHOT_SIZES, maps: int = ZERO_SHOT_MAPS,
                     profile: str = "cpu") -> pd.DataFrame | None:
    """A lever sweep's complete runs with their validation accuracy at their own size and, unchanged, on the first
    ``maps`` validation maps of each larger size: one row per run (label, seed, run, then ``{size} action %`` and
    ``{size} hard %`` columns)."""
    if levers is None:
        return None
    done = levers.dropna(subset=["val_action_accuracy"])
    rows = []
    for _, r in done.iterrows():
        row = {"label": r["label"], "seed": r["seed"], "run": r["run"],
               "M=15 action %": r["val_action_accuracy"], "M=15 hard %": r["val_hard_action_accuracy"]}
        try:
            scores = [zero_shot_validation(r["run"], task, M, maps, profile)["metrics"] for task, M in sizes]
        except SPTError:  # neither a cached score nor the checkpoint to compute one (a run trained before checkpoints were committed)
            continue
        for (task, M), m in zip(sizes, scores):
            row[f"M={M} action %"], row[f"M={M} hard %"] = m["action_accuracy"], m["hard_action_accuracy"]
        rows.append(row)
    return pd.DataFrame(rows)


def zero_shot_by_distance(levers: pd.DataFrame | None, task: str = "nav", map_size: int = 30,
                          maps: int = ZERO_SHOT_MAPS, profile: str = "cpu") -> pd.DataFrame | None:
    """Per point of a lever sweep, zero-shot validation action accuracy at ``map_size`` in each band of distance to
    the goal (mean ± 95 % t-interval over seeds): where on the larger map a run trained at M=15 goes wrong."""
    if levers is None:
        return None
    done = levers.dropna(subset=["val_action_accuracy"])
    rows = []
    for label, g in done.groupby("label", sort=False):
        bands = []
        for run in g["run"]:
            try:
                bands.append(zero_shot_validation(run, task, map_size, maps, profile)["by_distance"])
            except SPTError:
                continue
        row = {"point": label}
        for band in bands[0] if bands else ():
            row[f"{band} steps from the goal"] = seeds_cell([b[band]["accuracy"] for b in bands])
        rows.append(row)
    return pd.DataFrame(rows) if rows else None


def zero_shot_table(per_run: pd.DataFrame | None) -> pd.DataFrame | None:
    """``zero_shot_levers`` for reading: per point, its seeds and each column's mean ± 95 % t-interval."""
    if per_run is None or per_run.empty:
        return None
    cols = [c for c in per_run if c.endswith("%")]
    rows = [{"point": label, "seeds": len(g), **{c: seeds_cell(g[c]) for c in cols}}
            for label, g in per_run.groupby("label", sort=False)]
    return pd.DataFrame(rows)


def zero_shot_findings(per_run: pd.DataFrame | None, what: str) -> str:
    """Each other point of a zero-shot lever table against its first, per column: Welch's 95 % interval of the
    difference of the seed means."""
    if per_run is None or per_run.empty:
        return f"The sweep on {what} has not run yet."
    groups = list(per_run.groupby("label", sort=False))
    (ref_label, ref), parts = groups[0], []
    cols = [c for c in per_run if c.endswith("%")]
    for label, g in groups[1:]:
        bits = []
        for c in cols:
            d, lo, hi = welch_interval(g[c], ref[c])
            bits.append(f"{c[:-2]} {d:+.2f}" + (f" ({lo:+.2f} to {hi:+.2f})" if not math.isnan(lo) else ""))
        parts.append(f"{label}: " + ", ".join(bits))
    return f"Against {ref_label}, in points of validation accuracy: " + ("; ".join(parts) or "no other point stored") + "."


def fine_tune_choice(points: pd.DataFrame | None, setting: str, goal: dict = SIZE_GOAL,
                     store=None) -> tuple[pd.DataFrame, str]:
    """Fine-tunes at one setting that differ in a lever (a sweep's rows for that size): the table of their validation
    and test scores and the maps each saw, and a sentence naming the point the validation split chooses (its action
    accuracy, then its hard-cell accuracy) with that point's test scores against the size goal. Points not stored
    yet are left out."""
    store = store or RunStore()
    _, M = next(key for key, label in SETTING_LABELS.items() if label == setting)
    done = points[(points["map_size"] == M) & (points["status"] == "complete")] if points is not None else None
    if done is None or not len(done):
        return pd.DataFrame(), f"No fine-tune at {setting} is stored yet."
    table = pd.DataFrame({
        "point": done["label"], "run": done["run"],
        "val action %": done["val_action_accuracy"], "val hard %": done["val_hard_action_accuracy"],
        "val loss": done["val_loss"], "test action %": done["action_accuracy"],
        "test hard %": done["hard_action_accuracy"], "CPU-minutes": done["cpu_seconds"] / 60,
        "maps seen": pd.array([round(rec.maps_seen) if (rec := store.run(name)) and not math.isnan(rec.maps_seen)
                               else None for name in done["run"]], dtype="Int64"),
    }).reset_index(drop=True)
    best = table.sort_values(["val action %", "val hard %"], ascending=False).iloc[0]
    want = goal[setting]
    verdict = goal_verdict(action=best["test action %"] >= want["action"], hard=best["test hard %"] >= want["hard"],
                           minutes=best["CPU-minutes"] <= goal["minutes"])
    return table, (f"Validation chooses {best['point']} ({best['val action %']:.2f} % action, {best['val hard %']:.2f} % "
                   f"on hard cells, of {len(table)} point{'s' if len(table) > 1 else ''}); on the test split it scores "
                   f"{best['test action %']:.3f} % and {best['test hard %']:.2f} % after {best['CPU-minutes']:.1f} "
                   f"CPU-minutes, against {want['action']:g} % and {want['hard']:g} %: {verdict}"
                   + (f" (the table's two decimals round it up to {best['test action %']:.2f})"
                      if best["test action %"] < want["action"] <= round(best["test action %"], 2) else "") + ".")
