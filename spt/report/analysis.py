"""Summaries the chapters state in words: dataset statistics, the metric comparison, the claims."""
from __future__ import annotations


import pandas as pd

from spt.data.datasets import generate, load_or_make_splits
from spt.evaluation.metrics import evaluate, hard_cells, strict_scores
from spt.paper import SETTING_LABELS, SETTINGS, TABLE1
from spt.report.curves import Trend, curve_trend
from spt.report.tables import find_run
from spt.evaluation.scoring import PEER_CHECKPOINTS, load_predictor, peer_score, score
from spt.evaluation.splits import mean_distance_mse
from spt.store import RunStore, cached_json, data_dir, eval_folder
from spt.config import effective_train_maps, field_defaults
from spt.recipes import make_config, recipe_fields
from spt.report.figures import hardest_maps, plot_hard_maps
from spt.report.protocol import protocol_report, seed_runs
from spt.models.inference import load_run_model, predict


def dataset_statistics(num: int = 1000, seed: int = 0, settings=SETTINGS) -> pd.DataFrame:
    """Per setting, over ``num`` fresh maps: obstacle density, unreachable share, distances, hard cells; kept in the
    evaluation store (``dataset-statistics-n<num>-s<seed>.json``), so a chapter reads the draw instead of making it."""
    key = [list(s) for s in settings]
    rec = cached_json(eval_folder() / f"dataset-statistics-n{int(num)}-s{int(seed)}.json",
                      lambda: dict(settings=key, **_draw_statistics(num, seed, settings)),
                      lambda r: r.get("settings") == key and "columns" in r)
    table = pd.DataFrame(rec["rows"], index=rec["index"])[rec["columns"]].round(2)  # the store sorts keys: reorder
    return table.astype({c: int for c in ("maps", "max steps to goal")})


def _draw_statistics(num: int, seed: int, settings) -> dict:
    rows = {}
    for task, M in settings:
        d = generate(task, M, num, seed, progress=False)
        free = d.labels != -1
        counted = d.labels >= 1
        hard = hard_cells(d.labels, d.goals, d.wrap)
        rows[SETTING_LABELS[(task, M)]] = {
            "maps": num,
            "obstacle cells (%)": 100 * (~free).mean(),
            "free cells that cannot reach the goal (%)": 100 * (d.labels == -2).sum() / free.sum(),
            "mean steps to goal": d.labels[counted].mean(),
            "max steps to goal": int(d.labels.max()),
            "hard cells (% of counted)": 100 * hard.sum() / counted.sum(),
            "maps with no hard cell (%)": 100 * (hard.reshape(num, -1).sum(1) == 0).mean(),
        }
    columns = list(next(iter(rows.values())))
    return dict(index=list(rows), columns=columns,
                rows=[{k: v.item() if hasattr(v, "item") else v for k, v in row.items()} for row in rows.values()])


def metric_comparison(profile: str = "cpu", settings=SETTINGS, specs=("oracle", "euclidean", "manhattan")) -> pd.DataFrame:
    """Our action accuracy against the reproduction's accuracy function on the same predictions."""
    rows = []
    for task, M in settings:
        for spec in specs:
            m = score(spec, task, M, profile)["metrics"]
            rows.append(dict(setting=SETTING_LABELS[(task, M)], predictor=spec.split(":")[0] if ":" in spec else spec,
                             action_accuracy=m["action_accuracy"], hard_action_accuracy=m["hard_action_accuracy"],
                             repro_accuracy=m["repro_accuracy"], hard_cell_share=m["hard_cell_share"]))
    return pd.DataFrame(rows).round(2)


def peer_rescoring(profile: str = "cpu") -> pd.DataFrame | None:
    """The reproduction's released checkpoints on our test sets (stored scores, or scored now from the
    files); None when neither is there."""
    rows = []
    for (task, M), name in PEER_CHECKPOINTS.items():
        rec = peer_score(task, M, profile)
        if rec is None:
            continue
        m = rec["metrics"]
        rows.append(dict(setting=SETTING_LABELS[(task, M)], checkpoint=name, **{
            k: m[k] for k in ("action_accuracy", "hard_action_accuracy", "pct_opt", "pct_suc", "repro_accuracy", "mse")}))
    return pd.DataFrame(rows).round(2) if rows else None


def curve_status(history: pd.DataFrame, metrics=("val_action_accuracy", "val_hard_action_accuracy"),
                 tol: float = 0.05) -> str:
    """In words: were the learning curves (action and hard-cell accuracy) still moving at the last evaluation?"""
    if history is None or len(history) < 2:
        return "has too few evaluations to tell whether it was still improving"
    names = {"val_action_accuracy": "action accuracy", "val_hard_action_accuracy": "hard-cell accuracy",
             "val_pct_opt": "%Opt"}
    parts = [f"{names.get(m, m)} {history[m].iloc[-2]:.2f} → {history[m].iloc[-1]:.2f}" for m in metrics if m in history]
    trends = [curve_trend(history, m, tol).trend for m in metrics if m in history]
    if Trend.RISING in trends:
        head = "was still rising at the end"
    elif Trend.FALLING in trends:
        head = "was falling at the end"
    else:
        head = "had flattened by the end"
    return f"{head} ({', '.join(parts)} over the last evaluation interval)"


def warmup_trap_md(profile: str = "cpu", model: str = "spt", store=None) -> str:
    """The profile's stored budgeted runs that spent their whole budget inside a warm-up sized in steps."""
    trapped = sorted((r for r in (store or RunStore()).runs(profile=profile, model=model)
                      if r.complete and r.config.budget_minutes and r.warmup_share >= 1.0),
                     key=lambda r: (r.config.task, r.config.map_size, r.finished_at, r.name))
    if not trapped:
        return "No stored budgeted run of this profile spent its whole budget inside its warm-up."
    items = [f"`{r.name}` ({r.config.task} M={r.config.map_size}: {r.history[-1]['step']:,} steps taken, "
             f"a warm-up of {r.warmup_steps:,})" for r in trapped]
    return ("A warm-up sized in steps can outlast a budget sized in minutes: "
            f"{'; '.join(items)} spent {'its' if len(items) == 1 else 'their'} whole budget inside it, at a learning "
            "rate still rising. A budgeted run now says so when it ends, and `warmup_frac` sizes the warm-up as a "
            "share of the budget instead.")


def goal_verdict(action: bool, hard: bool, minutes: bool) -> str:
    """"met", or "not met (…)" naming the parts of an accuracy-within-minutes goal that were missed."""
    missed = [what for what, ok in (("action", action), ("hard cells", hard), ("minutes", minutes)) if not ok]
    return f"not met ({', '.join(missed)} missed)" if missed else "met"


def manip_from_scratch(profile: str = "cpu") -> pd.DataFrame:
    """SPT on manipulation M=18 trained from scratch (each recipe's stored run) beside the fine-tuned Table 1 cell,
    with the squared error of always predicting the mean distance: a run whose test MSE sits there has learned
    nothing about the map."""
    store = RunStore()
    def as_defined(c):  # the recipe's own levers (a lever sweep's variants are shown by the sweep)
        ref = {**field_defaults(), **recipe_fields(c.recipe)}
        return all(getattr(c, k) == ref[k] for k in ("heads", "ff", "norm", "pos_encoding", "hard_weight", "lr"))
    runs = [r for r in store.runs(model="spt", task="manip", map_size=18, profile=profile)
            if r.complete and not r.config.budget_minutes and as_defined(r.config)]  # matched runs: results chapter
    if not runs:
        return pd.DataFrame()
    mean_mse = mean_distance_mse(make_config("manip", 18, profile).data)
    rows = []
    for r in runs:
        c, m = r.config, r.metrics
        rows.append({"run": r.name, "recipe": c.recipe, "positional encoding": c.pos_encoding,
                     "start": f"fine-tuned from {c.init_from}" if c.init_from else "scratch",
                     "training maps": effective_train_maps(c) * c.epochs, "minutes": r.minutes,
                     "action %": m["action_accuracy"], "hard-cell %": m["hard_action_accuracy"], "%Opt": m["pct_opt"],
                     "test MSE": m["mse"], "MSE of the mean distance": mean_mse})
    return pd.DataFrame(rows).set_index("run").round(2)


SCALE_FAMILIES = (("navigation, 0-5 obstacles (ours, the reproduction's generator)", "nav", 5),
                  ("navigation, 0-10 obstacles", "nav", 10), ("navigation, 0-15 obstacles", "nav", 15),
                  ("GPPN-style mazes", "maze", 5))


SCALE_COLUMNS = ("maps", "predictor", "action accuracy (any optimal action)", "one target action per cell", "%Opt",
                 "maps with every cell right", "the reproduction's metric", "share of hard cells")


def scale_evidence(map_size: int = 15, num: int = 1000, seed: int = 7, families=SCALE_FAMILIES,
                   specs=("euclidean", "random"), run_specs=()) -> pd.DataFrame:
    """How far the obstacle-blind heuristic (and chance) sits from the paper's baseline numbers under each
    reading of "accuracy" and each map family: the evidence for the scale question in the metric chapter.
    Fresh maps (``seed``), not a training split; every reading from the same predictions. ``run_specs``
    (trained runs, ``run:NAME``) are scored on the first family only, the one they were trained on."""
    rows = []
    for label, task, k in families:
        data = generate(task, map_size, num, seed=seed, max_obstacles=k, progress=False)
        for spec in list(specs) + (list(run_specs) if (label, task, k) == tuple(families[0]) else []):
            pred = load_predictor(spec)(data)
            m = evaluate(pred, data.labels, data.goals, data.wrap)
            strict = strict_scores(pred, data.labels, data.goals, data.wrap)
            rows.append({"maps": label, "predictor": spec.removeprefix("run:"),
                         "action accuracy (any optimal action)": m["action_accuracy"],
                         "one target action per cell": strict["single_target_accuracy"],
                         "%Opt": m["pct_opt"], "maps with every cell right": strict["maps_all_right"],
                         "the reproduction's metric": m["repro_accuracy"],
                         "share of hard cells": m["hard_cell_share"]})
    return pd.DataFrame(rows)


def scale_runs(profile: str = "cpu") -> dict:
    """{label: run record} of the trained planners the scale question scores: seed 0 of each planner of the
    protocol at navigation M=15 once SPT's is stored (the baselines at their chosen arms), else the profile's
    first-round Table 1 runs there."""
    store = RunStore()
    protocol = {planner: store.run(name) for planner, name in seed_runs(protocol_report(profile), seed=0).items()}
    if protocol.get("SPT") is not None:
        return {f"{planner} (protocol, seed 0)": rec for planner, rec in protocol.items() if rec and rec.complete}
    first = {m.upper(): find_run(m, "nav", 15, profile) for m in ("spt", "vin", "gppn")}
    return {f"{planner} (Table 1, first round)": rec for planner, rec in first.items() if rec is not None and rec.complete}


def stored_scale_evidence(profile: str = "cpu") -> pd.DataFrame:
    """``scale_evidence`` with ``scale_runs``, kept in the evaluation store (``data/evals/scale-evidence-<profile>.json``,
    with the code version) and recomputed when those runs change."""
    labelled = scale_runs(profile)
    runs, signatures = [r.name for r in labelled.values()], [r.signature for r in labelled.values()]

    def compute():
        df = scale_evidence(run_specs=[f"run:{r}" for r in runs])
        return dict(runs=runs, signatures=signatures, families=[list(f) for f in SCALE_FAMILIES], num=1000, seed=7,
                    map_size=15, rows=df.to_dict("records"))
    rec = cached_json(eval_folder() / f"scale-evidence-{profile}.json", compute,
                      lambda r: r.get("signatures") == signatures)
    labels = {r.name: label for label, r in labelled.items()}  # a planner's name, not its run ID (the appendix lists those)
    return pd.DataFrame(rec["rows"]).reindex(columns=list(SCALE_COLUMNS)).replace({"predictor": labels})


def scale_facts(scale: pd.DataFrame) -> dict:
    """The numbers the scale question's prose quotes (``stored_scale_evidence``'s table), by name (``n/a`` where a
    row is missing)."""

    def pick(family: int, predictor: str, column: str):
        rows = scale[(scale["maps"] == SCALE_FAMILIES[family][0]) & (scale["predictor"] == predictor)]
        return rows[column].iloc[0] if len(rows) else "n/a"
    spt = next((label for label in scale["predictor"].unique() if str(label).startswith("SPT")), None)
    facts = dict(paper_vin15=TABLE1["VIN (paper)"][0], paper_gppn15=TABLE1["GPPN (paper)"][0],
                 paper_spt15=TABLE1["SPT (paper)"][0],
                 euclid_dense=pick(2, "euclidean", "action accuracy (any optimal action)"),
                 euclid_maze=pick(3, "euclidean", "action accuracy (any optimal action)"),
                 euclid_maze_opt=pick(3, "euclidean", "%Opt"))
    for column, tag in (("action accuracy (any optimal action)", "any"), ("one target action per cell", "single"),
                        ("%Opt", "opt"), ("the reproduction's metric", "repro")):
        facts[f"euclid_{tag}"] = pick(0, "euclidean", column)
        facts[f"spt_{tag}"] = pick(0, spt, column) if spt else "n/a"
    return facts


def hard_map_panels(task: str = "nav", map_size: int = 15, profile: str = "cpu", n: int = 2,
                    runs: dict[str, str] | None = None):
    """Planners on the setting's ``n`` test maps with the most hard cells (``plot_hard_maps``): ``runs``
    ({panel title: run name}) or, without it, the setting's first-round Table 1 runs; None when none of them has a
    checkpoint."""
    test = load_or_make_splits(make_config(task, map_size, profile).data, root=data_dir() / "datasets",
                               progress=False)["test"]
    maps = test.subset(hardest_maps(test, n))
    store = RunStore()
    if runs is None:
        recs = {model.upper(): find_run(model, task, map_size, profile) for model in ("spt", "vin", "gppn")}
    else:
        recs = {title: store.run(name) for title, name in runs.items()}
    preds = {title: predict(load_run_model(store.root / rec.name), maps) for title, rec in recs.items()
             if rec and rec.complete and store.checkpoint(rec.name).is_file()}
    return plot_hard_maps(preds, maps, range(n)) if preds else None


STUCK_BELOW = 60.0  # validation action % under which a manipulation run has not left the mean-distance solution


def manip_lever_findings(levers: pd.DataFrame | None) -> str:
    """What the manipulation lever sweep (``sweeps/archive/manip_levers.yaml``: the lean recipe, then one lever reverted per
    point) says, on validation accuracy: which single reversions leave the run stuck near the mean-distance
    solution (validation action accuracy below ``STUCK_BELOW``) and what each other reversion costs."""
    if levers is None or not len(levers) or levers["val_action_accuracy"].isna().all():
        return "The manipulation lever sweep has not run yet (`spt sweep sweeps/archive/manip_levers.yaml`)."
    done = levers.dropna(subset=["val_action_accuracy"])
    base = done.iloc[0]
    stuck, costs = [], []
    for _, row in done.iloc[1:].iterrows():
        if row["val_action_accuracy"] < STUCK_BELOW:
            stuck.append(f"{row['label']} ({row['val_action_accuracy']:.2f} %)")
        else:
            costs.append(f"{row['label']} {row['val_action_accuracy'] - base['val_action_accuracy']:+.2f}")
    missing = len(levers) - len(done)
    text = (f"On validation maps the lean recipe scores {base['val_action_accuracy']:.2f} % "
            f"({base['val_hard_action_accuracy']:.1f} % on hard cells). ")
    text += ("These reversions leave SPT stuck near the mean-distance solution: " + "; ".join(stuck) + ". "
             if stuck else "No reversion leaves SPT stuck near the mean-distance solution. ")
    if costs:
        text += "The other reversions change validation action accuracy by (points): " + "; ".join(costs) + "."
    if missing:
        text += f" {missing} point(s) of the sweep are not stored yet."
    return text
