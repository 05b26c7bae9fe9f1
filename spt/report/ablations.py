"""The reproduction's ablation grids, re-run with seeds (``sweeps/ablations.yaml``): one row per axis value,
the reproduction's one-seed numbers beside our mean ± 95 % t-interval over seeds, cost per point."""
from __future__ import annotations

import math

import pandas as pd

from spt.paper import REPRO_ABLATIONS
from spt.store import RunStore
from spt.report.glue import listed, seeds_cell
from spt.evaluation.metrics import welch_interval
from spt.report.matched import NOT_LEARNED, SWEEP_DIR
from spt.models import build_model, model_kwargs
from spt.runs.sweep import load_spec, sweep_file, sweep_points
from spt.recipes import make_config
import dataclasses
from spt.evaluation.metrics import holm, welch_p
from spt.evaluation.scoring import score, score_on

SWEEP = "ablations"


def _parameters(cfg) -> int:
    return sum(p.numel() for p in build_model(cfg.model, cfg.map_size, **model_kwargs(cfg)).parameters())


def ablation_points(name: str = SWEEP, store: RunStore | None = None) -> pd.DataFrame:
    """Every planned point of the sweep, one row per seed: its axis and value, and its run's results if stored
    (``minutes``: the run's CPU-minutes, which a busy machine does not inflate as it does wall-clock time)."""
    store = store or RunStore()
    rows = []
    for point, cfg, run in sweep_points(sweep_file(name)):  # the runs its CSV names
        label = point.get("label", "")
        axis = next((k for k in REPRO_ABLATIONS if label.startswith(k)), None)  # labels name their axis
        rec = store.run(run)
        done = rec is not None and rec.complete
        rows.append(dict(label=label, axis=axis, value=point.get(axis) if axis else None, seed=cfg.seed,
                         recipe=cfg.recipe, effective_batch=cfg.batch_size * cfg.grad_accumulation, run=run,
                         status=rec.status.value if rec else "not run",
                         parameters=_parameters(cfg), minutes=rec.cpu_seconds / 60 if done else math.nan,
                         action_accuracy=rec.metric("action_accuracy") if rec else math.nan,
                         hard_action_accuracy=rec.metric("hard_action_accuracy") if rec else math.nan,
                         pct_opt=rec.metric("pct_opt") if rec else math.nan, max_obstacles=cfg.data.max_obstacles,
                         val_loss=rec.best_point.get("val_loss", math.nan) if done else math.nan))
    return pd.DataFrame(rows)


def grid_recipe(points: pd.DataFrame) -> str:
    """The recipe of the grid's default point: "our recipe", against which the paper-recipe points stand apart."""
    default = points[points.label == "default"]
    if len(default):
        return str(default["recipe"].iloc[0])
    return make_config("nav", 15, "cpu").recipe


def grid_base(points: pd.DataFrame):
    """The configuration the grid's axes vary from: navigation M=15 under the grid's own recipe (its default
    point's), not the profile's recipe of today (a grid run under an older recipe keeps its head count, say)."""
    return make_config("nav", 15, "cpu", overrides={"recipe": grid_recipe(points)})


def grid_budget(name: str = SWEEP) -> str:
    """What every point of a grid trains on, read off its default point: maps, epochs, validation maps."""
    point = next(p for p in load_spec(SWEEP_DIR / f"{name}.yaml")["points"] if p.get("label") == "default")
    maps, epochs = point.get("train_maps", 0), point.get("epochs", 1)
    def n(x):
        return f"{x:,}".replace(",", " ")
    minutes = point.get("budget_minutes")
    text = (f"the first {n(maps)} training maps of navigation M=15 for {'at most ' if minutes else ''}{epochs} "
            f"epoch{'s' if epochs != 1 else ''}, chosen on the first {n(point.get('val_maps', 0))} validation maps")
    return f"{minutes:g} CPU-minutes of one core on {text}" if minutes else text


def axis_values(points: pd.DataFrame, axis: str) -> list:
    """The values an axis shows, sorted: the reproduction's, the grid's default and those the grid's recipe trains
    (today's grid adds 1 and 2 heads, say)."""
    base = grid_base(points)
    ours = points[(points.axis == axis) & (points.recipe == base.recipe)]["value"].dropna()
    return sorted({*REPRO_ABLATIONS[axis], getattr(base, axis), *(int(v) if float(v).is_integer() else v for v in ours)})


def ablation_table(points: pd.DataFrame) -> pd.DataFrame:
    """Per axis value: the reproduction's accuracy and validation loss, our seeds, action, hard-cell and %Opt
    as mean ± half-width, validation loss, minutes and parameters. The default point stands in every axis
    at the default's value."""
    base = grid_base(points)
    default = points[points.label == "default"]
    ours = points[points.recipe == base.recipe]
    rows = []
    for axis, values in REPRO_ABLATIONS.items():
        for value in axis_values(points, axis):
            acc, loss = values.get(value, (math.nan, math.nan))
            if value == getattr(base, axis):
                g = default
            else:
                g = ours[(ours.axis == axis) & (ours.value == value)]
            done = g.dropna(subset=["action_accuracy"])
            row = {"axis": axis, "value": value, "theirs %": acc, "their val loss": loss,
                   "seeds": f"{len(done)} of {len(g)}" if len(g) else "not in the grid"}
            for m, label in (("action_accuracy", "action %"), ("hard_action_accuracy", "hard-cell %"),
                             ("pct_opt", "%Opt")):
                row[label] = seeds_cell(done[m])
            bar = bars(int(g["max_obstacles"].iloc[0]) if len(g) else base.data.max_obstacles)
            row["heuristic %"] = bar["heuristic"]
            row["learned?"] = ("—" if not len(done) else "yes" if done["action_accuracy"].mean() > bar["heuristic"]
                               else NOT_LEARNED)
            row["val loss"] = done["val_loss"].mean() if len(done) else math.nan
            row["CPU-min a run"] = done["minutes"].mean() if len(done) else math.nan
            row["parameters"] = int(g["parameters"].iloc[0]) if len(g) else None
            rows.append(row)
    for label, g in ours[ours["axis"].isna() & (ours.label != "default")].groupby("label", sort=False):
        rows.append(_off_axis_row(label, g))  # a point varying several fields (the reproduction's combined best)
    return pd.DataFrame(rows)


def _off_axis_row(label: str, g: pd.DataFrame) -> dict:
    """``ablation_table``'s row for a point off the axes: its label as the value, no number of the reproduction's."""
    done = g.dropna(subset=["action_accuracy"])
    heuristic = bars(int(g["max_obstacles"].iloc[0]))["heuristic"]
    return {"axis": "several", "value": label, "theirs %": math.nan, "their val loss": math.nan,
            "seeds": f"{len(done)} of {len(g)}", "action %": seeds_cell(done["action_accuracy"]),
            "hard-cell %": seeds_cell(done["hard_action_accuracy"]), "%Opt": seeds_cell(done["pct_opt"]),
            "heuristic %": heuristic, "learned?": ("—" if not len(done) else "yes" if
                                                   done["action_accuracy"].mean() > heuristic else NOT_LEARNED),
            "val loss": done["val_loss"].mean() if len(done) else math.nan,
            "CPU-min a run": done["minutes"].mean() if len(done) else math.nan,
            "parameters": int(g["parameters"].iloc[0])}


def bars(max_obstacles: int, profile: str = "cpu") -> dict:
    """The bars a grid point trained on at most ``max_obstacles`` obstacles must clear, on its own test split:
    the obstacle-blind Euclidean heuristic's action accuracy and the random valid action's hard-cell accuracy."""

    data = dataclasses.replace(make_config("nav", 15, profile).data, max_obstacles=max_obstacles)
    return dict(heuristic=score_on("euclidean", data, profile=profile)["metrics"]["action_accuracy"],
                chance_hard=score_on("random", data, profile=profile)["metrics"]["hard_action_accuracy"])


def grid_learned_md(points: pd.DataFrame) -> str:
    """Whether the grid's points under our recipe learned more than the obstacle-blind heuristic at the grid's budget, and
    how their hard-cell accuracy compares with a random valid action's, from the stored seeds."""
    done = points.dropna(subset=["action_accuracy"])
    done = done[done["recipe"] == grid_recipe(points)]  # the paper-recipe points have a verdict of their own
    if not len(done):
        return "No point of the grid is stored yet."
    rows = []
    for label, g in done.groupby("label", sort=False):
        bar = bars(int(g["max_obstacles"].iloc[0]))
        rows.append(dict(label=label, above=g["action_accuracy"].mean() > bar["heuristic"],
                         margin=g["action_accuracy"].mean() - bar["heuristic"],
                         hard=g["hard_action_accuracy"].mean(), chance=bar["chance_hard"]))
    above = [r for r in rows if r["above"]]
    lo, hi = min(r["margin"] for r in rows), max(r["margin"] for r in rows)
    text = (f"Under our recipe, {len(above)} of {len(rows)} stored points clear the obstacle-blind Euclidean heuristic on their own test "
            f"split (mean action accuracy minus the heuristic's: {lo:+.2f} to {hi:+.2f} points). ")
    hard_lo, hard_hi = min(r["hard"] for r in rows), max(r["hard"] for r in rows)
    chance = sorted({round(r["chance"], 2) for r in rows})
    text += (f"On hard cells the points score {hard_lo:.2f}–{hard_hi:.2f} %, where a random valid action scores "
             f"{', '.join(f'{c:.2f}' for c in chance)} %. ")
    if hi < 1.0:  # no point is clearly above the heuristic
        theirs = [acc for values in REPRO_ABLATIONS.values() for acc, _ in values.values() if acc > 60]
        text += ("No point clears it by a full point: at this budget the grid compares models that have learned the "
                 "heuristic's straight line but not yet "
                 "to route around obstacles: it says what an axis costs, and little about what it buys once SPT plans. "
                 f"The reproduction's grid was as flat: {min(theirs):.2f}–{max(theirs):.2f} % by its own metric on "
                 "every point but the collapsed 12-layer run.")
    return text


def paper_recipe_points(points: pd.DataFrame) -> pd.DataFrame:
    """The points trained under another recipe than the grid's (the 12-layer paper-recipe question), per seed."""
    other = points[points.recipe != grid_recipe(points)]
    base_batch = make_config("nav", 15, "cpu", overrides={"recipe": "paper"}).batch_size  # the paper's own batch
    other = other.assign(point=[f"{int(v) if float(v).is_integer() else v} layers, {r} recipe"
                                + (f", effective batch {b}" if b != base_batch else "")
                                for v, r, b in zip(other["value"], other["recipe"], other["effective_batch"])])
    return other[["point", "seed", "status", "action_accuracy", "hard_action_accuracy", "val_loss", "minutes"]].rename(
        columns={"action_accuracy": "action %", "hard_action_accuracy": "hard-cell %", "val_loss": "val loss", "minutes": "CPU-minutes"})


def total_cpu_hours(points: pd.DataFrame) -> float:
    """The stored runs' CPU time, summed, in hours."""
    return float(points["minutes"].sum(skipna=True) / 60)


def twelve_layer_verdict(points: pd.DataFrame, profile: str = "cpu") -> str:
    """The 12-layer question from the stored grid: 12 layers under our recipe and under the paper's, each against
    the 5-layer default and the chance policy, and what the difference says."""
    ours_recipe = grid_recipe(points)

    def group(g):
        done = g.dropna(subset=["action_accuracy"])
        return done if len(done) else None
    default = group(points[points.label == "default"])
    ours = group(points[(points.axis == "layers") & (points.value == 12) & (points.recipe == ours_recipe)])
    paper = group(points[(points.axis == "layers") & (points.value == 12) & (points.recipe != ours_recipe)])
    control = group(points[(points.axis == "layers") & (points.value == 5) & (points.recipe != ours_recipe)])
    if ours is None and paper is None:
        return "Neither 12-layer point is stored yet."
    chance = score("random", "nav", 15, profile)["metrics"]["action_accuracy"]
    parts = []
    for name, g in (("the 5-layer default", default), ("12 layers under our recipe", ours),
                    ("5 layers under the paper's recipe", control), ("12 layers under the paper's recipe", paper)):
        if g is not None:
            parts.append(f"{name} {seeds_cell(g['action_accuracy'])} % (validation loss "
                         f"{g['val_loss'].mean():.3g}, {len(g)} seed{'s' if len(g) > 1 else ''})")
    text = "Test action accuracy: " + "; ".join(parts) + f"; the random valid action scores {chance:.2f} %."
    if paper is not None and control is not None and paper["action_accuracy"].mean() < chance + 10 \
            and control["action_accuracy"].mean() < chance + 10:
        text += (" Under the paper's recipe 5 layers end near the chance policy too, so at this budget the collapse "
                 "comes from the recipe (post-norm, SGD at learning rate 1.0), not from the depth.")
    elif paper is not None and paper["action_accuracy"].mean() < chance + 10:
        text += " Under the paper's recipe 12 layers collapse as the reproduction's run did: the model ends near the chance policy."
        if control is not None:
            text += (f" The same recipe at 5 layers stays well above chance ({control['action_accuracy'].mean():.2f} %), "
                     "so it is the depth that collapses under it.")
        text += (" The likely mechanism (Xiong et al., 2020; not measured here): post-norm leaves no identity path "
                 "through the stack, so a deep one starts with large gradients near its output, which SGD at learning "
                 "rate 1.0 without warm-up can turn into a constant prediction. Pre-norm keeps the identity path"
                 + (", and the same depth trains under our recipe here." if ours is not None else "."))
    elif paper is not None:
        text += " Under the paper's recipe 12 layers do not collapse at this budget, so the reproduction's collapse is not reproduced here."
    if ours is not None and default is not None:
        d = ours["action_accuracy"].mean() - default["action_accuracy"].mean()
        text += f" Under our recipe 12 layers change action accuracy by {d:+.2f} points against 5 layers, at " \
                f"{ours['minutes'].mean() / max(default['minutes'].mean(), 1e-9):.1f}× the minutes."
    return text


AXIS_METRICS = (("action_accuracy", "action"), ("hard_action_accuracy", "hard-cell"))


def axis_differences(points: pd.DataFrame, level: float = 0.05) -> pd.DataFrame:
    """Every point of the grid's recipe against its default, on action and hard-cell accuracy: the difference of
    means, Welch's 95 % interval, its p-value and Holm's adjustment over the whole family (every point and both
    metrics), and whether it "changes" the metric (adjusted p below ``level``). Points with fewer than two seeds on
    either side are listed, untested."""
    base = grid_base(points)
    done = points[points.recipe == base.recipe].dropna(subset=["action_accuracy"])
    default = done[done.label == "default"]
    rows = []
    for label, g in done[done.label != "default"].groupby("label", sort=False):
        for metric, name in AXIS_METRICS:
            d, lo, hi = welch_interval(g[metric], default[metric])
            rows.append(dict(point=label, axis=g["axis"].iloc[0], value=g["value"].iloc[0], metric=name,
                             seeds=len(g), difference=d, low=lo, high=hi, p=welch_p(g[metric], default[metric])))
    out = pd.DataFrame(rows, columns=["point", "axis", "value", "metric", "seeds", "difference", "low", "high", "p"])
    out["Holm p"] = holm(out["p"]) if len(out) else []
    out["changes?"] = [("untested (fewer than two seeds)" if math.isnan(q) else "yes" if q < level else "no")
                       for q in out["Holm p"]]
    return out


def shown_axis_differences(table: pd.DataFrame) -> pd.DataFrame:
    """``axis_differences`` for reading: signed differences, the interval as one cell, p-values to three places."""
    def interval(lo, hi):
        return "—" if math.isnan(lo) else f"{lo:+.2f} to {hi:+.2f}"
    return pd.DataFrame({"point": table["point"], "metric": table["metric"], "seeds": table["seeds"],
                         "difference": [f"{d:+.2f}" for d in table["difference"]],
                         "95 % interval": [interval(lo, hi) for lo, hi in zip(table["low"], table["high"])],
                         "Welch p": [f"{p:.3f}" if p == p else "—" for p in table["p"]],
                         "Holm p": [f"{p:.3f}" if p == p else "—" for p in table["Holm p"]],
                         "changes?": table["changes?"]})


def _value(v) -> str:
    return f"{int(v)}" if float(v).is_integer() else f"{v:g}"


def axis_findings(points: pd.DataFrame) -> str:
    """What each axis changes, from the stored seeds (``axis_differences``): a value "changes" a metric only where
    its difference from the default survives Holm's correction over the whole grid; the Welch interval is given
    beside. Values with fewer than two seeds on either side are said to be undecided."""
    base = grid_base(points)
    table = axis_differences(points)
    sentences, quiet = [], []  # quiet: the axes none of whose values changes anything, said in one sentence
    n_tests = int(table["Holm p"].notna().sum()) if len(table) else 0
    for axis in REPRO_ABLATIONS:
        mine = table[table["axis"] == axis]
        found = [f"{axis} {_value(r['value'])} {'raises' if r['difference'] > 0 else 'lowers'} {r['metric']} accuracy "
                 f"by {abs(r['difference']):.2f} points ({r['low']:+.2f} to {r['high']:+.2f}, Holm-adjusted p "
                 f"{r['Holm p']:.3f})" for r in mine[mine["changes?"] == "yes"].to_dict("records")]
        default_value = getattr(base, axis)
        values = [v for v in REPRO_ABLATIONS[axis] if v != default_value] + \
            [v for v in dict.fromkeys(mine["value"]) if v not in REPRO_ABLATIONS[axis]]
        undecided = [v for v in values if (mine[mine["value"] == v]["changes?"].str.startswith("untested")).all()]
        unchanged = [v for v in values if v not in undecided and not (mine[mine["value"] == v]["changes?"] == "yes").any()]
        if found:
            sentences.append("; ".join(found) + f" against {axis} {default_value}.")
        if unchanged and not found and not undecided:
            quiet.append(f"{axis} (from {default_value})")
        elif unchanged:
            many = len(unchanged) > 1
            sentences.append(f"{axis} {', '.join(map(_value, unchanged))} {'move' if many else 'moves'} neither action nor "
                             f"hard-cell accuracy significantly from {axis} {default_value}.")
        if undecided:
            sentences.append(f"{axis} {', '.join(map(_value, undecided))}: fewer than two seeds stored, undecided.")
    if quiet:
        sentences.insert(0, f"No tested value of {listed(quiet, 'or')} moves action or hard-cell accuracy significantly.")
    for label, mine in table[table["axis"].isna()].groupby("point", sort=False):  # points off the axes
        sentences.append(_off_axis_sentence(label, mine))
    if n_tests:
        sentences.append(f"(Holm's correction over the {n_tests} tests of the grid, at a family-wise level of 5 %.)")
    return " ".join(sentences)


def _off_axis_sentence(label: str, rows: pd.DataFrame) -> str:
    """What a point that varies several fields at once (the reproduction's combined best) changes, as one sentence."""
    if rows["changes?"].str.startswith("untested").all():
        return f"{label.capitalize()}: fewer than two seeds stored, undecided."
    parts = [f"{r['metric']} {r['difference']:+.2f} points ({r['low']:+.2f} to {r['high']:+.2f}, Holm-adjusted p "
             f"{r['Holm p']:.3f}{', significant' if r['changes?'] == 'yes' else ''})" for r in rows.to_dict("records")]
    return f"{label.capitalize()} against the default: " + "; ".join(parts) + "."

