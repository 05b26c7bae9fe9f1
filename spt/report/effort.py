"""How each planner is trained and tuned: today's recipes, the runs in the store and their CPU-hours, and the
baselines' tuning sweep with the points it chose on validation."""
from __future__ import annotations

import math

import pandas as pd

from spt.config import field_defaults
from spt.fileio import ROOT
from spt.recipes import BASELINES, OWN_RECIPE, PROFILE_DEFAULTS, RECIPE_DEFAULTS
from spt.models.vin import PRODUCT_FROM_Q
from spt.report.glue import listed, seeds_cell
from spt.report.tables import MODEL_LABELS
from spt.store import FINISHED, RunStore
from spt.runs.plan import makespan_minutes
from spt.runs.sweep import SWEEPS, load_results, load_spec, sweep_plan_rows, sweep_point_records

TUNING_SWEEP = "tune_baselines_nav15"


def _cpu_hours(rec: dict) -> float:
    """A run's CPU-hours: its CPU seconds over the threads it used times those threads (one core's time each),
    its training clock where an older record lacks CPU time."""
    cfg = rec.get("config") or {}
    seconds = rec.get("cpu_seconds") or rec.get("train_seconds") or 0.0
    threads = cfg.get("threads") or (1 if cfg.get("budget_minutes") else 2)
    return seconds * threads / 3600 if isinstance(seconds, (int, float)) and math.isfinite(seconds) else 0.0


def tuning_effort(store: RunStore | None = None, profile: str = "cpu") -> pd.DataFrame:
    """Per planner: the finished runs of the profile in the store (every recipe search, lever, sweep point and
    Table 1 cell counts as tuning effort), the distinct recipes among them, and their CPU-hours."""
    stored = (store or RunStore()).list()  # read once: every planner's runs come from the same listing
    rows = []
    for model, label in MODEL_LABELS.items():
        runs = [r for r in stored if r["config"].get("model") == model and r["config"].get("profile") == profile
                and r["status"] in ("complete", "diverged")]
        rows.append({"planner": label, "runs": len(runs),
                     "recipes or widths tried": len({(r["config"].get("recipe"), r["config"].get("hidden"),
                                                      r["config"].get("q_channels"), r["config"].get("heads"),
                                                      r["config"].get("lr")) for r in runs}),
                     "CPU-hours": round(sum(_cpu_hours(r) for r in runs), 1)})
    return pd.DataFrame(rows)


def tuning_sweep_table(results: pd.DataFrame | None = None) -> pd.DataFrame | None:
    """The baselines' tuning sweep as it stands (points not yet trained say so): validation scores only.
    ``results``: the sweep's ``load_results`` frame, where the caller has read it already."""
    df = load_results(TUNING_SWEEP) if results is None else results
    if df is None:
        return None
    cols = {"label": "point", "model": "planner", "status": "status", "val_action_accuracy": "val action %",
            "val_hard_action_accuracy": "val hard-cell %", "val_pct_opt": "val %Opt"}
    out = df[[c for c in cols if c in df.columns]].rename(columns=cols)
    out["status"] = out["status"].replace({"not stored": "not trained yet"})
    if "cpu_seconds" in df:
        out["CPU-minutes"] = (df["cpu_seconds"] / 60).round(1)
    out["chosen"] = ""
    for model in BASELINES:  # the best two of each baseline on validation hard cells go on to 3 seeds
        best = df[df["model"] == model]["val_hard_action_accuracy"].dropna().nlargest(CHOSEN).index
        out.loc[best, "chosen"] = ["best", "second"][:len(best)]
    out["planner"] = out["planner"].map(MODEL_LABELS)
    return out


CHOSEN = 2  # points per baseline that train three seeds
SEEDS = 3  # seed 0 in the tuning sweep, seeds 1 and 2 in its seed sweep
SEEDS_SWEEP = f"{TUNING_SWEEP}_seeds"


def vin_path_md() -> str:
    """Which VIN points of the tuning sweep have enough Q-maps for the product path (their stored runs trained before
    it, on the convolutions), and whether a chosen point is among them."""
    df = load_results(TUNING_SWEEP)
    if df is None:
        return ""
    vin = df[(df["model"] == "vin") & (df["status"] == "complete")]
    q = vin["q_channels"].fillna(600)  # the authors' 600 where the point leaves it out
    wide = vin[q >= PRODUCT_FROM_Q]
    chosen = tuning_sweep_table(df)
    chosen_wide = sorted(set(chosen[chosen["chosen"] != ""]["point"]) & set(wide["label"]))
    names = ", ".join(f"{p} ({n:g})" for p, n in zip(wide["label"], q[q >= PRODUCT_FROM_Q]))
    return (f"The VIN points with {PRODUCT_FROM_Q} Q-maps or more ({names}) trained on the convolutions, several "
            "times slower, so they saw fewer maps in their 40 CPU-minutes than VIN would see now; "
            + (f"{' and '.join(chosen_wide)} among the chosen points." if chosen_wide else
               "the chosen VIN points have fewer Q-maps and are not affected."))


def chosen_seeds_table() -> pd.DataFrame | None:
    """The chosen points over their seeds (seed 0 from the tuning sweep, the others from ``SEEDS_SWEEP``):
    validation hard-cell and action accuracy, mean ± 95 % t-interval over the seeds stored."""
    first = load_results(TUNING_SWEEP)
    tuning = tuning_sweep_table(first)
    if tuning is None:
        return None
    runs = pd.concat([f for f in (first, load_results(SEEDS_SWEEP)) if f is not None], ignore_index=True)
    runs = runs[runs["status"] == "complete"]
    rows = []
    for _, point in tuning[tuning["chosen"] != ""].iterrows():
        mine = runs[runs["label"] == point["point"]]
        rows.append({"point": point["point"], "planner": point["planner"], "chosen": point["chosen"],
                     "seeds": f"{len(mine)} of {SEEDS}",
                     "val hard-cell %": seeds_cell(mine["val_hard_action_accuracy"]),
                     "val action %": seeds_cell(mine["val_action_accuracy"])})
    return pd.DataFrame(rows)


def recipes_frame() -> pd.DataFrame:
    """Today's recipes: who trains with each (a profile's SPT, a planner's own), and the fields it sets that differ
    from the configuration's defaults."""
    defaults = field_defaults()
    users = {}
    for profile, values in PROFILE_DEFAULTS.items():
        users.setdefault(values["recipe"], []).append(f"SPT ({profile} profile)")
    for model, recipe in OWN_RECIPE.items():
        users.setdefault(recipe, []).append(MODEL_LABELS.get(model, model))
    for path in sorted((ROOT / "sweeps").glob("*.yaml")):  # the sweeps behind a chapter, not the archive
        spec = load_spec(path)
        named = {(spec.get("train") or {}).get("recipe")} | {p.get("recipe") for p in spec["points"]}
        for name in sorted(n for n in named if n):
            users.setdefault(name, []).append(f"sweeps/{path.name}")
    rows = [{"recipe": name, "trains": ", ".join(dict.fromkeys(users.get(name, ()))) or "the lab notebook's sweeps",
             "sets (beyond the configuration's defaults)": ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
                               for k, v in fields.items() if defaults.get(k) != v)}
            for name, fields in RECIPE_DEFAULTS.items()]
    return pd.DataFrame(rows)


# The sweeps whose runs each claim's evidence and its tuning drew on (today's and the ones they replace).
CLAIM_SWEEPS = {
    "1. SPT plans more accurately than VIN and GPPN": (
        "tune_baselines_nav15", "tune_baselines_nav15_seeds", "tune_vin_product", "protocol_nav15", "protocol_table1",
        "matched_nav15", "matched_manip18", "matched_nav30", "table1_cpu"),
    "2. SPT stays accurate on harder obstacles": (
        "protocol_maze15", "matched_maze15", "matched_maze15_long", "anchors_maze15", "ablations_protocol",
        "ablations_local", "ablations"),
    "3. A mapper trains through the frozen SPT": ("mappers", "mapper_levers", "mapper_levers_budget", "mapper_regimes",
                                                   "mapper_regimes_long"),
}


def claim_costs(store: RunStore | None = None, skip=()) -> pd.DataFrame:
    """Per claim: the stored runs of its sweeps (each run counted once, where sweeps share it), their CPU-hours
    (one core's time), and the runs its sweeps still plan: none of a sweep in ``skip`` (one the book no longer
    reads, e.g. a superseded budget), whose stored runs still count, nor a finished (diverged) run."""
    store = store or RunStore()
    rows = []
    for claim, names in CLAIM_SWEEPS.items():
        done, planned = {}, set()
        for name in names:
            path = SWEEPS / f"{name}.yaml"
            if not path.is_file():
                continue
            for _, _, run, rec in sweep_point_records(path, store):
                if rec and rec.get("status") == "complete":
                    done[run] = rec
                elif name not in skip and not (rec and rec.get("status") in FINISHED):
                    planned.add(run)
        rows.append({"claim": claim, "sweeps": len([n for n in names if (SWEEPS / f"{n}.yaml").is_file()]),
                     "runs stored": len(done), "runs still planned": len(planned),
                     "CPU-hours": round(sum(_cpu_hours(r) for r in done.values()), 1)})
    return pd.DataFrame(rows)


def unfinished_sweeps(store: RunStore | None = None, skip=()) -> pd.DataFrame:
    """Every claim's sweep that still plans runs (but those in ``skip``, e.g. one the book no longer reads): its stored
    complete runs and its planned ones, in the order the claims list them (a sweep two claims share, once)."""
    store = store or RunStore()
    rows, seen = [], set(skip)
    for claim, names in CLAIM_SWEEPS.items():
        for name in (n for n in names if n not in seen and (SWEEPS / f"{n}.yaml").is_file()):
            seen.add(name)
            runs = {run: rec for _, _, run, rec in sweep_point_records(SWEEPS / f"{name}.yaml", store)}
            done = sum(1 for rec in runs.values() if rec and rec.get("status") in FINISHED)
            if done < len(runs):  # a diverged run is finished too: it trains again only when forced
                left = [r["cpu_minutes_left"] for r in sweep_plan_rows(SWEEPS / f"{name}.yaml", store)
                        if not r["finished"]]
                rows.append({"claim": claim.split(".")[0], "sweep": name, "runs stored": done, "runs planned": len(runs),
                             "CPU-hours left": math.nan if None in left else round(sum(left) / 60, 1),
                             "hours with 2 workers": math.nan if None in left else round(makespan_minutes(left, 2) / 60, 1)})
    return pd.DataFrame(rows, columns=["claim", "sweep", "runs stored", "runs planned", "CPU-hours left",
                                       "hours with 2 workers"])



PROTOCOL_SWEEPS = ("protocol_nav15", "protocol_table1", "protocol_maze15", "ablations_protocol")  # `make protocol`


def protocol_status_md(store: RunStore | None = None) -> str:
    """Which of the protocol's sweeps have finished and how far the others have come, as a clause."""
    store = store or RunStore()
    done, going = [], []
    for name in PROTOCOL_SWEEPS:
        runs = [rec for _, _, _, rec in sweep_point_records(SWEEPS / f"{name}.yaml", store)]
        stored = sum(1 for rec in runs if rec and rec.get("status") in FINISHED)
        (done if stored == len(runs) else going).append(
            f"`{name}`" + ("" if stored == len(runs) else f" ({stored} of {len(runs)} runs stored)"))
    return "; ".join(part for part in (
        f"{listed(done)} {'has' if len(done) == 1 else 'have'} finished" if done else "",
        f"{listed(going)} {'is' if len(going) == 1 else 'are'} under way" if going else "") if part)


def remaining_md(store: RunStore | None = None, skip=()) -> str:
    """What the claims' sweeps still have to train, sweep by sweep, and the command that resumes each."""
    todo = unfinished_sweeps(store, skip)
    if not len(todo):
        return "none"
    cost = lambda h: f"about {h:g} CPU-hours left" if h == h else "a cost the stored benchmark cannot estimate"
    parts = [f"`{r['sweep']}` (Claim {r['claim']}: {r['runs stored']} of {r['runs planned']} runs stored, "
             f"{cost(r['CPU-hours left'])})" for _, r in todo.iterrows()]
    known = todo["hours with 2 workers"].dropna()
    total = (f"; about {known.sum():.1f} hours on two cores in all" + (" for those with a cost" if len(known) < len(todo)
                                                                       else "")) if len(known) else ""
    return (", ".join(parts) + total + ", each sweep resuming where it stopped with "
            "`spt sweep --workers 2 sweeps/NAME.yaml`, the protocol's together in one pool with `make protocol` "
            "(`make protocol-plan` lists their runs)")
