"""Planners compared as data: one ``Comparison`` per pair of planners and metric (the mean difference over seeds
and its Welch 95 % interval, and whether it counts), read from a matched report's differences, and the one
renderer that phrases a setting's comparisons (``comparisons_md``). Deciding and phrasing are apart: the verdict
words come from these records (``spt.report.verdicts.decide``), the sentences only say what the records hold."""
from __future__ import annotations

import math
from dataclasses import dataclass

import pandas as pd

from spt.report.glue import listed

METRICS = {"action_accuracy": "action %", "hard_action_accuracy": "hard-cell %", "pct_opt": "%Opt"}
NOT_LEARNED = "not learned at this budget"
PLACE = {"ahead": "ahead of", "behind": "behind", "tied": "not distinguishable from"}  # a side, before the other's name


@dataclass(frozen=True)
class Comparison:
    """``subject`` minus ``other`` on ``metric``: the mean difference over seeds and its 95 % interval (NaN bounds
    with one seed), and whether it counts (both planners learned; ``why`` says which did not)."""
    subject: str
    other: str
    metric: str
    difference: float
    low: float
    high: float
    counts: bool
    why: str = ""

    @property
    def direction(self) -> str:
        """"ahead", "behind" (the interval excludes 0), "tied" (it holds 0); with one seed, the sign alone."""
        if self.one_seed:
            return "ahead" if self.difference > 0 else "behind"
        return "ahead" if self.low > 0 else "behind" if self.high < 0 else "tied"

    @property
    def resolved(self) -> str:
        """"ahead" or "behind" where the interval leaves 0, else "tied"; with one seed (no interval) "tied": unlike
        ``direction``, a verdict or a standing does not read a sign alone."""
        return "ahead" if self.low > 0 else "behind" if self.high < 0 else "tied"

    @property
    def one_seed(self) -> bool:
        return math.isnan(self.low)

    @property
    def interval(self) -> str:
        return "one seed" if self.one_seed else f"{self.low:+.2f} to {self.high:+.2f}"


def from_differences(diffs: pd.DataFrame | None, metrics=tuple(METRICS)) -> tuple:
    """The records of a differences table (``spt.report.matched.differences``), per row and metric."""
    if diffs is None or not len(diffs):
        return ()
    out = []
    for _, row in diffs.iterrows():
        subject, other = (p.strip() for p in row["comparison"].split("−"))
        counts = row["counts?"] == "yes"
        why = "" if counts else row["counts?"].removeprefix("no: ")
        out += [Comparison(subject, other, m, float(row[METRICS[m]]), float(row[f"_{m}_lo"]), float(row[f"_{m}_hi"]),
                           counts, why) for m in metrics]
    return tuple(out)


def report_comparisons(report: dict, metric: str = "hard_action_accuracy") -> tuple:
    """A report's differences on ``metric`` (hard cells unless named) as ``Comparison`` records."""
    return from_differences(report.get("differences"), metrics=(metric,))


def _pair_md(pair: dict) -> str:
    """One pair's sentence: where it stands on action accuracy, with the hard-cell and %Opt differences."""
    action, hard, opt = (pair[m] for m in METRICS)
    place = f"{PLACE[action.direction]} {action.other}"
    if action.one_seed:  # one seed: the differences alone, "no interval" said once
        text = (f"{action.subject} is {place} (one seed, no interval): {action.difference:+.2f} action points, "
                f"hard cells {hard.difference:+.2f}, %Opt {opt.difference:+.2f}")
    else:
        text = (f"{action.subject} is {place}: {action.difference:+.2f} action points (95 % interval "
                f"{action.interval}), hard cells {hard.difference:+.2f} ({hard.interval}), %Opt {opt.difference:+.2f} "
                f"({opt.interval})")
    if action.direction == "tied" and opt.direction != "tied" and not opt.one_seed:
        text += f", so on whole optimal paths it is {'ahead of' if opt.direction == 'ahead' else 'behind'} {opt.other}"
    return text


def comparisons_md(setting: str, budget: float, compared) -> str:
    """A setting's comparisons at matched compute, one clause per pair, from the records alone."""
    pairs = {}
    for c in compared:
        pairs.setdefault((c.subject, c.other), {})[c.metric] = c
    if not pairs:
        return f"{setting}: no matched-compute comparison is stored yet."
    parts, subject = [], next(iter(pairs))[0]
    for (_, other), pair in pairs.items():
        first = next(iter(pair.values()))
        parts.append(_pair_md(pair) if first.counts else f"the comparison with {other} does not count ({first.why})")
    others_out = [not p[next(iter(p))].counts and p[next(iter(p))].why.startswith(o) for (_, o), p in pairs.items()]
    lead = (f" {subject} is the only planner above the obstacle-blind heuristic at this budget, so"
            if all(others_out) else "")
    return f"{setting}, {budget:g} CPU-minutes each:{lead} " + "; ".join(parts) + "."


def failed_seeds_md(runs: pd.DataFrame) -> str:
    """"1 of VIN's 3 seeds did not learn (…)" for the planners some of whose seeds ended at or below the heuristic on
    their validation maps although the planner's mean is above it: its interval is wide for that reason ("" if none)."""
    if runs is None or not {"val_action_accuracy", "val_bar"} <= set(runs):
        return ""
    parts = []
    for planner, g in runs.groupby("planner", sort=False):
        failed = int((g["val_action_accuracy"] <= g["val_bar"]).sum())
        if failed and failed < len(g):
            parts.append(f"{failed} of {planner}'s {len(g)} seeds")
    if not parts:
        return ""
    return (listed(parts) + " did not learn (validation action accuracy at or below the heuristic's), which "
            "widens " + ("its" if len(parts) == 1 else "their") + " interval")
