"""Claim 1 under one protocol (issue 36): every planner 40 CPU-minutes of one core from scratch at navigation M=15,
three seeds, the same data, validation and test split (``sweeps/protocol_nav15.yaml``). VIN and GPPN enter with the
best two points of their tuning sweep; each baseline's arm is the one of its two with the higher mean validation
hard-cell accuracy over its seeds, so the test split scores only that choice."""
from __future__ import annotations

import math

import pandas as pd

from spt.paper import OVERALL, SETTING_LABELS
from spt.report.comparisons import PLACE, report_comparisons
from spt.report.glue import listed, mean_pm, seeds_cell
from spt.evaluation.metrics import welch_interval
from spt.report.matched import matched_report
from spt.report.strata import seed_means, stratified, stratified_seeds
from spt.recipes import make_config
from spt.runs.sweep import load_results
from spt.store import RunStore

PROTOCOL = "protocol_nav15"
SUBJECT = "SPT"


def protocol_choice(results: pd.DataFrame | None = None) -> dict[str, str]:
    """{model: the point label its arm uses} for every baseline with a finished run: the label with the highest mean
    validation hard-cell accuracy over its finished seeds."""
    df = load_results(PROTOCOL) if results is None else results
    if df is None:
        return {}
    done = df[(df["status"] == "complete") & (df["model"] != "spt")]
    means = done.groupby(["model", "label"], sort=False)["val_hard_action_accuracy"].mean()
    return {model: group.droplevel(0).idxmax() for model, group in means.groupby(level=0, sort=False)}


def _seeds(n: int) -> str:
    return f"{n} seed" + ("" if n == 1 else "s")


def choice_md(choice: dict[str, str], results: pd.DataFrame | None = None) -> str:
    """The arms chosen on validation, with the seeds each choice rests on."""
    df = None if not choice else load_results(PROTOCOL) if results is None else results
    if df is None:
        return "No baseline run of the protocol is stored yet."
    done = df[df["status"] == "complete"]
    parts = []
    for model, label in choice.items():
        mine = done[(done["model"] == model)]
        seeds = mine.groupby("label", sort=False).size()
        others = [f"{other} ({_seeds(seeds[other])})" for other in seeds.index if other != label]
        parts.append(f"{label} ({_seeds(seeds[label])})" + (f" over {', '.join(others)}" if others else ""))
    return "On validation hard-cell accuracy the arms are " + "; ".join(parts) + "."


def protocol_report(profile: str = "cpu") -> dict:
    """``matched_report`` of the protocol sweep, SPT against each baseline's chosen arm; ``final`` once every point
    of the sweep has finished (the validation choice of arms can no longer change)."""
    results = load_results(PROTOCOL)
    choice = protocol_choice(results) if results is not None else {}
    report = matched_report("nav", 15, profile, name=PROTOCOL, arms=[SUBJECT, *choice.values()])
    if report["available"] and SUBJECT not in set(report["summary"]["planner"]):
        report["verdict"] = (f"{report['setting']}: {SUBJECT}'s arm is not trained yet (`spt sweep --workers 2 "
                             f"sweeps/{PROTOCOL}.yaml`), so there is no comparison.")
    final = results is not None and bool((results["status"] == "complete").all())
    return dict(report, choice=choice, choice_text=choice_md(choice, results), final=final)


def protocol_ready(protocol: dict) -> bool:
    """Whether Claim 1 reads the protocol: its sweep has finished (the arms are final) and holds every seed of them."""
    return bool(protocol.get("available") and protocol.get("final") and protocol.get("complete"))


def claim2_strata(profile: str = "cpu", protocol: dict | None = None) -> pd.DataFrame:
    """Claim 2's strata (``spt.report.strata``): over the protocol's seeds of every planner once ``protocol_ready``
    (means over seeds, planners by their first name), else on the setting's Table 1 runs, one each."""
    p = protocol if protocol is not None else protocol_report(profile)
    if not protocol_ready(p):
        return stratified("nav", 15, profile)
    means = seed_means(stratified_seeds(p["runs"], "nav", 15, profile))
    return means.assign(predictor=[n if n.startswith("Euclidean") else planner_name(n) for n in means["predictor"]])


def seed_runs(report: dict, seed: int = 0) -> dict[str, str]:
    """{planner: run name} of one seed of a protocol report's arms (planners by their first name), for figures that
    show one run each; empty when no arm has that seed stored."""
    if not report.get("available"):
        return {}
    rows = report["runs"][report["runs"]["seed"] == seed]
    return {planner_name(r["planner"]): r["run"] for _, r in rows.iterrows()}


# Table 1 under the protocol (issue 36): the same runs give every cell, 3 seeds each, fine-tunes counting their stages.
TABLE1_PROTOCOL = "protocol_table1"
TABLE1_SETTINGS = (("nav", 15), ("nav", 30), ("nav", 50), ("manip", 18), ("manip", 36))
PAPER_MARGINS = {"VIN": OVERALL["SPT (paper)"] - OVERALL["VIN (paper)"],
                 "GPPN": OVERALL["SPT (paper)"] - OVERALL["GPPN (paper)"]}  # "7-19 points": its Overall margins


def planner_name(label: str) -> str:
    """The planner a point of the protocol's Table 1 trains ("VIN nav30" -> "VIN")."""
    return label.split()[0]


def protocol_table1_reports(profile: str = "cpu", store=None) -> list[dict]:
    """``matched_report`` of every Table 1 setting from the protocol's Table 1 sweep, in the paper's column order."""
    return [matched_report(task, size, profile, store, TABLE1_PROTOCOL, planner_of=planner_name)
            for task, size in TABLE1_SETTINGS]


def protocol_table1(reports: list[dict], metric: str = "hard-cell %") -> pd.DataFrame:
    """Planners by settings on one metric: mean ± 95 % half-width over seeds (with the seeds where fewer than
    planned), "not learned" where the validation gate says so, "not run" where no seed is stored."""
    planners = list(dict.fromkeys(p for r in reports for p in r.get("planners", ())))
    table = pd.DataFrame(index=pd.Index(planners, name="planner"))
    for r in reports:
        cells = {}
        for planner in planners:
            rows = r["summary"][r["summary"]["planner"] == planner] if r.get("available") else ()
            if not len(rows):
                cells[planner] = "not run"
                continue
            row = rows.iloc[0]
            cell = mean_pm(row[metric], row[f"{metric} ±"])
            cell += "" if row["seeds"] == r["seeds_planned"] else f" ({row['seeds']} of {r['seeds_planned']} seeds)"
            cells[planner] = cell if row["learned?"] == "yes" else f"{cell}, not learned"
        table[r["setting"]] = pd.Series(cells)
    return table.reset_index()


def overall_margins(reports: list[dict], metric: str = "action_accuracy") -> pd.DataFrame:
    """The paper's "7-19 points" as it was meant: SPT's margin over each baseline on the Overall (the mean over the
    five settings) of ``metric``. Each seed's Overall is the mean of its chain's five cells (seed s at every setting),
    so the margin carries a Welch interval over seeds (none with one seed a side). Only the seeds whose chain holds
    every setting count (``seeds``): until the sweep has finished the margins are provisional. Empty while a setting
    has no run or SPT no whole chain."""
    if not reports or not all(r.get("available") for r in reports):
        return pd.DataFrame()
    runs = pd.concat([r["runs"].assign(setting=r["setting"]) for r in reports])
    chains = runs.groupby(["planner", "seed"])
    overall = chains[metric].mean()[chains["setting"].nunique() == len(reports)]
    if SUBJECT not in overall.index.unique(0):
        return pd.DataFrame()
    rows = []
    for other in (p for p in overall.index.unique(0) if p != SUBJECT):
        d, lo, hi = welch_interval(overall[SUBJECT], overall[other])
        rows.append({"comparison": f"{SUBJECT} − {other}", "ours": d,
                     "95 % interval": "—" if lo != lo else f"{lo:+.2f} to {hi:+.2f}",
                     "seeds": f"{len(overall[SUBJECT])} and {len(overall[other])}",
                     "paper": PAPER_MARGINS.get(other, math.nan)})
    return pd.DataFrame(rows)


def setting_standing(report: dict) -> str:
    """Where SPT stands at one setting on hard cells, from its differences: ahead of, behind or not distinguishable
    from each baseline (Welch's interval), undecided where a side has one seed, and the baselines that did not learn."""
    groups, unlearned = {}, []
    for c in report_comparisons(report):
        if not c.counts:
            unlearned.append(c.why or f"{c.other} not learned")
            continue
        key = "single" if c.one_seed else c.resolved
        groups.setdefault(key, []).append(c.other)
    words = {**{k: f"{place} {{}}" for k, place in PLACE.items()}, "single": "undecided against {} (one seed a side)"}
    parts = [words[k].format(listed(groups[k])) for k in words if k in groups]
    text = f"{report['setting']}, hard cells: " + (f"{SUBJECT} " + ", ".join(parts) if parts else "no comparison")
    return text + "".join(f"; {u}" for u in unlearned) + "."


def table1_verdicts(reports: list[dict], stated: str | None = None, brief: bool = False) -> str:
    """Claim 1 per setting under the protocol: each setting's comparisons sentence (``brief``: its standing alone,
    ``setting_standing``, for a page that tables the differences), or why it has none yet (the settings with no run
    stored named once); the setting ``stated`` already (its verdict shown above) reads "as above"."""
    parts, waiting = [], []
    for r in reports:
        if r.get("available") and r["setting"] == stated and SUBJECT in set(r["summary"]["planner"]):
            parts.append(f"{r['setting']}: as above.")
        elif not r.get("available"):
            waiting.append(r["setting"])
        elif SUBJECT not in set(r["summary"]["planner"]):
            n = len(r["runs"])
            parts.append(f"{r['setting']}: {SUBJECT} not trained yet ({n} baseline run{'s' * (n != 1)} stored).")
        else:
            parts.append(setting_standing(r) if brief else r["verdict"])
    if waiting:
        parts.append(f"{listed(waiting)}: not run yet (`spt sweep --workers 2 sweeps/{TABLE1_PROTOCOL}.yaml`).")
    return " ".join(parts)


RISING_POINTS = 0.5  # a seed whose last evaluation interval gained more than this is still rising


def per_cpu_minute(curves: pd.DataFrame, at=(5, 15), metric: str = "hard_action_accuracy",
                   rising: float = RISING_POINTS, clock: str = "cpu_minutes") -> pd.DataFrame:
    """The per-CPU-minute statement from the same runs: per planner, the validation ``metric`` a run would have
    chosen had its budget ended at each of ``at`` CPU-minutes (its best evaluation up to then) and at its full budget,
    as mean ± 95 % half-width over seeds ("—" where no evaluation falls that early). An evaluation scheduled at t
    is recorded after its own validation, so those up to 10 % past t count as at t. Beside them, the last evaluation
    interval's gain and the seeds still rising at the end (gaining more than ``rising`` points): where a planner
    is, the budget did not reach its plateau. ``clock``: the column the minutes are read from (``stage_minutes``
    counts a fine-tuned setting's from the start of its fine-tuning)."""
    if not len(curves):
        return pd.DataFrame()
    rows = []
    for planner, mine in curves.groupby("planner", sort=False):
        row = {"planner": planner}
        for limit in (*at, None):
            best = [g.loc[g[clock] <= 1.1 * limit if limit else slice(None), metric].max()
                    for _, g in mine.groupby("seed")]
            best = [b for b in best if b == b]
            row[f"at {limit:g} CPU-minutes" if limit else "full budget"] = seeds_cell(best, missing="—")
        gains = last_gains(mine, metric)
        row["last interval's gain"] = seeds_cell(gains, missing="—")
        row["still rising"] = f"{sum(x > rising for x in gains)} of {len(gains)} seeds"
        rows.append(row)
    return pd.DataFrame(rows)


def last_gains(curves: pd.DataFrame, metric: str = "hard_action_accuracy") -> list[float]:
    """Per seed of ``curves`` (one planner's), how much ``metric`` changed over its last evaluation interval."""
    return [float(g[metric].iloc[-1] - g[metric].iloc[-2]) for _, g in curves.groupby("seed") if len(g) > 1]


def stage_per_cpu_minute(reports: list[dict], at=(5, 15)) -> pd.DataFrame:
    """``per_cpu_minute`` of every Table 1 setting with stored runs, its minutes counted within the setting's own
    stage (a fine-tuned setting's from the start of its fine-tuning, out of ``stage_budget``), one block per setting."""
    tables = [per_cpu_minute(r["curves"], at, clock="stage_minutes").assign(setting=r["setting"])
              for r in reports if r.get("available")]
    if not tables:
        return pd.DataFrame()
    table = pd.concat(tables, ignore_index=True)
    return table[["setting", *[c for c in table.columns if c != "setting"]]]


def planner_records(reports: list[dict], store=None):
    """(setting, planner by its first name, its rows of the report's runs, their stored records) for every planner
    of every setting with runs: what the tables below read per cell."""
    store = store or RunStore()
    for r in (r for r in reports if r.get("available")):
        for planner, mine in r["runs"].groupby("planner", sort=False):
            recs = [rec for rec in map(store.run, mine["run"]) if rec is not None]
            yield r["setting"], planner_name(planner), mine, recs


def sitting_spread(reports: list[dict], store=None, metric: str = "hard_action_accuracy") -> pd.DataFrame:
    """Per setting and planner, how many sittings its seeds were trained in (a sitting starts its sweep from a new
    commit, so a run's recorded code version names its sitting) beside the seeds' spread on ``metric``: the
    protocol's intervals are over seeds trained in different sittings on different cores, so they hold that spread."""
    rows = []
    for setting, planner, mine, recs in planner_records(reports, store):
        values = mine[metric].astype(float)
        rows.append({"setting": setting, "planner": planner, "seeds": len(mine),
                     "sittings": len({rec.git_commit for rec in recs if rec.git_commit}),
                     "lowest": values.min(), "highest": values.max(), "spread": values.max() - values.min()})
    return pd.DataFrame(rows)


def sitting_spread_md(table: pd.DataFrame) -> str:
    """The sitting table in a sentence: the widest spread among the cells whose seeds span sittings."""
    spanning = table[(table["sittings"] > 1) & (table["seeds"] > 1)] if len(table) else table
    if not len(spanning):
        return "No cell's seeds span two sittings yet."
    widest = spanning.loc[spanning["spread"].idxmax()]
    return (f"{len(spanning)} of {len(table)} cells have seeds from two or more sittings; among them the seeds' "
            f"hard-cell accuracies (seed and sitting together) spread by {spanning['spread'].min():.2f} to "
            f"{spanning['spread'].max():.2f} points "
            f"(widest: {widest['planner']} at {widest['setting']}, {widest['sittings']} sittings), and every such cell's "
            "interval above is over those seeds.")


def seed_metric(report: dict, planner: str, metric: str, store=None) -> str:
    """One planner's test ``metric`` over its stored seeds in a protocol report, as a cell ("mean ± half-width";
    "not run" without one): any metric its runs' records hold, the reproduction's accuracy included."""
    store = store or RunStore()
    if not report.get("available"):
        return "not run"
    mine = report["runs"][report["runs"]["planner"].map(planner_name) == planner]
    recs = [store.run(name) for name in mine["run"]]
    return seeds_cell([rec.metric(metric) for rec in recs if rec is not None and rec.complete])


def subject_cells_md(reports: list[dict], planner: str = SUBJECT) -> str:
    """One planner across the protocol's Table 1, a clause per setting with stored runs: test action and hard-cell
    accuracy over its seeds, with the seeds where fewer than planned."""
    parts = []
    for r in (r for r in reports if r.get("available")):
        rows = r["summary"][r["summary"]["planner"].map(planner_name) == planner]
        if not len(rows):
            continue
        row = rows.iloc[0]
        seeds = "" if row["seeds"] == r["seeds_planned"] else f" ({row['seeds']} of {r['seeds_planned']} seeds)"
        parts.append(f"{r['setting']}: {mean_pm(row['action %'], row['action % ±'])} % action and "
                     f"{mean_pm(row['hard-cell %'], row['hard-cell % ±'])} % on hard cells{seeds}")
    return ("; ".join(parts) + ".") if parts else f"No {planner} run of the protocol is stored yet."


def maps_seen_table(reports: list[dict], store=None) -> pd.DataFrame:
    """Setting by planner: the training maps each planner saw in its setting's own stage (a fine-tune's from its
    start), mean over its stored seeds, and how many passes over the setting's training maps that makes (the
    records' epochs): the same CPU budget buys each planner a different amount of data."""
    rows = []
    for setting, planner, _, recs in planner_records(reports, store):
        recs = [rec for rec in recs if rec.history]
        rows.append({"setting": setting, "planner": planner, "seeds": len(recs),
                     "maps seen": round(float(pd.Series([rec.maps_seen for rec in recs]).mean())),
                     "passes over the training maps": float(pd.Series(
                         [rec.history[-1].get("epoch", math.nan) for rec in recs]).mean())})
    return pd.DataFrame(rows)


def _maps_against(table: pd.DataFrame, subject: str):
    """Per other planner, its maps seen over the subject's, per setting; and the subject's row with the fewest passes."""
    wide = table.pivot_table(index="setting", columns="planner", values="maps seen", sort=False)
    ratios = {other: (wide[other] / wide[subject]).dropna() for other in wide.columns if other != subject}
    fewest = table[table["planner"] == subject].sort_values("passes over the training maps").iloc[0]
    return {other: r for other, r in ratios.items() if len(r)}, fewest


def maps_seen_md(table: pd.DataFrame, subject: str = SUBJECT) -> str:
    """The maps table in a sentence: per other planner, how many times the subject's maps it saw (the range over
    settings), and the fewest passes over its training maps the subject made in a setting."""
    if not len(table) or subject not in set(table["planner"]):
        return ""
    ratios, fewest = _maps_against(table, subject)
    parts = [f"{other} {r.min():.2g}–{r.max():.2g}×" for other, r in ratios.items()]
    return (f"The same CPU budget buys the planners different amounts of data: per setting, against {subject}'s maps, "
            f"{' and '.join(parts)} as many; {subject}'s fewest were {fewest['passes over the training maps']:.2g} "
            f"passes over the training maps ({fewest['setting']}). Maps seen in each setting's own stage (a fine-tune's "
            "from its start), mean over the stored seeds, and the passes they make:")


def maps_ratio_md(table: pd.DataFrame, subject: str = SUBJECT, other: str = "VIN") -> str:
    """Why a CPU budget is not the paper's budget, in a sentence from the maps table: how many times the subject's
    training maps ``other`` saw per setting, and the subject's fewest passes over its training maps."""
    if not len(table) or not {subject, other} <= set(table["planner"]):
        return "the maps each planner saw are not stored yet."
    ratios, fewest = _maps_against(table, subject)
    ratio = ratios.get(other, pd.Series(dtype=float))
    task, size = next(key for key, label in SETTING_LABELS.items() if label == fewest["setting"])
    paper_epochs = make_config(task, size, "paper").epochs
    return (f"in the same CPU-minutes {other} trained on {ratio.min():.2g}–{ratio.max():.2g} times as many maps as "
            f"{subject} ({len(ratio)} settings), and at {fewest['setting']} {subject} made "
            f"{fewest['passes over the training maps']:.2g} passes over its training maps, where the paper profile "
            f"trains {paper_epochs} epochs.")
