"""Claim 1 at matched compute: SPT, VIN and GPPN trained for the same CPU-minutes, several seeds each.

A matched sweep (``sweeps/matched_<setting>.yaml``) gives every planner the same ``budget_minutes`` on the
same data; this module reads its runs from the store (finished points only, so a half-run sweep reads
too), summarises each planner over seeds, lines the seeds' validation curves up, and computes the
difference SPT minus each baseline with a Welch 95 % interval. A planner whose mean validation action accuracy
(at its chosen checkpoint) is at or below the obstacle-blind Euclidean heuristic's on the same validation maps has
"not learned at this budget": its comparisons count neither for nor against the claim. The gate spends no test data.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from spt.store import ROOT, RunStore
from spt.report.comparisons import METRICS, NOT_LEARNED, comparisons_md, failed_seeds_md, from_differences
from spt.runs.sweep import frozen_runs, load_results, load_spec, seed_summary, sweep_configs
from spt.evaluation.scoring import score, validation_score
from spt.evaluation.metrics import t_half_width, welch_interval
from spt.paper import SETTING_LABELS
from spt.recipes import profile_recipe

SWEEP_DIR = ROOT / "sweeps"
MATCHED = {("nav", 15): "matched_nav15", ("manip", 18): "matched_manip18", ("nav", 30): "matched_nav30"}
# Claim 2's harder family (the ablations chapter), at each budget tried, shortest first
CLAIM2_MATCHED = {("maze", 15): ("matched_maze15", "matched_maze15_long", "protocol_maze15")}
SWEEPS = {**MATCHED, **{k: v[0] for k, v in CLAIM2_MATCHED.items()}}


def load_sweep(name: str) -> tuple[dict, list]:
    """A matched sweep's spec and the config of each of its points (read once per report)."""
    spec = load_spec(SWEEP_DIR / f"{name}.yaml")
    return spec, sweep_configs(spec)


def finished_points(spec: dict, configs: list, store: RunStore | None = None) -> list:
    """(planner label, config, typed record, prior) of every point whose run is stored complete; ``prior`` is
    the budget and CPU-minutes of the runs it was fine-tuned from (zero for a run from scratch)."""
    store = store or RunStore()
    out = []
    for point, cfg, name in zip(spec["points"], configs, frozen_runs(spec, configs)):
        rec = store.run(name)
        if rec is not None and rec.complete:
            cfg = rec.config  # what the run trained, as stored
            out.append((point.get("label", cfg.model), cfg, rec, prior_cost(rec, store)))
    return out


def prior_cost(rec, store: RunStore) -> dict:
    """The budget minutes and CPU-minutes of every run a fine-tuned run descends from (its earlier stages)."""
    earlier = rec.ancestors(store)
    return dict(budget=sum((r.config.budget_minutes if r is not None else math.nan for r in earlier), 0.0),
                minutes=sum((r.cpu_seconds / 60 if r is not None else math.nan for r in earlier), 0.0))


def matched_runs(points: list, val_bar=None) -> pd.DataFrame:
    """One row per finished point: planner label, seed, budget, minutes, maps seen, test metrics, the chosen
    checkpoint's validation action accuracy and, given ``val_bar(cfg)``, the heuristic's on the same validation maps;
    the budget and CPU-minutes include a fine-tuned run's earlier stages."""
    return pd.DataFrame([dict(planner=label, seed=cfg.seed, run=rec.name,
                              budget_minutes=cfg.budget_minutes + prior["budget"],
                              cpu_minutes=rec.cpu_seconds / 60 + prior["minutes"], wall_minutes=rec.minutes,
                              maps_seen=rec.maps_seen, **{m: rec.metric(m) for m in METRICS},
                              val_action_accuracy=rec.best_point.get("val_action_accuracy", math.nan),
                              val_bar=val_bar(cfg) if val_bar else math.nan,
                              warmup_share=rec.warmup_share, core_gflops=rec.core_gflops, core_clock=rec.core_clock,
                              finished_at=rec.finished_at)
                         for label, cfg, rec, prior in points])


def validation_bar(cfg) -> float:
    """The Euclidean heuristic's action accuracy on the validation maps run ``cfg`` chose its checkpoint on."""
    return validation_score("euclidean", cfg.data, cfg.val_maps)["metrics"]["action_accuracy"]


def planned(spec: dict, configs: list) -> tuple[list, int, str]:
    """The sweep's planner labels, seeds per planner, and profile (what a complete sweep holds)."""
    labels = list(dict.fromkeys(p.get("label") for p in spec["points"]))
    return labels, len(spec["points"]) // max(1, len(labels)), configs[0].profile


def recipes_md(spec: dict, configs: list) -> str:
    """Each planner's training recipe in the sweep, as the chapter states it ("SPT `local_l1`, VIN `native`")."""
    recipes = {}
    for point, cfg in zip(spec["points"], configs):
        recipes.setdefault(point.get("label", cfg.model), set()).add(cfg.recipe)
    return ", ".join(f"{label} " + " / ".join(f"`{r}`" for r in sorted(rs)) for label, rs in recipes.items())


def heuristic(task: str, map_size: int, profile: str, metric: str = "action_accuracy") -> float:
    """The Euclidean heuristic's test score for the setting: the bar a planner must clear to have learned."""
    return score("euclidean", task, map_size, profile)["metrics"][metric]


def matched_summary(runs: pd.DataFrame, bar: float) -> pd.DataFrame:
    """Per planner: seeds, CPU-minutes, maps seen, and each metric's mean with its 95 % t-interval half-width."""
    out = seed_summary(runs, by="planner", metrics=tuple(METRICS))
    out = out.rename(columns={**METRICS, **{f"{m} ±": f"{label} ±" for m, label in METRICS.items()}})
    cost = runs.groupby("planner", sort=False)[["cpu_minutes", "maps_seen"]].mean()
    out.insert(2, "CPU-minutes", cost["cpu_minutes"].to_numpy())
    out.insert(3, "maps seen", cost["maps_seen"].astype(int).to_numpy())
    out["learned?"] = [NOT_LEARNED if not above else "yes" for above in _above_heuristic(runs, out, bar)]
    return out


def _above_heuristic(runs: pd.DataFrame, summary: pd.DataFrame, bar: float) -> list[bool]:
    """Per planner of ``summary``: is its mean validation action accuracy above the heuristic's on the same
    validation maps? Where a planner's runs lack either (a record from before validation recorded it), its mean
    test action accuracy against the test ``bar``."""
    by = runs.groupby("planner", sort=False)
    val = (by[["val_action_accuracy", "val_bar"]].mean() if {"val_action_accuracy", "val_bar"} <= set(runs)
           else pd.DataFrame(columns=["val_action_accuracy", "val_bar"]))
    out = []
    for planner, test in zip(summary["planner"], summary["action %"]):
        v = val.loc[planner] if planner in val.index else None
        if v is not None and v.notna().all():
            out.append(bool(v["val_action_accuracy"] > v["val_bar"]))
        else:
            out.append(bool(test > bar))
    return out


def differences(runs: pd.DataFrame, summary: pd.DataFrame, subject: str = "SPT") -> pd.DataFrame:
    """SPT minus each baseline on every metric: the mean difference and its 95 % interval, and whether it counts."""
    learned = dict(zip(summary["planner"], summary["learned?"] == "yes"))
    rows = []
    for other in summary["planner"]:
        if other == subject or subject not in learned:
            continue
        row = {"comparison": f"{subject} − {other}"}
        for m, label in METRICS.items():
            d, lo, hi = welch_interval(runs.loc[runs.planner == subject, m], runs.loc[runs.planner == other, m])
            row[label] = d
            row[f"{label} 95 % interval"] = f"{lo:+.2f} to {hi:+.2f}" if not math.isnan(lo) else "one seed"
            row[f"_{m}_lo"], row[f"_{m}_hi"] = lo, hi
        row["counts?"] = ("yes" if learned[subject] and learned[other] else
                          f"no: {subject if not learned[subject] else other} {NOT_LEARNED}")
        rows.append(row)
    return pd.DataFrame(rows)


def matched_curves(points: list) -> pd.DataFrame:
    """Every finished run's validation curve: planner, seed, evaluation index, CPU-minutes (from the start of a
    fine-tuned run's first stage; ``stage_minutes`` from the start of its own) and the val metrics."""
    return pd.DataFrame([dict(planner=label, seed=cfg.seed, index=i,
                              cpu_minutes=h.get("cpu_seconds", h["train_seconds"]) / 60 + prior["minutes"],
                              stage_minutes=h.get("cpu_seconds", h["train_seconds"]) / 60,
                              **{m: h.get(f"val_{m}", math.nan) for m in METRICS})
                         for label, cfg, rec, prior in points for i, h in enumerate(rec.history)])


def curve_bands(curves: pd.DataFrame, metric: str) -> pd.DataFrame:
    """Per planner and evaluation index (the evaluations sit at the same fractions of the budget in every
    seed): mean CPU-minutes, the metric's mean, and its 95 % t-interval over seeds, kept within 0–100 (every
    metric here is a percentage; with three seeds the interval can reach past either end)."""
    rows = []
    for (planner, i), g in curves.groupby(["planner", "index"], sort=False):
        h = t_half_width(g[metric])
        mean = g[metric].mean()
        h = 0.0 if math.isnan(h) else h
        rows.append(dict(planner=planner, index=i, cpu_minutes=g["cpu_minutes"].mean(), mean=mean,
                         lo=max(0.0, mean - h), hi=min(100.0, mean + h), seeds=len(g)))
    return pd.DataFrame(rows)


def matched_report(task: str, map_size: int, profile: str = "cpu", store: RunStore | None = None,
                   name: str | None = None, arms=None, planner_of=None) -> dict:
    """Everything the results chapter shows for one setting's matched sweep: the runs, the per-planner summary,
    the differences with intervals, the verdict, the curves and the heuristic bars (``bar`` on test, ``val_bar`` on
    the validation maps the learned gate reads). ``available`` is False
    (with a reason in ``verdict``) where the sweep belongs to another profile or has no finished run. ``name``
    picks another sweep file of the setting (e.g. a longer budget); by default the setting's own. ``arms``: only
    these planner labels (the protocol's chosen arms), in the sweep's order; ``planner_of(label)``: the planner name a
    label is shown and compared under (a staged sweep's labels name their setting too)."""
    name = name or SWEEPS[(task, map_size)]
    spec, configs = load_sweep(name)
    # a staged sweep also holds its earlier stages (e.g. M=15 before M=30): only this setting's points are compared
    kept = [(p, c) for p, c in zip(spec["points"], configs) if (c.task, c.map_size) == (task, map_size)
            and (arms is None or p.get("label", c.model) in arms)]
    spec, configs = dict(spec, points=[p for p, _ in kept]), [c for _, c in kept]
    labels, seeds, sweep_profile = planned(spec, configs)
    labels, planner_of = ([planner_of(lab) for lab in labels], planner_of) if planner_of else (labels, lambda lab: lab)
    out = dict(name=name, setting=SETTING_LABELS.get((task, map_size), f"{task.capitalize()} M={map_size}"), planners=labels, seeds_planned=seeds,
               profile=sweep_profile, available=False, recipes=recipes_md(spec, configs))
    if sweep_profile != profile:
        out["verdict"] = (f"{out['setting']}: the matched-compute sweep is a {sweep_profile}-profile experiment; "
                          f"this page was built at the {profile} profile.")
        return out
    points = [(planner_of(label), *rest) for label, *rest in finished_points(spec, configs, store)]
    runs = matched_runs(points, validation_bar)
    if not len(runs):
        out["verdict"] = f"{out['setting']}: not run yet (`spt sweep --workers 2 sweeps/{name}.yaml`)."
        return out
    bar = heuristic(task, map_size, profile)
    summary = matched_summary(runs, bar)
    diffs = differences(runs, summary)
    budget = float(runs["budget_minutes"].iloc[0])
    out.update(available=True, runs=runs, summary=summary, differences=diffs, budget=budget, bar=bar,
               stage_budget=float(points[0][1].budget_minutes),
               val_bar=float(runs["val_bar"].mean()),
               bars={m: heuristic(task, map_size, profile, m) for m in METRICS},
               curves=matched_curves(points), complete=len(runs) == len(labels) * seeds,
               verdict=comparisons_md(out["setting"], budget, from_differences(diffs)) + warmup_caveat(runs)
               + (f" {failed}." if (failed := failed_seeds_md(runs)) else ""), machine=machine_speeds(runs),
               warmup=warmup_md(runs))
    return out


def warmup_caveat(runs: pd.DataFrame) -> str:
    """A sentence for the verdict where a planner's runs ended inside their learning-rate warm-up."""
    share = runs.groupby("planner", sort=False)["warmup_share"].mean()
    trapped = [p for p, s in share.items() if s >= 1.0]
    who = " and ".join(trapped)
    return (f" {who}'s runs ended inside their learning-rate warm-up (the rate still rising), so this comparison "
            f"under-trains {who}." if trapped else "")


def warmup_md(runs: pd.DataFrame) -> str:
    """What share of each planner's runs went to a learning-rate warm-up (a budget it fills is not a fair test)."""
    share = runs.groupby("planner", sort=False)["warmup_share"].mean()
    parts = [f"{p} {100 * s:.0f} %" for p, s in share.items() if s == s]
    none = [p for p, s in share.items() if s != s]
    if not parts:
        return ""
    text = "Learning-rate warm-up, share of each run's training: " + ", ".join(parts)
    text += f" ({', '.join(none)}: a constant rate, no warm-up)." if none else "."
    if (share >= 1.0).any():
        text += " 100 %: the budget ended while the learning rate was still rising."
    return text


def machine_speeds(runs: pd.DataFrame, spread: float = 0.15) -> str:
    """Whether the planners' runs had cores of the same speed (each run's one-thread matmul GFLOP/s, as recorded):
    a CPU-time budget is only matched if they did. Runs stored before the figure was recorded are counted.
    Only figures timed on the thread's CPU clock (the median over a run's validations) are precise enough to
    judge; earlier runs timed it once on the wall clock, which falls whenever the run waited for a core."""
    if "core_gflops" not in runs or runs["core_gflops"].isna().all():
        return ("The runs do not record how fast their cores were (runs stored before that was recorded), so the "
                "budget is matched in CPU time only." + sitting_span(runs))
    seen = runs.dropna(subset=["core_gflops"])
    parts = [f"{p} {g['core_gflops'].min():.0f}–{g['core_gflops'].max():.0f}" for p, g in seen.groupby("planner", sort=False)]
    lo, hi = seen["core_gflops"].min(), seen["core_gflops"].max()
    clocks = seen.get("core_clock", pd.Series("thread_cpu", index=seen.index))
    wall = int((clocks == "wall").sum())
    how = ("per run, GFLOP/s" if not wall else
           f"per run, GFLOP/s ({'all' if wall == len(seen) else wall} timed once at the run's start on the wall clock, "
           "which falls whenever the run waited for a core: too coarse to judge matched work)")
    text = f"One core's fp32 matmul speed {how}: " + "; ".join(parts)
    missing = int(runs["core_gflops"].isna().sum())
    text += f" ({missing} run(s) stored before it was recorded)" if missing else ""
    if cores_differ(seen["core_gflops"], clocks, spread):
        text += f". The fastest core was {hi / lo:.2f}× the slowest. " + planner_work(seen, spread)
    else:
        text += "."
    return text + sitting_span(runs)


def planner_work(seen: pd.DataFrame, spread: float = 0.15) -> str:
    """Whether core speeds that differed from run to run favoured one planner: each baseline's mean core speed
    against SPT's. Within ``spread`` the budgets are matched in work on average, and the run-to-run differences
    are part of the spread over seeds that the intervals include; beyond it they are not matched in work."""
    means = seen.groupby("planner", sort=False)["core_gflops"].mean()
    text = "Mean per planner: " + ", ".join(f"{p} {g:.0f}" for p, g in means.items()) + " GFLOP/s"
    if "SPT" not in means or len(means) < 2:
        return text + "; the budgets are not matched in work."
    ok = [p for p in means.index if p != "SPT" and within(means[p], means["SPT"], spread)]
    off = [f"{p}'s cores {means[p] / means['SPT']:.2f}× SPT's" for p in means.index if p != "SPT" and p not in ok]
    if ok:
        text += (f". Against {' and '.join(ok)}, SPT's runs were matched in work on average (means within "
                 f"{100 * spread:.0f} %), so the run-to-run differences are part of the spread over seeds that the "
                 "intervals include")
    return text + (f"; not matched in work: {', '.join(off)}." if off else ".")


def cores_differ(speeds, clocks, spread: float = 0.15) -> bool:
    """Whether recorded core speeds say the runs did not get the same work per CPU-second: every figure timed on
    the thread's CPU clock (a wall-clock figure is too coarse to judge) and the fastest more than ``spread`` above
    the slowest."""
    return all(c == "thread_cpu" for c in clocks) and not within(max(speeds), min(speeds), spread)


def within(a: float, b: float, spread: float) -> bool:
    """Whether two speeds are within ``spread`` of each other (the larger at most ``1 + spread`` times the smaller)."""
    return max(a, b) <= min(a, b) * (1 + spread)


def sitting_span(runs: pd.DataFrame) -> str:
    """When the runs finished (UTC, from their records): one sitting, or how many runs do not say."""
    stamps = pd.to_datetime(runs.get("finished_at", pd.Series(dtype=str)).replace("", None), utc=True, format="ISO8601")
    known = stamps.dropna()
    if known.empty:
        return " The runs do not record when they finished (stored before that was recorded)."
    first, last = known.min(), known.max()
    text = (f" They finished between {first:%Y-%m-%d %H:%M} and {last:%H:%M} UTC" if first.date() == last.date()
            else f" They finished between {first:%Y-%m-%d %H:%M} and {last:%Y-%m-%d %H:%M} UTC")
    missing = len(runs) - len(known)
    return text + (f"; {missing} run(s) from before finish times were recorded." if missing else ".")


def maps_per_cpu_second(runs, store: RunStore | None = None) -> float:
    """Mean training maps per CPU-second over stored runs (names): how fast the machine was for that model."""
    store = store or RunStore()
    rates = [rec.maps_seen / rec.history[-1]["cpu_seconds"] for rec in map(store.run, runs)
             if rec is not None and rec.history and rec.history[-1].get("cpu_seconds")]
    return float(np.mean(rates)) if rates else math.nan


def sitting_speed_md(matched: str = "matched_nav15", other: str = "attn_bias_levers",
                     other_label: str = "2-D ALiBi attention bias", store: RunStore | None = None) -> str:
    """The same SPT model's training speed per CPU-second in two sittings: the matched sweep's SPT runs against
    a lever sweep's runs of the same model (the two differ only in budget and recipe name)."""
    a, b = load_results(matched), load_results(other)
    if a is None or b is None:
        return ""
    fast = maps_per_cpu_second(b[b["label"] == other_label]["run"], store)
    slow = maps_per_cpu_second(a[a["label"] == "SPT"]["run"], store)
    if np.isnan(fast) or np.isnan(slow):
        return ""
    return (f"The same SPT model processed {slow:.0f} training maps per CPU-second in `{matched}`'s runs and "
            f"{fast:.0f} in `{other}`'s, trained in another sitting ({slow / fast:.2f}×).")


def matched_verdicts(profile: str, settings=tuple(MATCHED), reports=None) -> str:
    """The matched-compute verdicts of ``settings`` as one paragraph (one sentence where none is of this profile);
    pass the ``matched_report`` results a page already holds as ``reports`` rather than computing them again."""
    reports = list(reports) if reports is not None else [matched_report(*s, profile) for s in settings]
    other = {r["profile"] for r in reports if r["profile"] != profile}
    if len(other) == 1 and all(r["profile"] != profile for r in reports):
        return (f"the matched-compute sweeps are {other.pop()}-profile experiments; this page was built at the "
                f"{profile} profile.")
    return " ".join(r["verdict"] for r in reports)


def budget_reports(task: str, map_size: int, profile: str = "cpu", store: RunStore | None = None) -> list:
    """``matched_report`` of each budget tried for a Claim 2 setting (``CLAIM2_MATCHED``), shortest first."""
    return [matched_report(task, map_size, profile, store, name) for name in CLAIM2_MATCHED[(task, map_size)]]


def budgets_md(reports: list) -> str:
    """Each budget's verdict, shortest first: a finished sweep's comparisons, a half-run one's count of stored runs
    (its verdict waits for every seed), nothing for one with no run stored; the first report's verdict if none has."""
    parts = []
    for r in (r for r in reports if r["available"]):
        if r["complete"]:
            parts.append(r["verdict"])
        else:
            parts.append(f"{r['setting']}, {r['budget']:g} CPU-minutes each (`sweeps/{r['name']}.yaml`): "
                         f"{len(r['runs'])} of {len(r['planners']) * r['seeds_planned']} runs stored; its comparison "
                         "waits for every seed of every planner.")
    return " ".join(parts) or reports[0]["verdict"]


def longest_available(reports: list) -> dict:
    """The report with the largest budget whose sweep holds every seed, else with any finished run (else the first,
    which says why it has none)."""
    ready = [r for r in reports if r["available"] and r["complete"]] or [r for r in reports if r["available"]]
    return max(ready, key=lambda r: r["budget"]) if ready else reports[0]


def from_shown_budget_md(reports: list) -> str:
    """``budgets_md`` of the budget ``longest_available`` shows and of any longer one still running: the shorter
    budgets belong to the lab notebook."""
    shown = longest_available(reports)
    return budgets_md([r for r in reports if not r["available"] or r is shown or r["budget"] > shown["budget"]])


def protocol_source_md(shown: dict, protocol: str) -> str:
    """Which sweep speaks for a Claim 2 setting: the protocol's once it holds every seed, else the longest earlier
    budget until it does."""
    where = f"Claim 1's protocol (`sweeps/{protocol}.yaml`: 40 CPU-minutes of one core from scratch, the tuned " \
            "baselines, SPT's current recipe)"
    if shown.get("name") == protocol:
        return f"The verdict comes from {where}"
    return f"{where} gives the verdict once its seeds are stored; until then the longest earlier budget speaks"


def outdated_recipes_md(profile: str = "cpu", subject: str = "spt") -> str:
    """The matched-compute sweeps (Claim 1's and Claim 2's, every budget) whose ``subject`` does not train under the
    profile's recipe, as a sentence ("" when every one does)."""
    wanted = profile_recipe(profile, subject)
    names = [*MATCHED.values(), *(n for budgets in CLAIM2_MATCHED.values() for n in budgets)]
    old = {}
    for name in names:
        _, configs = load_sweep(name)
        recipes = sorted({c.recipe for c in configs if c.model == subject} - {wanted})
        if recipes and configs[0].profile == profile:
            old[name] = recipes
    if not old:
        return ""
    listed = "; ".join(f"`{n}` under " + " / ".join(f"`{r}`" for r in rs) for n, rs in old.items())
    return (f"These matched-compute sweeps still train {subject.upper()} under the recipe they were first run with, "
            f"not the profile's `{wanted}`: {listed}.")
