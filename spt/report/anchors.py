"""The baselines against their authors' own anchors (``sweeps/anchors_maze15.yaml``): VIN and GPPN under the
recipe of GPPN's code on GPPN-style mazes at M=15, one hour of one core each, beside what that repository's re-run
reports after 30 epochs of 100 000 mazes, and, where a run falls short, the budget at which its validation curve's
trend would get there."""
from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from spt.evaluation.metrics import t_half_width
from spt.models import build_model, model_kwargs
from spt.report.glue import listed
from spt.runs.sweep import SWEEPS, sweep_point_records
from spt.store import RunRecord, RunStore

ANCHOR_SWEEP = "anchors_maze15"
# GPPN's repository, m15_news_100k (../shared/reference/anchors.md): %Opt after 30 epochs of 100 000 mazes
AUTHORS_PCT_OPT = {"gppn": 99.7, "vin": 92.6}
AUTHORS_MAZES = 30 * 100_000  # the mazes their re-run saw (30 epochs of 100 000)
GOAL_PCT_OPT = {"gppn": 97.0, "vin": 90.0}  # what "reaching the anchor" asks of one CPU-hour here
TREND_POINTS = 4  # the trend reads this many of the last validations
FAR = 100  # a trend that needs more than this many budgets says only that


def anchor_curve(rec: RunRecord) -> pd.DataFrame:
    """A run's validation %Opt against its CPU-minutes, one row per validation (``RunRecord.history_frame``)."""
    df = rec.history_frame
    if not {"cpu_minutes", "val_pct_opt"} <= set(df):
        return pd.DataFrame(columns=["CPU-minutes", "val %Opt"])
    return (df[["cpu_minutes", "val_pct_opt"]].dropna().reset_index(drop=True)
            .rename(columns={"cpu_minutes": "CPU-minutes", "val_pct_opt": "val %Opt"}))


def minutes_to_goal(curve: pd.DataFrame, goal: float, points: int = TREND_POINTS) -> float:
    """CPU-minutes at which the log-linear trend of the last ``points`` validations (%Opt = a + b ln t) reaches
    ``goal``: NaN with fewer validations or a trend that does not rise; the last validation's time once reached."""
    tail = curve.tail(points)
    if len(tail) and tail["val %Opt"].max() >= goal:
        return float(tail["CPU-minutes"][tail["val %Opt"] >= goal].iloc[0])
    if len(tail) < 3 or (tail["CPU-minutes"] <= 0).any():
        return math.nan
    b, a = np.polyfit(np.log(tail["CPU-minutes"]), tail["val %Opt"], 1)
    return float(math.exp((goal - a) / b)) if b > 0 else math.nan


def anchor_rows(store: RunStore | None = None) -> pd.DataFrame:
    """One row per point of the anchor sweep: its run's status, CPU-minutes so far, maps seen, validation and test
    %Opt, the goal and the authors' number, whether it is reached and where the trend would reach it."""
    store = store or RunStore()
    rows = []
    for point, cfg, run, rec in sweep_point_records(SWEEPS / f"{ANCHOR_SWEEP}.yaml", store):
        r = RunRecord.from_dict(rec) if rec else None
        curve = anchor_curve(r) if r else pd.DataFrame(columns=["CPU-minutes", "val %Opt"])
        goal = GOAL_PCT_OPT[cfg.model]
        test = r.metric("pct_opt") if r and r.complete else math.nan
        rows.append({"point": point["label"], "planner": cfg.model.upper(), "run": run,
                     "status": r.status.value if r else "not run",
                     "CPU-minutes": float(curve["CPU-minutes"].iloc[-1]) if len(curve) else 0.0,
                     "budget": cfg.budget_minutes,
                     "maps seen": int(r.history[-1].get("samples", 0)) if r and r.history else 0,
                     "validations": len(curve),
                     "val %Opt": float(curve["val %Opt"].max()) if len(curve) else math.nan,
                     "test %Opt": test, "goal %Opt": goal, "authors %Opt": AUTHORS_PCT_OPT[cfg.model],
                     "reached": bool(test >= goal) if test == test else None,
                     "trend reaches goal at": minutes_to_goal(curve, goal)})
    return pd.DataFrame(rows)


def _minutes(m: float) -> str:
    return f"{m:,.0f} CPU-minutes" if m < 6000 else f"{m / 60:,.0f} CPU-hours"


def _trend_md(r) -> str:
    """Where a finished run that fell short would reach its goal at the trend of its last validations."""
    t = r["trend reaches goal at"]
    if t != t:
        return ("; too few validations for a trend" if r["validations"] < 3
                else "; its last validations do not rise toward the goal")
    if t > FAR * r["budget"]:
        return f"; at the trend of its last validations it would reach {r['goal %Opt']:g} only beyond {FAR} times its budget"
    return f"; at the trend of its last validations it would reach {r['goal %Opt']:g} after about {_minutes(t)}"


def anchors_md(rows: pd.DataFrame) -> str:
    """Each anchor point as an item of a markdown list: its test %Opt against the goal and the authors' number, or
    how far it has trained; where it falls short, the budget at which its trend would reach the goal."""
    parts = []
    for _, r in rows[rows["status"] != "not run"].iterrows():
        if r["status"] == "complete":
            head = (f"**{r['point']}**: test %Opt {r['test %Opt']:.2f} after {r['CPU-minutes']:.0f} CPU-minutes and "
                    f"{r['maps seen']:,} mazes ({'at or above' if r['reached'] else 'below'} the {r['goal %Opt']:g} "
                    f"asked; the authors' {r['authors %Opt']:g} after {AUTHORS_MAZES:,})")
        else:
            head = (f"**{r['point']}**: training, {r['CPU-minutes']:.0f} of {r['budget']:g} CPU-minutes so far, best "
                    f"validation %Opt {r['val %Opt']:.2f}")
        if r["status"] == "complete" and not r["reached"]:  # a trend is read at the end of a budget, not mid-rise
            head += _trend_md(r)
        parts.append(head)
    waiting = list(rows["point"][rows["status"] == "not run"])
    if waiting:
        parts.append(f"**{listed(waiting)}**: not trained yet (`spt sweep --workers 2 sweeps/{ANCHOR_SWEEP}.yaml`)")
    return "\n".join(f"- {part}." for part in parts)


def plot_anchor_curves(store: RunStore | None = None):
    """Validation %Opt against CPU-minutes for every anchor run, each planner's goal dashed; None while no run has
    validated yet."""
    points = sweep_point_records(SWEEPS / f"{ANCHOR_SWEEP}.yaml", store or RunStore())
    curves = [(point["label"], anchor_curve(RunRecord.from_dict(rec))) for point, _, _, rec in points if rec]
    curves = [(label, c) for label, c in curves if len(c)]
    if not curves:
        return None
    fig, ax = plt.subplots(figsize=(6.5, 3.6))
    for label, curve in curves:
        ax.plot(curve["CPU-minutes"], curve["val %Opt"], "o-", label=label)
    budgets = [cfg.budget_minutes for _, cfg, _, _ in points]
    ax.set_xlim(0, max(budgets) * 1.02)  # the whole budget: how far each run has come
    for model, goal in GOAL_PCT_OPT.items():
        ax.axhline(goal, ls="--", lw=0.8, color="grey")
        ax.text(ax.get_xlim()[0], goal, f" {model.upper()} goal", va="bottom", fontsize=9, color="grey")
    ax.set(xlabel="CPU-minutes of one core", ylabel="validation %Opt", title="Mazes M=15, authors' recipes")
    ax.legend(fontsize=9)
    fig.tight_layout()
    plt.close(fig)
    return fig


PROTOCOL_SWEEP = "protocol_maze15"  # the same mazes under the arms Claim 1's protocol gave each baseline
ARM_FIELDS = ("hidden", "q_channels", "iterations", "kernel", "forget_bias", "optimizer", "lr", "batch_size")


def _mean_pm(values) -> str:
    return f"{np.mean(values):.2f}" + (f" ± {t_half_width(values):.2f}" if len(values) > 1 else "")


def _arm(cfg) -> dict:
    """A baseline config's ``ARM_FIELDS`` as the model trains them: a zero iteration count or kernel is the model's
    default for the map size, read off the built model."""
    model = build_model(cfg.model, cfg.map_size, **model_kwargs(cfg))
    return {k: getattr(model, k) if k in ("iterations", "kernel") else getattr(cfg, k) for k in ARM_FIELDS}


def protocol_contrast_md(store: RunStore | None = None) -> str:
    """Each baseline on the same mazes under the arm Claim 1's protocol chose for it (``sweeps/protocol_maze15.yaml``,
    tuned on navigation, not on mazes) beside its best anchor run under the authors' recipe: the arm's fields that
    differ, its test %Opt over its stored seeds, and the anchor's; empty until a protocol run of a baseline is stored."""
    store = store or RunStore()
    anchors = {}
    for _, cfg, run, rec in sweep_point_records(SWEEPS / f"{ANCHOR_SWEEP}.yaml", store):
        r = RunRecord.from_dict(rec) if rec else None
        if r and r.complete and (cfg.model not in anchors or r.metric("pct_opt") > anchors[cfg.model].metric("pct_opt")):
            anchors[cfg.model] = r
    arms = {}
    for point, cfg, run, rec in sweep_point_records(SWEEPS / f"{PROTOCOL_SWEEP}.yaml", store):
        r = RunRecord.from_dict(rec) if rec else None
        if cfg.model in anchors and r and r.complete:
            arms.setdefault(cfg.model, []).append(r)
    parts = []
    for model, runs in arms.items():
        mine, theirs = runs[0].config, anchors[model].config
        a, b = _arm(mine), _arm(theirs)
        shown = lambda v: f"{v:g}" if isinstance(v, float) else f"{v}"
        changed = [f"{k} {shown(a[k])}" for k in a if a[k] != b[k]]
        was = [shown(b[k]) for k in a if a[k] != b[k]]
        parts.append(f"{model.upper()} ({', '.join(changed)}, where its anchor has {', '.join(was)}): test %Opt "
                     f"{_mean_pm([r.metric('pct_opt') for r in runs])} after {mine.budget_minutes:g} CPU-minutes "
                     f"({len(runs)} seed{'s' if len(runs) > 1 else ''}), against {anchors[model].metric('pct_opt'):.2f} "
                     f"for its anchor after {theirs.budget_minutes:g}")
    if not parts:
        return ""
    return (f"On the same mazes under the arms Claim 1's protocol chose on navigation M=15 (`sweeps/{PROTOCOL_SWEEP}.yaml`, "
            "not re-tuned on mazes): " + "; ".join(parts) + ".")
