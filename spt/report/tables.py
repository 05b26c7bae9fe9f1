"""Tables for the book, built from the run store and the evaluation store, never typed in."""
from __future__ import annotations

import math

import pandas as pd

from spt.paper import OVERALL, SETTING_LABELS, SETTINGS, TABLE1
from spt.errors import SPTError
from spt.report.curves import Trend, curve_trend, is_number, trend_of
from spt.store import RunStore, Status, read_json
from spt.config import effective_train_maps
from spt.fileio import ROOT
from spt.runs.sweep import sweep_points
from spt.recipes import make_config, recipe_fields
from spt.evaluation.scoring import peer_score, score, score_path
from spt.runs_api import load_run

METRIC_COLUMNS = ["action_accuracy", "hard_action_accuracy", "pct_opt", "pct_suc", "repro_accuracy", "mse"]
MODEL_LABELS = {"spt": "SPT", "vin": "VIN", "gppn": "GPPN"}
SANITY = {"oracle": "Oracle (true distances)", "euclidean": "Euclidean (obstacle-blind)",
          "manhattan": "Manhattan (obstacle-blind)", "random": "Chance: random valid action",
          "constant": "Chance: constant action"}


NOT_LEARNED_TEXT = "not learned at this budget"
EUCLIDEAN_ROW = "Euclidean (obstacle-blind)"


def not_learned_mask(table: pd.DataFrame, profile: str) -> dict:
    """{(planner, setting): learned?} for our numeric cells, against the Euclidean row (empty if the table has none)."""
    if EUCLIDEAN_ROW not in table.index:
        return {}
    bar = table.loc[EUCLIDEAN_ROW]
    return {(m, c): float(v) > float(bar[c]) for m, row in our_rows(table, profile).items()
            for c, v in row.items() if c != "Overall" and is_number(v) and is_number(bar[c])}


def our_rows(table, profile):
    return {m: table.loc[f"{m} (ours, {profile})"] for m in ("SPT", "VIN", "GPPN")
            if f"{m} (ours, {profile})" in table.index}


def runs_frame(store: RunStore | None = None) -> pd.DataFrame:
    """One row per stored run: identity, status, size, time and test metrics (NaN where a run did not complete)."""
    rows = []
    for r in (store or RunStore()).runs():
        c = r.config
        rows.append(dict(name=r.name, model=c.model, task=c.task, map_size=c.map_size, profile=c.profile,
                         seed=c.seed, status=r.status.value, training_maps=effective_train_maps(c), epochs=c.epochs,
                         recipe=c.recipe, train_minutes=r.minutes, **{k: r.metric(k) for k in METRIC_COLUMNS}))
    return pd.DataFrame(rows)


def table1_runs(profile: str) -> dict:
    """``{(model, task, map size): run name}`` from the profile's Table 1 sweep (``sweeps/table1_<profile>.yaml``
    and its CSV, which freezes the runs); empty for a profile without one."""
    path = ROOT / "sweeps" / f"table1_{profile}.yaml"
    if not path.is_file():
        return {}
    return {(c.model, c.task, c.map_size): name for _, c, name in sweep_points(path)}


def find_run(model: str, task: str, map_size: int, profile: str, store: RunStore | None = None, seed: int = 0):
    """The typed record (``RunRecord``) of a setting's run at a profile with the profile's default config, else
    of any matching run (a complete one first); None when the store holds none."""
    store = store or RunStore()
    frozen = table1_runs(profile).get((model, task, map_size)) if seed == 0 else None
    rec = store.run(frozen) if frozen else None
    if rec:
        return rec  # the run the profile's Table 1 manifest names
    try:
        rec = store.run(make_config(task, map_size, profile, model, seed))
    except SPTError:  # e.g. a model name the registry does not know yet
        rec = None
    if rec:
        return rec
    hits = store.runs(model=model, task=task, map_size=map_size, profile=profile, seed=seed)
    done = [h for h in hits if h.complete]
    return (done or hits or [None])[0]


def train_command(model, task, map_size, profile) -> str:
    return f"spt train --model {model} --task {task} --map-size {map_size} --profile {profile}"


def _cell(rec, metric="action_accuracy"):
    if rec is None:
        return "not run"
    if rec.status is Status.DIVERGED:
        return "diverged"
    if not rec.complete:
        return "running"
    return round(rec.metric(metric), 2)


def table1(profile: str = "cpu", models=("spt", "vin", "gppn"), sanity=True, store=None,
           metric: str = "action_accuracy") -> tuple[pd.DataFrame, list[str]]:
    """Table 1 laid out like the paper's: methods x five settings + overall, and the commands for missing cells."""
    cols = [SETTING_LABELS[s] for s in SETTINGS]
    rows, missing = {}, []
    if metric == "action_accuracy":
        for name, vals in TABLE1.items():
            rows[name] = vals + [_reported_overall(name, vals)]
    for model in models:
        cells = []
        for task, M in SETTINGS:
            rec = find_run(model, task, M, profile, store)
            cells.append(_cell(rec, metric))
            if rec is None:
                missing.append(train_command(model, task, M, profile))
        rows[f"{MODEL_LABELS.get(model, model)} (ours, {profile})"] = cells + [_overall(cells)]
    if sanity:
        for spec, label in SANITY.items():
            cells = [round(score(spec, t, M, profile)["metrics"][metric], 2) for t, M in SETTINGS]
            rows[label] = cells + [_overall(cells)]
    df = pd.DataFrame.from_dict(rows, orient="index", columns=cols + ["Overall"])
    return df.astype(object).fillna("—"), missing


def _reported_overall(name: str, vals: list):
    """A quoted row's Overall: the mean of its cells, with the reported figure where that differs."""
    nums = [v for v in vals if v is not None]
    mean = round(sum(nums) / len(nums), 2)
    return mean if abs(mean - OVERALL[name]) < 0.01 else f"{mean:.2f} (reported {OVERALL[name]:.2f})"


def _overall(cells):
    nums = [c for c in cells if is_number(c)]
    return round(sum(nums) / len(nums), 2) if len(nums) == len(cells) else "—"


def metrics_table(task: str, map_size: int, profile: str = "cpu", models=("spt", "vin", "gppn"), peer=True,
                  store=None) -> pd.DataFrame:
    """Every metric for one setting: our runs, the re-scored reproduction checkpoint, the sanity rows."""
    rows = {}
    for model in models:
        rec = find_run(model, task, map_size, profile, store)
        label = f"{MODEL_LABELS.get(model, model)} (ours, {profile})"
        if rec and rec.complete:
            rows[label] = {k: rec.metric(k) for k in METRIC_COLUMNS}
        else:
            rows[label] = {k: _cell(rec) for k in METRIC_COLUMNS}
    col = SETTINGS.index((task, map_size)) if (task, map_size) in SETTINGS else None
    for name, vals in TABLE1.items() if col is not None else ():
        if vals[col] is not None:
            rows[name] = {k: (vals[col] if k == "action_accuracy" else "—") for k in METRIC_COLUMNS}
    if peer:
        peer_rec = peer_score(task, map_size, profile)
        if peer_rec is not None:
            rows["SPT (reproduction's checkpoint)"] = peer_rec["metrics"]
    for spec, label in SANITY.items():
        rows[label] = score(spec, task, map_size, profile)["metrics"]
    df = pd.DataFrame.from_dict(rows, orient="index")[METRIC_COLUMNS]
    # repro_accuracy and mse are defined on distance predictions; VIN and GPPN output action scores
    return df.map(lambda v: ("n/a" if math.isnan(v) else round(v, 2)) if isinstance(v, float) else v)


def budget_table(profile: str = "cpu", models=("spt", "vin", "gppn"), store=None) -> pd.DataFrame:
    """Per Table 1 cell: what the run was given (maps, epochs, width, start) and whether it had converged."""
    rows = []
    for model in models:
        for task, M in SETTINGS:
            rec = find_run(model, task, M, profile, store)
            # what the stored run was given, else what the profile would give it
            cfg = rec.config if rec else make_config(task, M, profile, model)
            maps, epochs = effective_train_maps(cfg), cfg.epochs
            parent = store_config(cfg.init_from, store)
            width = {"spt": f"d_model {cfg.d_model}", "vin": f"{cfg.q_channels} Q channels",
                     "gppn": f"{cfg.hidden} hidden"}.get(model, "")
            done = rec is not None and rec.complete
            presented = maps * epochs
            if cfg.budget_minutes and done and not math.isnan(rec.maps_seen):  # a CPU-time budget ends it first
                presented = rec.maps_seen
                maps, epochs = int(min(presented, maps)), round(presented / maps, 2)
            rows.append({
                "planner": MODEL_LABELS.get(model, model), "setting": SETTING_LABELS[(task, M)], "width": width,
                "training maps": maps, "epochs": epochs,
                "% of paper budget": round(100 * presented / _paper_samples(model, task, M), 2),
                "start": _start(cfg, parent, rec, store),
                "status": rec.status.value if rec else "not run",
                "train minutes": round(rec.minutes, 1) if done else math.nan,
                "test maps": rec.metrics["num_maps"] if done else math.nan,
                "validation curve at the end": curve_trend(history_frame(rec), cross_entropy=cfg.loss == "ce_action")
                if done else "—",
                "run": rec.name if rec else cfg.run_name,
            })
    return pd.DataFrame(rows)


def _start(cfg, parent, rec, store) -> str:
    """How a cell's run started: from scratch, or fine-tuned from which setting (and whether that parent
    has been retrained since, so the cell no longer follows from the stored parent)."""
    if not cfg.init_from:
        return "scratch"
    if parent is None:
        return f"from {cfg.init_from} (not in the store)"
    text = f"from {SETTING_LABELS.get((parent.task, parent.map_size), cfg.init_from)}"
    return text + (" (an earlier version of it: retrain this cell)"
                   if rec and rec.parent_changed(store or RunStore()) else "")


def _paper_samples(model: str, task: str, map_size: int) -> int:
    """Map presentations the paper profile gives a cell (its maps x its epochs): the budget's one source."""
    paper = make_config(task, map_size, "paper", model)
    return effective_train_maps(paper) * paper.epochs


def other_runs(profile: str = "cpu", store=None) -> pd.DataFrame:
    """Stored runs of a profile that are not its Table 1 cells (sweeps, abandoned budgets), with what differs.
    Budgeted runs (the matched-compute sweeps) and tasks outside Table 1 have their own sections and are left out."""
    rows = []
    for r in (store or RunStore()).runs(profile=profile):
        c = r.config
        if c.model not in MODEL_LABELS or c.budget_minutes or c.task not in {t for t, _ in SETTINGS}:
            continue
        default = make_config(c.task, c.map_size, profile, c.model, c.seed)
        if r.name == default.run_name:
            continue
        wanted = default.to_dict()
        diff = {k: v for k, v in c.to_dict().items() if wanted[k] != v}
        rows.append({"run": r.name, "setting": SETTING_LABELS.get((c.task, c.map_size), ""),
                     "differs from the Table 1 cell in": ", ".join(f"{k}={v}" for k, v in sorted(diff.items())),
                     "status": r.status.value, "action_accuracy": round(r.metric("action_accuracy"), 2),
                     "hard_action_accuracy": round(r.metric("hard_action_accuracy"), 2),
                     "train minutes": round(r.minutes, 1)})
    return pd.DataFrame(rows)


def mark_unconverged(table: pd.DataFrame, budget: pd.DataFrame, profile: str = "cpu") -> pd.DataFrame:
    """Table 1 for display: our cells whose validation curve was still rising at the end get a dagger."""
    out = table.astype(object).copy()
    for row in budget.to_dict("records"):
        label, col = f"{row['planner']} (ours, {profile})", row["setting"]
        rising = trend_of(row["validation curve at the end"]) is Trend.RISING
        if label in out.index and rising and isinstance(out.loc[label, col], float):
            out.loc[label, col] = f"{out.loc[label, col]:.2f} †"
    return out


def mark_not_learned(table: pd.DataFrame, profile: str = "cpu", text: str = "not learned") -> pd.DataFrame:
    """Table 1 for display: our cells at or below the Euclidean heuristic read "not learned (score)"."""
    out = table.astype(object).copy()
    for (planner, col), learned in not_learned_mask(table, profile).items():
        row = f"{planner} (ours, {profile})"
        if not learned:
            v = out.loc[row, col]
            out.loc[row, col] = f"{text} ({v:.2f})" if isinstance(v, float) else f"{text} ({v})"
    return out


def store_config(name: str, store=None):
    """The ``TrainConfig`` stored with run ``name``, or None when the name is empty or the run is not stored."""
    rec = (store or RunStore()).run(name) if name else None
    return rec.config if rec else None


def history_frame(rec) -> pd.DataFrame:
    """A run's validation history (``RunRecord.history_frame``) from a record, a ``run.json`` dict or a run name."""
    return load_run(rec).history_frame


def runs_side_by_side(names, store=None) -> pd.DataFrame:
    """Complete runs among ``names``, one row each: recipe, the recipe fields it changes (what tells two points of a
    lever sweep apart), heads, feed-forward width, setting, test action and
    hard-cell accuracy, training minutes, and the validation accuracies of the checkpoint it kept (runs not stored,
    or not finished, are left out)."""
    store = store or RunStore()
    recs = [r for r in map(store.run, names) if r is not None and r.complete]
    return pd.DataFrame([{"recipe": r.config.recipe, "changed": _changed_md(r), "heads": r.config.heads, "ff": r.config.ff,
                          "setting": SETTING_LABELS.get((r.config.task, r.config.map_size), f"{r.config.task} M={r.config.map_size}"),
                          "run": r.name,
                          "action %": r.metric("action_accuracy"), "hard %": r.metric("hard_action_accuracy"),
                          "minutes": r.minutes,
                          "val action %": r.best_point.get("val_action_accuracy", math.nan),
                          "val hard %": r.best_point.get("val_hard_action_accuracy", math.nan)} for r in recs])


def _recipe_changes(rec) -> dict:
    """The fields of a run's recipe that its config sets otherwise."""
    return {k: getattr(rec.config, k) for k, v in recipe_fields(rec.config.recipe).items() if getattr(rec.config, k) != v}


def _changed_md(rec) -> str:
    return ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in _recipe_changes(rec).items()) or "—"


def recipe_label(rec) -> str:
    """A run's recipe and the recipe fields it overrides, for a legend: ``local (attn_bias=alibi_l1)``."""
    changed = _recipe_changes(rec)
    return rec.config.recipe + (f" ({', '.join(f'{k}={v}' for k, v in changed.items())})" if changed else "")


def test_split_sizes(profile: str = "cpu") -> pd.DataFrame:
    """Per setting: test maps drawn, test maps that duplicate a training map (removed), maps scored."""
    rows = {}
    for task, M in SETTINGS:
        rec = score("oracle", task, M, profile)
        drawn, kept = rec["data_config"]["num_test"], rec["metrics"]["num_maps"]
        rows[SETTING_LABELS[(task, M)]] = {"test maps drawn": drawn, "duplicates of a training map (removed)": drawn - kept,
                                           "test maps scored": kept, "cells scored": rec["metrics"]["num_cells"]}
    return pd.DataFrame(rows).T


def interval_of(rec, metric: str = "action_accuracy", profile: str = "cpu"):
    """A run's map-level bootstrap 95 % interval on its test split: from its record, else from a stored
    re-score (``spt scores --runs``); None when neither holds one."""
    if rec is None or not rec.complete:
        return None
    ci = rec.metrics.get("ci95")
    if ci is None:
        c = rec.config
        path = score_path(f"run:{rec.name}", c.task, c.map_size, c.profile)
        ci = read_json(path)["metrics"].get("ci95") if path.is_file() else None
    return ci.get(metric) if ci else None


def table1_intervals(profile: str = "cpu", models=("spt", "vin", "gppn"), metric: str = "action_accuracy",
                     store=None) -> pd.DataFrame:
    """Table 1's cells of ours as "value [low, high]" (map-level bootstrap 95 %), and the sanity rows."""
    cols = [SETTING_LABELS[s] for s in SETTINGS]
    rows = {}
    for model in models:
        cells = []
        for task, M in SETTINGS:
            rec = find_run(model, task, M, profile, store)
            value, ci = _cell(rec, metric), interval_of(rec, metric, profile)
            cells.append(f"{value:.2f} [{ci[0]:.2f}, {ci[1]:.2f}]" if is_number(value) and ci else
                         f"{value:.2f} [not re-scored]" if is_number(value) else value)
        rows[f"{MODEL_LABELS.get(model, model)} (ours, {profile})"] = cells
    for spec, label in SANITY.items():
        cells = []
        for t, M in SETTINGS:
            m = score(spec, t, M, profile)["metrics"]
            ci = (m.get("ci95") or {}).get(metric)
            cells.append(f"{m[metric]:.2f} [{ci[0]:.2f}, {ci[1]:.2f}]" if ci else f"{m[metric]:.2f}")
        rows[label] = cells
    return pd.DataFrame.from_dict(rows, orient="index", columns=cols)


def sanity_table(task: str, map_size: int, profile: str = "cpu") -> pd.DataFrame:
    """The sanity rows (true distances, obstacle-blind heuristics, chance policies) of any task and size, scored on
    the profile's test split: action, hard-cell and %Opt."""
    rows = []
    for spec, label in SANITY.items():
        m = score(spec, task, map_size, profile)["metrics"]
        rows.append({"predictor": label, "action %": m["action_accuracy"], "hard-cell %": m["hard_action_accuracy"],
                     "%Opt": m["pct_opt"]})
    return pd.DataFrame(rows)
