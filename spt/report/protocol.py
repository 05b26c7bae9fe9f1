"""Claim 1 under one protocol (issue 36): every planner 40 CPU-minutes of one core from scratch at navigation M=15,
three seeds, the same data, validation and test split (``sweeps/protocol_nav15.yaml``). VIN and GPPN enter with the
best two points of their tuning sweep; each baseline's arm is the one of its two with the higher mean validation
hard-cell accuracy over its seeds, so the test split scores only that choice."""
from __future__ import annotations

import pandas as pd

from spt.report.matched import matched_report
from spt.runs.sweep import load_results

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
