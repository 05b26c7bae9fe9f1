"""Summaries the chapters state in words: dataset statistics, the metric comparison, the claims."""
from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd

from spt.data.datasets import generate, load_or_make_splits
from spt.evaluation.metrics import evaluate, hard_cells, strict_scores
from spt.paper import SETTING_LABELS, SETTINGS, TABLE1
from spt.report.curves import Trend, curve_trend, is_number, trend_of
from spt.report.tables import NOT_LEARNED_TEXT, find_run, not_learned_mask, our_rows, recipe_label
from spt.evaluation.scoring import PEER_CHECKPOINTS, load_predictor, peer_score, score
from spt.store import RunStore, cached_json, data_dir, eval_folder
from spt.config import effective_train_maps, field_defaults
from spt.recipes import make_config, recipe_fields
from spt.report.figures import hardest_maps, plot_hard_maps
from spt.models.inference import load_run_model, predict
from spt.bench import PROFILE_FIELDS
from spt.report.glue import seeds_cell
from spt.report.matched import cores_differ, welch_interval


def dataset_statistics(num: int = 1000, seed: int = 0, settings=SETTINGS) -> pd.DataFrame:
    """Per setting, over ``num`` fresh maps: obstacle density, unreachable share, distances, hard cells."""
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
    return pd.DataFrame(rows).T.round(2)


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


def claim1_verdict(table: pd.DataFrame, profile: str, hard: pd.DataFrame | None = None,
                   budget: pd.DataFrame | None = None) -> str:
    """Whether Claim 1 (SPT beats VIN and GPPN, by 7-19 points in the paper) holds in our Table 1 rows.

    ``table`` is Table 1 on action accuracy, ``hard`` the same on hard-cell accuracy, ``budget`` the
    per-cell budget table (to say how many runs were still improving when stopped).
    """
    ours = our_rows(table, profile)
    if "SPT" not in ours or not any(k in ours for k in ("VIN", "GPPN")):
        return "Claim 1 cannot be judged yet: our VIN and GPPN runs are missing."
    done = [c for c in table.columns if c != "Overall" and all(is_number(ours[m][c]) for m in ours)]
    if not done:
        return "Claim 1 cannot be judged yet: no setting has all three planners trained."
    learned = not_learned_mask(table, profile)
    # a cell at or below the Euclidean heuristic has not learned: it counts neither for nor against the claim
    rivals = {c: [m for m in ours if m != "SPT" and learned.get((m, c), True)] for c in done}
    judged = [c for c in done if learned.get(("SPT", c), True) and rivals[c]]
    undecided = [c for c in done if c not in judged]
    if not judged:
        return (f"Claim 1 cannot be judged at this budget: in every setting SPT, or both baselines, score at or "
                f"below the obstacle-blind Euclidean heuristic ({NOT_LEARNED_TEXT}).")
    gaps = {c: min(ours["SPT"][c] - ours[m][c] for m in rivals[c]) for c in judged}
    wins = [c for c, g in gaps.items() if g > 0]
    scope = "" if len(judged) == 5 else (" in the one setting that can be judged" if len(judged) == 1 else
                                         f" in the {len(judged)} settings that can be judged")
    verdict = (f"holds here{scope}" if len(wins) == len(judged) else f"does not hold here{scope}" if not wins else
               "holds here in most settings" if 2 * len(wins) > len(judged) else "does not hold here in most settings")
    paper = {lab: TABLE1["SPT (paper)"][i] - max(TABLE1["VIN (paper)"][i], TABLE1["GPPN (paper)"][i])
             for i, lab in enumerate(SETTING_LABELS[s] for s in SETTINGS)}
    out = [f"On action accuracy SPT beats every baseline that learned in {len(wins)} of {len(judged)} "
           f"setting{'s' if len(judged) > 1 else ''}{' that can be judged' if len(judged) < 5 else ''} "
           f"(margin over the better such baseline: {_span(gaps)} points; in the paper {_span(paper)})."]
    if undecided:
        out.append("Not judged: " + ", ".join(
            f"{c} ({'SPT' if not learned.get(('SPT', c), True) else ' and '.join(m for m in ours if m != 'SPT' and m not in rivals[c])}"
            f" {NOT_LEARNED_TEXT})" for c in undecided) + ".")
    if hard is not None:
        h = our_rows(hard, profile)
        hgaps = {c: min(h["SPT"][c] - h[m][c] for m in rivals[c]) for c in judged
                 if all(is_number(h[m][c]) for m in h)}
        if hgaps:
            out.append(f"On the hard cells it beats them in {sum(g > 0 for g in hgaps.values())} of {len(hgaps)} "
                       f"(margin {_span(hgaps)} points).")
    out.append(f"Claim 1 **{verdict}**" + (f" ({', '.join(c for c in judged if c not in wins)} against it)."
                                           if 0 < len(wins) < len(judged) else "."))
    if budget is not None and len(budget):
        trends = [trend_of(v) for v in budget["validation curve at the end"]]
        rising, stuck = trends.count(Trend.RISING), trends.count(Trend.STUCK)
        out.append(f"{rising} of the {len(budget)} runs were still improving when their CPU budget ended"
                   + (f", {stuck} never left the uniform policy" if stuck else "")
                   + ", and every run saw a small fraction of the paper's training budget, so this compares "
                   "budget-limited planners, not converged ones.")
    return " ".join(out)


def _span(gaps: dict) -> str:
    lo, hi = min(gaps.values()), max(gaps.values())
    return f"{lo:+.2f}" if abs(hi - lo) < 0.005 else f"{lo:+.2f} to {hi:+.2f}"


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
    test = load_or_make_splits(make_config("manip", 18, profile).data, root=data_dir() / "datasets",
                               progress=False)["test"]
    reach = test.labels[test.labels >= 0].astype(float)
    mean_mse = float(((reach - reach.mean()) ** 2).mean())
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
    reading of "accuracy" and each map family: the evidence for the scale question in the results chapter.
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


def stored_scale_evidence(profile: str = "cpu") -> pd.DataFrame:
    """``scale_evidence`` with the profile's Table 1 navigation M=15 runs, kept in the evaluation store
    (``data/evals/scale-evidence-<profile>.json``, with the code version) and recomputed when those runs change."""
    recs = [rec for m in ("spt", "vin", "gppn") if (rec := find_run(m, "nav", 15, profile)) is not None and rec.complete]
    runs, signatures = [r.name for r in recs], [r.signature for r in recs]

    def compute():
        df = scale_evidence(run_specs=[f"run:{r}" for r in runs])
        return dict(runs=runs, signatures=signatures, families=[list(f) for f in SCALE_FAMILIES], num=1000, seed=7,
                    map_size=15, rows=df.to_dict("records"))
    rec = cached_json(eval_folder() / f"scale-evidence-{profile}.json", compute,
                      lambda r: r.get("signatures") == signatures)
    return pd.DataFrame(rec["rows"]).reindex(columns=list(SCALE_COLUMNS))


def scale_facts(scale: pd.DataFrame, profile: str = "cpu") -> dict:
    """The numbers the scale question's prose quotes, by name (``n/a`` where a row is missing)."""

    def pick(family: int, predictor: str, column: str):
        rows = scale[(scale["maps"] == SCALE_FAMILIES[family][0]) & (scale["predictor"] == predictor)]
        return rows[column].iloc[0] if len(rows) else "n/a"
    spt = find_run("spt", "nav", 15, profile)
    facts = dict(paper_vin15=TABLE1["VIN (paper)"][0], paper_gppn15=TABLE1["GPPN (paper)"][0],
                 paper_spt15=TABLE1["SPT (paper)"][0],
                 euclid_dense=pick(2, "euclidean", "action accuracy (any optimal action)"),
                 euclid_maze=pick(3, "euclidean", "action accuracy (any optimal action)"),
                 euclid_maze_opt=pick(3, "euclidean", "%Opt"))
    for column, tag in (("action accuracy (any optimal action)", "any"), ("one target action per cell", "single"),
                        ("%Opt", "opt"), ("the reproduction's metric", "repro")):
        facts[f"euclid_{tag}"] = pick(0, "euclidean", column)
        facts[f"spt_{tag}"] = pick(0, spt.name, column) if spt else "n/a"
    return facts


def hard_map_panels(task: str = "nav", map_size: int = 15, profile: str = "cpu", n: int = 2):
    """The Table 1 planners of a setting on its ``n`` test maps with the most hard cells (``plot_hard_maps``),
    or None when no planner of the setting has a checkpoint."""
    test = load_or_make_splits(make_config(task, map_size, profile).data, root=data_dir() / "datasets",
                               progress=False)["test"]
    maps = test.subset(hardest_maps(test, n))
    preds, store = {}, RunStore()
    for model in ("spt", "vin", "gppn"):
        rec = find_run(model, task, map_size, profile)
        if rec and rec.complete and store.checkpoint(rec.name).is_file():
            preds[model.upper()] = predict(load_run_model(store.root / rec.name), maps)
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


LEVER_LABELS = {"math_attention": "the unfused (math) attention kernel", "bf16_autocast": "bfloat16 autocast",
                "torch_compile": "`torch.compile`", "heads_4": "4 heads of dimension 16", "heads_2": "2 heads of dimension 32",
                "heads_1": "1 head of dimension 64", "heads_1_layers": "1 head with the slopes over the layers",
                "no_attn_bias": "no attention bias",
                "batch_64": "a batch of 64 maps", "heads_2_batch_64": "2 heads and a batch of 64 maps",
                "heads_2_ff_512": "2 heads and a feed-forward of 512"}
# these change the model or its training: faster is not enough, it must learn as well per map
MODEL_LEVERS = ("heads_4", "heads_2", "heads_1", "heads_1_layers", "no_attn_bias", "batch_64", "heads_2_batch_64",
                "heads_2_ff_512")


def lever_fraction_md(bench: dict | None, lever: str, fields: dict | None = None) -> str:
    """A model lever's stored ``fraction_of_peak`` as a phrase: "0.48 (the median of 3 turns)". A benchmark of a
    profile that already has the lever's ``fields`` measured it as the profile's configuration, and says so."""
    v = ((bench or {}).get("levers") or {}).get(lever) or {}
    measured = (bench or {}).get("profile_config") or {}
    if not v and fields and measured and all(measured.get(k) == x for k, x in fields.items()):
        repeats = len(bench.get("fraction_of_peak_repeats") or [])
        return (f"{bench['fraction_of_peak']:.2f} (as the profile's configuration"
                + (f", the median of {repeats} paired measurements)" if repeats > 1 else ")"))
    if "fraction_of_peak" not in v:
        return "a fraction not measured yet (`spt bench train --save`)"
    return f"{v['fraction_of_peak']:.2f}" + (f" (the median of {v['repeats']} turns)" if v.get("repeats", 1) > 1 else "")


def bench_config_md(bench: dict | None, cfg) -> str:
    """The configuration the stored training benchmark measured, and whether it is still the profile's ``cfg``."""
    measured = (bench or {}).get("profile_config")
    if not measured:
        return "the cpu profile's configuration (not measured yet)"
    text = "the configuration " + ", ".join(f"`{k}={v}`" for k, v in measured.items())
    # a field an older benchmark did not record had the value every run had before the field existed
    changed = {k: getattr(cfg, k) for k in PROFILE_FIELDS
               if measured.get(k, field_defaults().get(k)) != getattr(cfg, k)}
    if changed:
        text += (" — measured before the profile changed to " + ", ".join(f"`{k}={v}`" for k, v in changed.items())
                 + "; `spt bench train --save` measures the profile as it is")
    return text


def throughput_single_thread(bench: dict | None) -> str:
    """The stored training benchmark's one-thread measurement as a sentence (empty when it has none)."""
    one = (bench or {}).get("single_thread")
    if not one:
        return ""
    return (f"On one thread, as the matched-compute sweeps train, it runs at {one['maps_per_s']:.1f} maps/s, "
            f"{one['fraction_of_peak']:.2f} of the one-thread matmul peak ({one['matmul_gflops']:.0f} GFLOP/s).")


def fraction_spread_md(bench: dict | None) -> str:
    """How repeatable the stored ``fraction_of_peak`` is: its paired measurements' count and range (empty for a
    benchmark that measured it once)."""
    repeats = (bench or {}).get("fraction_of_peak_repeats") or []
    if len(repeats) < 2:
        return ""
    return (f" (the median of {len(repeats)} measurements, each the training rate between two peak measurements; "
            f"they ranged from {min(repeats):.2f} to {max(repeats):.2f})")


def bf16_md(bench: dict | None) -> str:
    """What the benchmark measured of bfloat16: its matmul peak against fp32's, and autocast's training speed."""
    bench = bench or {}
    peak, bf16 = bench.get("matmul_gflops"), bench.get("bf16_matmul_gflops")
    auto = ((bench.get("levers") or {}).get("bf16_autocast") or {}).get("speedup")
    if not peak or not bf16:
        return "not measured yet"
    text = f"the benchmark's machine multiplies bf16 matrices at {bf16:.0f} GFLOP/s against {peak:.0f} fp32"
    text += (" (slower: PyTorch finds no fast bf16 matrix unit on this CPU)" if bf16 < peak else
             " (faster, but the casts around every small product cost more than they save)")
    return text + (f"; autocast trained at {auto:.2f}× the maps/s" if auto else "")


def throughput_levers_md(bench: dict | None) -> str:
    """The benchmark's throughput levers (each against a baseline measured just before it) as a sentence."""
    levers = (bench or {}).get("levers") or {}
    parts = [f"{LEVER_LABELS.get(k, k)} {v['speedup']:.2f}×" + (f" (after {v['compile_seconds']:.0f} s of compiling)"
                                                              if "compile_seconds" in v else "")
             + (f" ({v['fraction_of_peak']:.2f} of the peak)" if "fraction_of_peak" in v else "")
             for k, v in levers.items() if "speedup" in v]
    if not parts:
        return ""
    faster = [LEVER_LABELS.get(k, k) for k, v in levers.items() if v.get("speedup", 0) > 1.05 and k not in MODEL_LEVERS]
    model = [LEVER_LABELS.get(k, k) for k, v in levers.items() if v.get("speedup", 0) > 1.05 and k in MODEL_LEVERS]
    turns = max((v.get("repeats", 1) for v in levers.values()), default=1)
    return ("Levers the benchmark measures against the plain configuration (maps/s relative to a baseline measured "
            "just before each" + (f"; the model levers the median of {turns} turns with it" if turns > 1 else "") + "): " + "; ".join(parts) + ". "
            + (f"Faster by more than 5 %: {', '.join(faster)} — a candidate for the recipe." if faster else
               "No lever that keeps the model is faster, so none is the recipe.")
            + (f" Faster, but a different model: {', '.join(model)} — a candidate only if it learns as well per "
               "map, which the heads, attention-bias and bias-shape lever sweeps measure." if model else ""))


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


def bench_frame(bench: dict) -> pd.DataFrame:
    """A stored benchmark for reading: one row per measured figure (nested results flattened as
    ``levers / heads_1 / speedup``), numbers at two decimals, the machine and code last."""
    rows = []

    def walk(prefix, value):
        if isinstance(value, dict):
            for k, v in value.items():
                walk(f"{prefix} / {k}" if prefix else k, v)
        else:
            shown = f"{value:.2f}" if isinstance(value, float) else str(value)
            rows.append(dict(figure=prefix, value=shown))
    walk("", bench)
    return pd.DataFrame(rows)
