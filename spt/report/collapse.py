"""Why the planning-loss mapper draws an empty map, and the lever that starts it where the loss can teach it: the
planning-loss landscape through the frozen SPT (``spt.evaluation.landscape``) and the initialisation sweep."""
from __future__ import annotations

import pandas as pd

from spt.errors import SPTError
from spt.evaluation.landscape import live_zone, planning_loss_landscape
from spt.recipes import make_config
from spt.report.mapping import chapter_planner
from spt.report.regimes import mapper_maps
from spt.runs.sweep import SWEEPS, sweep_point_records
from spt.store import RunRecord

LEVER_SWEEP = "mapper_levers"
LANDSCAPE_MAPS = 64


def collapse_landscape(profile: str = "cpu", planner: str | None = None) -> pd.DataFrame | None:
    """The landscape on the first validation maps through ``planner`` (default: the frozen SPT the regime and lever
    sweeps train through, the profile's Table 1 cell); None where that run is not in the store."""
    cfg = make_config("nav", 15, profile, "mapper", overrides={"planner_run": planner} if planner else None)
    val, _ = mapper_maps(cfg.data, LANDSCAPE_MAPS, 1)
    try:
        return planning_loss_landscape(cfg.planner_run, val)
    except SPTError:
        return None


FIRST_SWEEP = "mappers_lean"  # sweeps/archive/mappers_lean.yaml: Claim 3's first sweep, through the lean SPT


def first_sweep_landscape(profile: str = "cpu") -> pd.DataFrame | None:
    """The landscape through the planner of Claim 3's first (archived) mapper sweep, where that is another run."""
    first = chapter_planner(profile, FIRST_SWEEP)
    if first == make_config("nav", 15, profile, "mapper").planner_run:
        return None
    return collapse_landscape(profile, first)


def landscape_frame(land: pd.DataFrame) -> pd.DataFrame:
    """The landscape for reading: one row per soft map, the loss and the two mean gradients."""
    return land.rename(columns={"map": "soft map", "value": "a or p", "loss": "planning loss",
                                "grad_obstacles": "gradient at obstacle cells", "grad_free": "gradient at free cells"})


def collapse_md(land: pd.DataFrame | None, first: pd.DataFrame | None = None) -> str:
    """The landscape in a few sentences: flat near the empty map, steep at PyTorch's initial 0.5, the live zone;
    ``first``, the landscape through the first sweep's planner, for contrast."""
    if land is None:
        return "The mapper's frozen planner is not in the store at this profile, so its loss landscape is not shown."
    scaled, uniform = (land[land["map"] == k].set_index("value") for k in ("true map x a", "uniform p"))
    zone = live_zone(land)
    wrong = scaled[(scaled.grad_obstacles > 0) & (scaled.index < 1)].index
    text = f"Through this planner the planning loss is {scaled.loss.iloc[0]:.2f} on an empty map and {scaled.loss.iloc[-1]:.2f} on the true one"
    if len(wrong):
        text += (f", but it is flat in between up to a = {max(wrong):g}: there, adding obstacle probability at the "
                 f"true obstacle cells *raises* the loss (mean gradient up to {scaled.grad_obstacles[wrong].max():+.1e}), "
                 "so a mapper that reaches an empty map has no way back. ")
    else:
        text += ", and from the empty map on the gradient at the true obstacle cells is negative (more obstacle there lowers the loss). "
    if 0.5 in uniform.index:
        text += (f"A mapper at PyTorch's initialisation starts near 0.5 wherever a view reaches, where the loss is "
                 f"{uniform.loss[0.5]:.0f} and the gradient is "
                 f"{'positive at obstacle and free cells alike: its first steps push the whole map down' if uniform.grad_obstacles[0.5] > 0 else 'negative at obstacle cells'}. ")
    text += (f"The gradient tells obstacles from free cells (negative at obstacles, positive at free cells) only for "
             f"uniform maps at p = {', '.join(f'{p:g}' for p in zone)}." if zone else
             "No uniform map gives a gradient that tells obstacles from free cells.")
    if first is not None:
        f0 = first[first["map"] == "true map x a"].set_index("value")
        text += (f" Through the planner of Claim 3's first sweep (the `lean`-recipe SPT, "
                 f"`sweeps/archive/{FIRST_SWEEP}.yaml`) the gradient at the true obstacle cells of an "
                 f"empty map is {f0.grad_obstacles.iloc[0]:+.1e}: "
                 f"{'negative, so its mapper could leave the empty map' if f0.grad_obstacles.iloc[0] < 0 else 'also positive'}.")
    return text


BUDGET_SWEEP = "mapper_levers_budget"  # the chosen start trained 2x and 4x longer, and at 3x the learning rate


def init_levers(store=None, sweep: str = LEVER_SWEEP) -> pd.DataFrame:
    """A lever sweep's points (the initialisation sweep by default): validation hard-cell accuracy and obstacle IoU
    of the checkpoint each run kept, its test scores; "not run" where a point's run is not stored."""
    rows, default_lr = [], make_config("nav", 15, "cpu", "mapper").lr  # the sweep's profile and the mapper recipe's rate
    for point, _, name, rec in sweep_point_records(SWEEPS / f"{sweep}.yaml", store):
        r = RunRecord.from_dict(rec) if rec else None
        done = r is not None and r.complete
        best = (rec or {}).get("best", {}).get("step")  # the checkpoint the run kept (its own validation loss)
        last = next((h for h in r.history if h.get("step") == best), r.history[-1]) if done and r.history else {}
        rows.append({"point": point["label"], "supervision": point.get("mapper_loss", "planning"),
                     "view features": point.get("mapper_pool", "mean"),
                     "initial obstacle probability": point.get("mapper_init", 0.0) or "PyTorch's",
                     "lr": f'{point.get("lr", default_lr):g}',
                     "validation hard-cell %": last.get("val_hard_action_accuracy", "not run"),
                     "validation obstacle IoU %": last.get("val_obstacle_iou", "not run"),
                     "test action %": r.metric("action_accuracy") if done else "not run",
                     "test hard-cell %": r.metric("hard_action_accuracy") if done else "not run",
                     "test obstacle IoU %": r.metric("obstacle_iou") if done else "not run", "_run": name})
    return pd.DataFrame(rows)


def chosen_init(levers: pd.DataFrame) -> dict | None:
    """The planning-loss point best on validation hard-cell accuracy (then obstacle IoU) among the stored ones, or
    None (map supervision is the upper bound, not a candidate)."""
    done = levers[(levers["validation hard-cell %"] != "not run") & (levers["supervision"] == "planning")]
    if not len(done):
        return None
    best = done.sort_values(["validation hard-cell %", "validation obstacle IoU %"], ascending=False).iloc[0]
    return best.to_dict()


def init_choice_md(chosen: dict | None, levers: pd.DataFrame) -> str:
    """Which start validation chose, against PyTorch's initialisation, with its test scores."""
    if chosen is None:
        return "None of its points is in the store at this profile yet."
    left = int((levers["validation hard-cell %"] == "not run").sum())
    base = levers[levers["initial obstacle probability"] == "PyTorch's"]
    base_text = ""
    if len(base) and base.iloc[0]["validation hard-cell %"] != "not run":
        b = base.iloc[0]
        base_text = (f" (PyTorch's initialisation: {b['validation hard-cell %']:.2f} % and "
                     f"{b['validation obstacle IoU %']:.2f} %)")
    if chosen["initial obstacle probability"] == "PyTorch's":
        text = f"On validation no start beats PyTorch's initialisation{base_text}."
    else:
        text = (f"On validation the best planning-loss point starts every cell at obstacle probability "
                f"{chosen['initial obstacle probability']:g} (learning rate {chosen['lr']}, view features "
                f"{'kept whole' if chosen.get('view features') == 'flatten' else 'averaged'}): hard cells "
                f"{chosen['validation hard-cell %']:.2f} % and obstacle IoU {chosen['validation obstacle IoU %']:.2f} %"
                f"{base_text}; on the test maps it scores {chosen['test action %']:.2f} % action, "
                f"{chosen['test hard-cell %']:.2f} % hard cells and {chosen['test obstacle IoU %']:.2f} % obstacle IoU.")
    return text + (f" {left} of the sweep's {len(levers)} points are not run yet." if left else "")


def lever_outcome_md(chosen: dict | None, levers: pd.DataFrame, heuristic_action: float) -> str:
    """What the chosen start gives against map supervision and the obstacle-blind heuristic's action accuracy."""
    if chosen is None:
        return ""
    upper = levers[(levers["supervision"] == "map") & (levers["view features"] == chosen.get("view features"))]
    up = upper.iloc[0] if len(upper) and upper.iloc[0]["test obstacle IoU %"] != "not run" else None
    text = (f"The planning-loss mapper now draws part of the map (obstacle IoU {chosen['test obstacle IoU %']:.2f} %"
            + (f", the map-supervised one {up['test obstacle IoU %']:.2f} %" if up is not None else "") + "), ")
    if chosen["test action %"] > heuristic_action:
        return text + (f"and its action accuracy ({chosen['test action %']:.2f} %) is above the obstacle-blind "
                       f"heuristic's ({heuristic_action:.2f} %): it has learned.")
    return text + (f"but its action accuracy ({chosen['test action %']:.2f} %) stays at or under the obstacle-blind "
                   f"heuristic's ({heuristic_action:.2f} %), so by this book's rule it has not learned enough for its "
                   "comparison with classical mapping to count.")


def budget_lever_md(budget: pd.DataFrame, chosen: dict | None, heuristic_action: float) -> str:
    """Whether more training or a higher rate lifts the chosen planning-loss start (``BUDGET_SWEEP``): the point best
    on validation hard cells against the start itself, then its test action accuracy against the heuristic's."""
    done = budget[(budget["validation hard-cell %"] != "not run") & (budget["supervision"] == "planning")]
    best = chosen_init(budget)  # the same choice as the start's: validation hard cells, then obstacle IoU
    if chosen is None or best is None:
        return f"Whether more training helps (`sweeps/{BUDGET_SWEEP}.yaml`) is not run yet."
    parts = ", ".join(f"{r['point'].split(', ')[-1]} {r['validation hard-cell %']:.2f} %" for _, r in done.iterrows())
    text = (f"Trained longer or faster from that start (`sweeps/{BUDGET_SWEEP}.yaml`), its validation hard cells read "
            f"{parts} (the start itself: {chosen['validation hard-cell %']:.2f} %). ")
    if best["validation hard-cell %"] <= chosen["validation hard-cell %"]:
        text += "None improves on the start on validation, so budget is not what holds the mapper back."
    else:
        above = best["test action %"] > heuristic_action
        text += (f"The best on validation ({best['point'].split(', ')[-1]}) scores {best['test action %']:.2f} % action "
                 f"on the test maps, {'above' if above else 'still at or under'} the obstacle-blind heuristic's "
                 f"{heuristic_action:.2f} %" + (": more budget lets it learn." if above else ": more budget alone "
                                                  "does not make it learn."))
    left = int((budget["validation hard-cell %"] == "not run").sum())
    return text + (f" {left} of its {len(budget)} points are not run yet." if left else "")
