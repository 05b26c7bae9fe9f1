"""Lever sweeps for reading: each sweep's findings chosen on validation, the fast goal's choice and the profile's
cell against it, runs repeated across sittings and the cores they had."""
from __future__ import annotations

import json
import math
import numpy as np
import pandas as pd
from spt.report.tables import recipe_label
from spt.store import RunStore
from spt.recipes import make_config
from spt.report.glue import seeds_cell
from spt.evaluation.metrics import welch_interval
from spt.report.matched import cores_differ
from spt.report.analysis import goal_verdict


def lever_table(df: pd.DataFrame) -> pd.DataFrame:
    """A lever sweep for reading: each point's label, validation accuracy, minutes and maps/s, and its run."""
    store = RunStore()
    maps = pd.Series([_maps_seen(store, run) for run in df["run"]], index=df.index, dtype=float)
    out = pd.DataFrame({"lever": df["label"],
                        "val action %": df["val_action_accuracy"].round(2),
                        "val hard-cell %": df["val_hard_action_accuracy"].round(2),
                        "val %Opt": df["val_pct_opt"].round(2),
                        "train minutes": (df["train_seconds"] / 60).round(1),
                        "maps/s": (maps / df["train_seconds"]).round(0),
                        "run": df["run"]})
    out.index = range(1, len(out) + 1)
    return out


def _maps_seen(store, run: str) -> float:
    """How many training maps the stored run ``run`` has processed (NaN if it is not stored)."""
    rec = store.run(run) if isinstance(run, str) else None
    return rec.maps_seen if rec is not None else float("nan")


def lever_findings(levers: pd.DataFrame | None, what: str) -> str:
    """A lever sweep whose first point is the reference: each other point's change in validation action and
    hard-cell accuracy against it, and the point a validation-based choice would take (hard cells first)."""
    if levers is None or not len(levers) or levers["val_action_accuracy"].isna().all():
        return f"The sweep on {what} has not run yet."
    done = levers.dropna(subset=["val_action_accuracy"])
    base = done.iloc[0]
    parts = [f"{r['label']}: {r['val_action_accuracy'] - base['val_action_accuracy']:+.2f} action, "
             f"{r['val_hard_action_accuracy'] - base['val_hard_action_accuracy']:+.1f} hard-cell points"
             for _, r in done.iloc[1:].iterrows()]
    best = done.loc[done["val_hard_action_accuracy"].idxmax()]
    text = f"Against {base['label']} on validation maps: " + ("; ".join(parts) if parts else "no other point stored") + "."
    if parts:
        text += (f" On validation hard cells the best point is {best['label']} ({best['val_hard_action_accuracy']:.1f} %, "
                 f"{best['val_action_accuracy']:.2f} % action).")
    missing = len(levers) - len(done)
    return text + (f" {missing} point(s) not stored yet." if missing else "")


FAST_GOAL = dict(minutes=20.0, action=99.0, hard=90.0)  # issue 10: navigation M=15 from scratch, on the test split


def at_size(levers: pd.DataFrame | None, map_size: int = 15) -> pd.DataFrame | None:
    """The points of a lever sweep trained at ``map_size`` (a point without a ``map_size`` column value takes the
    sweep's, which for the navigation lever sweeps is 15): a curriculum's small-map stage is not compared."""
    if levers is None or "map_size" not in levers:
        return levers
    return levers[levers["map_size"].fillna(map_size) == map_size].reset_index(drop=True)


def _goal_minutes(row: pd.Series, store) -> float:
    """A point's training minutes with every earlier stage of a curriculum counted (NaN for a stage not stored)."""
    rec = store.run(row["run"])
    return row["train_seconds"] / 60 + sum(r.minutes if r is not None else float("nan")
                                           for r in (rec.ancestors(store) if rec is not None else []))


def _goal_points(levers: pd.DataFrame | list | None, goal: dict, store) -> pd.DataFrame | None:
    """The stored points of one or several lever sweeps with their minutes, and whether each fits the goal's."""
    if isinstance(levers, list):
        frames = [f for f in levers if f is not None]
        levers = pd.concat(frames, ignore_index=True) if frames else None
    if levers is None or levers["val_action_accuracy"].isna().all():
        return None
    done = levers.dropna(subset=["val_action_accuracy"]).copy()
    done["goal_minutes"] = [_goal_minutes(row, store) for _, row in done.iterrows()]
    done["in_time"] = done["goal_minutes"] <= goal["minutes"]
    return done


def fast_goal_choice(levers: pd.DataFrame | list | None, goal: dict = FAST_GOAL, store=None) -> pd.Series | None:
    """The point a validation-based choice takes among one or several lever sweeps' points: the best on validation
    hard cells (then action) among those trained within the goal's minutes, or among all where none is. Minutes are
    part of the goal, not a score, so a point over them cannot be the one that meets it."""
    done = _goal_points(levers, goal, store or RunStore())
    if done is None:
        return None
    pool = done[done["in_time"]] if done["in_time"].any() else done
    return pool.sort_values(["val_hard_action_accuracy", "val_action_accuracy"], ascending=False, kind="stable").iloc[0]


def fast_goal_md(levers: pd.DataFrame | list | None, goal: dict = FAST_GOAL, store=None) -> str:
    """The point a validation-based choice takes (``fast_goal_choice``), scored on the test split against the goal:
    action and hard-cell accuracy within the minutes, where the minutes of a curriculum count every stage."""
    store = store or RunStore()
    best = fast_goal_choice(levers, goal, store)
    if best is None:
        return "The goal has not been tested yet."
    rec = store.run(best["run"])
    minutes = best["goal_minutes"]
    verdict = goal_verdict(action=best["action_accuracy"] >= goal["action"],
                           hard=best["hard_action_accuracy"] >= goal["hard"], minutes=minutes <= goal["minutes"])
    within = (f"among the points trained within {goal['minutes']:g} minutes" if best["in_time"] else
              f"no point trained within {goal['minutes']:g} minutes, so among all")
    text = (f"Chosen on validation ({within}): {best['label']}; on the test split it scores "
            f"{best['action_accuracy']:.2f} % action and {best['hard_action_accuracy']:.2f} % hard-cell accuracy after "
            f"{minutes:.1f} minutes of training in all, against the goal of {goal['action']:g} % and {goal['hard']:g} % "
            f"within {goal['minutes']:g} minutes: {verdict}.")
    core = rec.core_gflops if rec is not None else math.nan
    if not math.isnan(core):  # minutes are the sitting's: one core's speed says how fast it was
        text += f" One core of its sitting multiplied fp32 matrices at {core:.0f} GFLOP/s, as the run recorded."
    return text


def cell_goal_md(chosen: str | None, profile: str = "cpu", goal: dict = FAST_GOAL, store=None) -> str:
    """The profile's navigation M=15 SPT cell against the goal: its test accuracy and minutes, and how its
    configuration differs from the point the fast-goal choice took (run ``chosen``), the recipe's name aside."""
    store = store or RunStore()
    cfg = make_config("nav", 15, profile, "spt")
    cell = store.run(cfg.run_name)
    if cell is None or not cell.complete:
        return f"The {profile} profile's navigation M=15 cell, {cfg.run_name}, is not trained yet."
    where = f"The {profile} profile's navigation M=15 cell"
    point = store.run(chosen) if chosen else None
    if point is not None and point.name == cell.name:  # its scores are the sentence before
        return f"{where} is that run, {cell.name}, under the recipe name it was trained with ({recipe_label(cell)})."
    if point is not None:
        theirs, ours = point.config.to_dict(), cfg.to_dict()
        diff = sorted(k for k in ours if k not in ("recipe", "profile") and ours[k] != theirs.get(k))
        text = (f"{where}, {cell.name} ({recipe_label(cell)}), " +
                ("is that configuration, trained again in its own sitting: " if not diff else
                 f"differs from it in {', '.join(diff)}: "))
    else:
        text = f"{where}, {cell.name} ({recipe_label(cell)}), scores "
    minutes = cell.minutes
    action, hard = cell.metric("action_accuracy"), cell.metric("hard_action_accuracy")
    verdict = goal_verdict(action=action >= goal["action"], hard=hard >= goal["hard"], minutes=minutes <= goal["minutes"])
    text += (f"{action:.2f} % action and {hard:.2f} % hard-cell accuracy on the test split after {minutes:.1f} minutes "
             f"of training: {verdict}.")
    if not math.isnan(cell.core_gflops):
        text += f" One core of its sitting multiplied fp32 matrices at {cell.core_gflops:.0f} GFLOP/s."
    return text


def repeated_sittings(runs, store=None) -> pd.DataFrame:
    """The complete runs among ``runs`` whose configurations agree on every field but the recipe's name (the same
    fields and seed trained again, in another sitting), one row each, grouped: for a budgeted run its maps and
    accuracy depend on how fast its sitting was, and these rows show by how much."""
    store = store or RunStore()
    recs = [r for r in (store.run(n) for n in dict.fromkeys(runs) if isinstance(n, str)) if r is not None and r.complete]
    key = lambda r: json.dumps({k: v for k, v in r.config.to_dict().items() if k != "recipe"}, sort_keys=True)
    groups: dict = {}
    for r in recs:
        groups.setdefault(key(r), []).append(r)
    rows = [dict(configuration=i, run=r.name, recipe=r.config.recipe, steps=int(r.history[-1].get("step", 0)),
                 **{"train minutes": round(r.minutes, 1), "maps/s": round(r.maps_seen / r.train_seconds, 0),
                    "core GFLOP/s": r.core_gflops, "test action %": r.metric("action_accuracy"),
                    "test hard-cell %": r.metric("hard_action_accuracy")})
            for i, g in enumerate((g for g in groups.values() if len(g) > 1), 1) for r in g]
    return pd.DataFrame(rows)


def repeated_sittings_md(rows: pd.DataFrame) -> str:
    """Each repeated configuration's spread across its sittings, as a sentence (empty when there is none)."""
    parts = []
    for _, g in rows.groupby("configuration") if len(rows) else ():
        parts.append(f"{len(g)} sittings of one configuration took {g['steps'].min():,} to {g['steps'].max():,} steps "
                     f"and scored {g['test action %'].min():.2f} to {g['test action %'].max():.2f} % action, "
                     f"{g['test hard-cell %'].min():.2f} to {g['test hard-cell %'].max():.2f} % on hard cells")
    return ("; ".join(parts) + ".") if parts else ""


def lever_clock(done: pd.DataFrame) -> str:
    """The column a lever sweep's stored runs are timed by: CPU time where every one recorded it (a busy machine
    inflates wall-clock time, not CPU time), else wall-clock time."""
    return "cpu_seconds" if "cpu_seconds" in done and done["cpu_seconds"].notna().all() else "train_seconds"


LEVER_COLUMNS = {"val_action_accuracy": "validation action accuracy (%)",
                 "val_hard_action_accuracy": "validation hard-cell accuracy (%)"}


def seeded_lever_table(levers: pd.DataFrame | None) -> pd.DataFrame | None:
    """A lever sweep with seeds for reading: per point, its seeds, validation action and hard-cell accuracy
    (mean ± 95 % t-interval half-width) and training minutes (CPU-minutes where the sweep recorded them)."""
    if levers is None:
        return None
    clock = lever_clock(levers.dropna(subset=["val_action_accuracy"]))
    rows = []
    for label, g in levers.groupby("label", sort=False):
        done = g.dropna(subset=["val_action_accuracy"])
        row = {"point": label, "seeds": f"{len(done)} of {len(g)}"}
        row.update({name: seeds_cell(done[m]) for m, name in LEVER_COLUMNS.items()})
        row["CPU-minutes" if clock == "cpu_seconds" else "minutes"] = seeds_cell(done[clock] / 60)
        rows.append(row)
    return pd.DataFrame(rows)


def lever_cores(runs, store=None, spread: float = 0.15) -> str:
    """Whether the stored runs' minutes compare: one core's matmul speed per run, as recorded (a lever's minutes
    are only the same work on equally fast cores; points trained in other sittings may not be). Figures timed once
    on the wall clock (runs stored before the thread's CPU clock was used) are too coarse to judge."""
    store = store or RunStore()
    records = [r for r in map(store.run, runs) if r is not None]
    timed = [r for r in records if r.core_clock]
    if not timed:
        return " The runs do not record how fast their cores were, so their minutes compare only within one sitting."
    speeds = [r.core_gflops for r in timed]
    wall = sum(r.core_clock == "wall" for r in timed)
    lo, hi = min(speeds), max(speeds)
    older = len(records) - len(timed)
    tail = f"; {older} run(s) do not record it" if older else ""
    tail += f"; {wall} timed once on the wall clock, a coarse figure" if wall else ""
    if cores_differ(speeds, [r.core_clock for r in timed], spread):
        return (f" One core's matmul speed, as the runs recorded it, ranged {lo:.0f}–{hi:.0f} GFLOP/s{tail}: the "
                f"minutes are not the same work, so compare them with care.")
    return f" One core's matmul speed, as the runs recorded it: {lo:.0f}–{hi:.0f} GFLOP/s{tail}."


def _seeds(n: int) -> str:
    return f"{n} seed" + ("" if n == 1 else "s")


def seeded_lever_findings(levers: pd.DataFrame | None, what: str) -> str:
    """A lever sweep with seeds whose first point is the reference: each other point against it on validation
    action and hard-cell accuracy (Welch's 95 % interval of the difference of means) and in training minutes."""
    if levers is None or levers["val_action_accuracy"].isna().all():
        return f"The sweep on {what} has not run yet."
    done = levers.dropna(subset=["val_action_accuracy"])
    groups = list(done.groupby("label", sort=False))
    (ref_label, ref), parts = groups[0], []
    clock = lever_clock(done)
    for label, g in groups[1:]:
        bits = []
        for m, name in (("val_action_accuracy", "action"), ("val_hard_action_accuracy", "hard-cell")):
            d, lo, hi = welch_interval(g[m], ref[m])
            bits.append(f"{d:+.2f} {name} points" + (f" ({lo:+.2f} to {hi:+.2f})" if not np.isnan(lo) else " (one seed)"))
        ratio = g[clock].mean() / ref[clock].mean()
        parts.append(f"{label}: {', '.join(bits)}, in {ratio:.2f}× the {'CPU-' if clock == 'cpu_seconds' else ''}"
                     f"minutes ({_seeds(len(g))})")
    text = f"Against {ref_label} ({_seeds(len(ref))}) on validation maps: " + ("; ".join(parts) or "no other point stored") + "."
    text += lever_cores(done["run"]) if "run" in done else ""
    missing = len(levers) - len(done)
    return text + (f" {missing} run(s) not stored yet." if missing else "")
