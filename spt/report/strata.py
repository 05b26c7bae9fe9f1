"""Claim 2 on the Table 1 runs: test accuracy stratified by obstacle count and by detour ratio.

*Obstacle count* is the number of connected obstacle regions of a map (4-connected; overlapping
rectangles merge into one region). *Detour ratio* of a cell is its shortest-path length over its
obstacle-free path length (the Manhattan distance on this 4-connected grid, torus-aware): 1 where
obstacles cost nothing, larger where the path must go around them. Cells are pooled within a stratum.
Results are kept in the evaluation store (``data/evals/strata-<setting>-<profile>.json``) with the runs
they came from and the code version, and recomputed when those runs change.
"""
from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import ndimage

from spt.evaluation.metrics import heuristic_distance, right_cells, t_half_width
from spt.report.glue import mean_pm, seeds_cell
from spt.recipes import make_config
from spt.data.datasets import load_or_make_splits
from spt.evaluation.scoring import evaluate_model, load_predictor
from spt.store import RunStore, cached_json, data_dir, eval_folder
from spt.report.tables import MODEL_LABELS, find_run
import dataclasses

COUNT_BINS = (0, 1, 2, 3, 4, 5)          # the last bin is "5 or more"
DETOUR_EDGES = (1.0, 1.0001, 1.2, 1.5, np.inf)
DETOUR_LABELS = ("1 (no detour)", "1-1.2", "1.2-1.5", "> 1.5")


def obstacle_counts(obstacles: np.ndarray, wrap: bool = False) -> np.ndarray:
    """Connected obstacle regions per map (4-connected; on a torus, regions joined across the edges count once)."""
    counts = np.empty(len(obstacles), dtype=int)
    for i, o in enumerate(obstacles.astype(bool)):
        lab, n = ndimage.label(o)
        if wrap and n:
            parent = list(range(n + 1))

            def find(a):
                while parent[a] != a:
                    a = parent[a]
                return a
            for a, b in list(zip(lab[0], lab[-1])) + list(zip(lab[:, 0], lab[:, -1])):
                if a and b and find(a) != find(b):
                    parent[find(a)] = find(b)
            n = len({find(k) for k in range(1, n + 1)})
        counts[i] = n
    return counts


def detour_ratio(labels: np.ndarray, goals: np.ndarray, wrap: bool) -> np.ndarray:
    """Per cell: shortest-path length over the obstacle-free (Manhattan) path length; NaN off the counted cells."""
    free_path = heuristic_distance(goals, labels.shape[-1], wrap, "manhattan")
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = labels / free_path
    return np.where(labels >= 1, ratio, np.nan)


def strata_rows(name: str, pred: np.ndarray, data) -> list[dict]:
    """Action accuracy of one predictor per obstacle-count bin (maps) and per detour-ratio bin (cells)."""
    lab = data.labels
    counted = lab >= 1
    good = right_cells(pred, lab, data.wrap)
    rows = []
    counts = np.minimum(obstacle_counts(data.obstacles, data.wrap), COUNT_BINS[-1])
    for k in COUNT_BINS:
        maps = counts == k
        cells = int(counted[maps].sum())
        rows.append(dict(predictor=name, stratum="obstacle regions", bin=f"{k}+" if k == COUNT_BINS[-1] else str(k),
                         maps=int(maps.sum()), cells=cells,
                         action_accuracy=100.0 * good[maps].sum() / cells if cells else np.nan))
    ratio = detour_ratio(lab, data.goals, data.wrap)
    for lo, hi, label in zip(DETOUR_EDGES[:-1], DETOUR_EDGES[1:], DETOUR_LABELS):
        cells = counted & (ratio >= lo) & (ratio < hi)
        n = int(cells.sum())
        rows.append(dict(predictor=name, stratum="detour ratio", bin=label, maps=int(cells.any(axis=(1, 2)).sum()),
                         cells=n, action_accuracy=100.0 * good[cells].sum() / n if n else np.nan))
    return rows


def stratified(task: str = "nav", map_size: int = 15, profile: str = "cpu") -> pd.DataFrame:
    """The setting's Table 1 runs and the Euclidean heuristic, stratified; from the evaluation store if current."""
    recs = {MODEL_LABELS.get(m, m): find_run(m, task, map_size, profile) for m in ("spt", "vin", "gppn")}
    runs = {label: rec.name for label, rec in recs.items() if rec and rec.complete}
    signatures = {label: rec.signature for label, rec in recs.items() if rec and rec.complete}
    dcfg = make_config(task, map_size, profile).data

    def compute():
        test = load_or_make_splits(dcfg, root=data_dir() / "datasets", progress=False)["test"]
        rows = strata_rows("Euclidean heuristic", load_predictor("euclidean")(test), test)
        for label, name in runs.items():
            rows += strata_rows(label, load_predictor(f"run:{name}")(test), test)
        return dict(runs=runs, signatures=signatures, data_sha256=test.sha256, rows=rows)
    rec = cached_json(eval_folder() / f"strata-{dcfg.key}-{profile}.json", compute,
                      lambda r: r.get("signatures") == signatures)
    return pd.DataFrame(rec["rows"])


def stratified_seeds(runs: pd.DataFrame, task: str = "nav", map_size: int = 15, profile: str = "cpu") -> pd.DataFrame:
    """Every run of ``runs`` (columns planner, seed, run: a protocol report's runs) stratified on the setting's test
    split, one row per run and bin, beside the Euclidean heuristic (seed -1); each run's rows are kept in the
    evaluation store (``strata-<run>-<data>.json``), recomputed when the run changes."""
    dcfg = make_config(task, map_size, profile).data
    store = RunStore()
    test = None

    def split():
        nonlocal test
        if test is None:
            test = load_or_make_splits(dcfg, root=data_dir() / "datasets", progress=False)["test"]
        return test

    def rows_of(name: str, spec: str, signature: str):
        def compute():
            return dict(run=name, signature=signature, data_sha256=split().sha256,
                        rows=strata_rows(name, load_predictor(spec)(split()), split()))
        return cached_json(eval_folder() / f"strata-{name}-{dcfg.key}.json", compute,
                           lambda r: r.get("signature") == signature)["rows"]
    out = [dict(r, predictor="Euclidean heuristic", seed=-1) for r in rows_of("euclidean", "euclidean", "euclidean")]
    for planner, seed, run in runs[["planner", "seed", "run"]].itertuples(index=False):
        out += [dict(r, predictor=planner, seed=int(seed)) for r in rows_of(run, f"run:{run}", store.run(run).signature)]
    return pd.DataFrame(out)


def seed_means(per_seed: pd.DataFrame) -> pd.DataFrame:
    """``stratified_seeds`` in ``stratified``'s form: per predictor and bin the mean action accuracy over seeds,
    with ``seeds`` and the 95 % half-width (``action_accuracy ±``) beside it."""
    keys = ["predictor", "stratum", "bin"]
    grouped = per_seed.groupby(keys, sort=False)
    out = grouped[["maps", "cells"]].first().join(grouped["action_accuracy"].agg(["mean", "count", t_half_width]))
    out["per seed"] = grouped[["seed", "action_accuracy"]].apply(lambda g: dict(zip(g["seed"], g["action_accuracy"])))
    return out.rename(columns={"mean": "action_accuracy", "count": "seeds",
                               "t_half_width": "action_accuracy ±"}).reset_index()


def strata_table(df: pd.DataFrame, stratum: str) -> pd.DataFrame:
    """One stratum for reading: a row per bin (with its maps and cells), a column per predictor; over seeds
    (``seed_means``) a predictor's cell is its mean ± 95 % half-width."""
    part = df[df.stratum == stratum]
    if "action_accuracy ±" in part and part["action_accuracy ±"].notna().any():
        part = part.assign(action_accuracy=["—" if pd.isna(m) else mean_pm(m, h)
                                            for m, h in zip(part["action_accuracy"], part["action_accuracy ±"])])
    wide = part.pivot_table(index="bin", columns="predictor", values="action_accuracy", sort=False, aggfunc="first")
    sizes = part.drop_duplicates("bin").set_index("bin")[["maps", "cells"]]
    out = sizes.join(wide).reset_index()
    return out.rename(columns={"bin": stratum})


def obstacle_transfer(points: pd.DataFrame, tested_on=(5, 10, 15), profile: str = "cpu") -> pd.DataFrame:
    """Claim 2 (a): the ablation grid's runs trained on <= 5, <= 10 and <= 15 obstacles, each scored on the test
    splits of <= 5, <= 10 and <= 15 obstacles (same generator, same size). ``points`` is
    ``spt.report.ablations.ablation_points()``; one row per (trained on, tested on): seeds, action and hard-cell accuracy
    as mean ± 95 % t-interval. Scores are kept in the evaluation store per run and test split; a run with
    neither a stored score nor a checkpoint in this checkout (trained before checkpoints were committed) is counted under
    "not scored" instead of failing the chapter."""

    base = make_config("nav", 15, profile)
    trained = {5: points[points.label == "default"]}
    trained.update({k: points[(points.axis == "max_obstacles") & (points.value == k)] for k in tested_on if k != 5})
    rows = []
    for k_train, runs in trained.items():
        done = runs.dropna(subset=["action_accuracy"])
        for k_test in tested_on:
            data_cfg = dataclasses.replace(base.data, max_obstacles=k_test)
            found = [_transfer_score(run, data_cfg) for run in done["run"]]
            scores = [s for s in found if s is not None]
            row = {"trained on": f"<= {k_train} obstacles", "tested on": f"<= {k_test} obstacles",
                   "seeds": len(scores), "not scored": len(found) - len(scores)}
            for key, label in (("action_accuracy", "action %"), ("hard_action_accuracy", "hard-cell %")):
                row[label] = seeds_cell([s[key] for s in scores], "not run" if not found else "no checkpoint here")
            rows.append(row)
    return pd.DataFrame(rows)


def detour_drops(strata: pd.DataFrame) -> dict:
    """Per predictor: action accuracy on cells with no detour minus on cells with the largest detours."""
    part = strata[strata.stratum == "detour ratio"]
    first, last = DETOUR_LABELS[0], DETOUR_LABELS[-1]
    out = {}
    for name, g in part.groupby("predictor", sort=False):
        acc = dict(zip(g["bin"], g["action_accuracy"]))
        out[name] = (acc.get(first, np.nan), acc.get(last, np.nan))
    return out


def detour_loss_spread(strata: pd.DataFrame) -> dict:
    """Per predictor with two or more seeds (``seed_means``'s ``per seed`` column): the 95 % t half-width over seeds
    of its loss from no-detour cells to the longest detours, each seed's loss taken on its own run."""
    if "per seed" not in strata:
        return {}
    part = strata[strata.stratum == "detour ratio"]
    out = {}
    for name, g in part.groupby("predictor", sort=False):
        by_bin = dict(zip(g["bin"], g["per seed"]))
        first, last = by_bin.get(DETOUR_LABELS[0]), by_bin.get(DETOUR_LABELS[-1])
        if isinstance(first, dict) and isinstance(last, dict):
            losses = [first[s] - last[s] for s in first if s in last]
            if len(losses) > 1:
                out[name] = t_half_width(losses)
    return out


def _transfer_score(run: str, data_cfg) -> dict | None:
    """A run's test metrics on another data config's test split, kept in the evaluation store; None where
    the score is not stored and the run's checkpoint is not here to compute it."""


    path = eval_folder() / f"obstacles-{run}-{data_cfg.key}.json"
    if not path.is_file() and not RunStore().checkpoint(run).is_file():
        return None

    def compute():
        test = load_or_make_splits(data_cfg, root=data_dir() / "datasets", progress=False)["test"]
        return dict(run=run, data_config=dataclasses.asdict(data_cfg), metrics=evaluate_model(f"run:{run}", test))
    return cached_json(path, compute)["metrics"]


def transfer_losses(points: pd.DataFrame, tested_on=(10, 15), profile: str = "cpu",
                    metric: str = "hard_action_accuracy") -> dict:
    """Claim 2 (a) as numbers: for the grid's default runs (trained on <= 5 obstacles), per harder test split, the
    change in ``metric`` from their <= 5 test split, paired per seed: {k: (mean, low, high, seeds)} with a 95 %
    t-interval (NaN with one seed). Splits no run could be scored on are left out."""
    base = make_config("nav", 15, profile)
    runs = points[points.label == "default"].dropna(subset=["action_accuracy"])["run"]
    own = [_transfer_score(run, dataclasses.replace(base.data, max_obstacles=5)) for run in runs]
    out = {}
    for k in tested_on:
        harder = [_transfer_score(run, dataclasses.replace(base.data, max_obstacles=k)) for run in runs]
        diffs = [b[metric] - a[metric] for a, b in zip(own, harder) if a is not None and b is not None]
        if diffs:
            mean, h = float(np.mean(diffs)), t_half_width(diffs)
            out[k] = (mean, mean - h, mean + h, len(diffs))
    return out


def transfer_md(losses: dict, what: str = "hard-cell accuracy") -> str:
    """``transfer_losses`` in one sentence; empty while no default run of the grid is scored."""
    if not losses:
        return ""
    parts = [f"{d:+.2f} points on <= {k} obstacles" + ("" if lo != lo else f" ({lo:+.2f} to {hi:+.2f})")
             for k, (d, lo, hi, _) in losses.items()]
    seeds = min(n for *_, n in losses.values())
    return (f"Trained on at most 5 obstacles, the grid's default SPT changes {what} by {' and '.join(parts)} against "
            f"its own <= 5 test split ({seeds} seed{'s' if seeds != 1 else ''}, paired per seed).")
