"""Table 1's Claim 1 paragraph and the strata's Claim 2 paragraph as data: a typed record per claim (what was judged,
the margins, what could not be judged and why, the verdict word) and one renderer each. Deciding and phrasing are
apart, as for the matched-compute comparisons (``spt.report.comparisons``): tests assert the records' fields."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from spt.paper import SETTING_LABELS, SETTINGS, TABLE1
from spt.report.curves import Trend, is_number, trend_of
from spt.report.strata import detour_drops, detour_loss_spread
from spt.report.tables import NOT_LEARNED_TEXT, not_learned_mask, our_rows

BASELINES = ("VIN", "GPPN")


@dataclass(frozen=True)
class Table1Judgement:
    """Claim 1 on Table 1's rows: per judged setting, SPT minus the better baseline that learned (action and
    hard-cell accuracy), the paper's margin, the settings not judged with who had not learned, and the verdict."""
    word: str                       # holds / does not hold / holds in most settings / ... / cannot be judged
    action_gaps: dict = field(default_factory=dict)
    hard_gaps: dict = field(default_factory=dict)
    paper_gaps: dict = field(default_factory=dict)
    not_judged: dict = field(default_factory=dict)   # setting -> the planners that had not learned there
    reason: str = ""                                 # why nothing can be judged, when word is "cannot be judged"
    runs: int = 0                                    # Table 1 runs behind the rows (from the budget table)
    rising: int = 0                                  # of those, still improving when their budget ended
    stuck: int = 0                                   # of those, never left the uniform policy

    @property
    def judged(self) -> tuple:
        return tuple(self.action_gaps)

    @property
    def wins(self) -> tuple:
        return tuple(c for c, g in self.action_gaps.items() if g > 0)

    @property
    def losses(self) -> tuple:
        return tuple(c for c in self.judged if c not in self.wins)


def judge_table1(table: pd.DataFrame, profile: str, hard: pd.DataFrame | None = None,
                 budget: pd.DataFrame | None = None) -> Table1Judgement:
    """The record of Claim 1 on Table 1 (``table`` on action accuracy, ``hard`` on hard cells, ``budget`` the
    per-cell budget table). A cell at or below the obstacle-blind heuristic has not learned: it counts neither way."""
    ours = our_rows(table, profile)
    if "SPT" not in ours or not any(k in ours for k in BASELINES):
        return Table1Judgement("cannot be judged", reason="our VIN and GPPN runs are missing")
    done = [c for c in table.columns if c != "Overall" and all(is_number(ours[m][c]) for m in ours)]
    if not done:
        return Table1Judgement("cannot be judged", reason="no setting has all three planners trained")
    learned = not_learned_mask(table, profile)
    rivals = {c: [m for m in ours if m != "SPT" and learned.get((m, c), True)] for c in done}
    judged = [c for c in done if learned.get(("SPT", c), True) and rivals[c]]
    not_judged = {c: ("SPT",) if not learned.get(("SPT", c), True) else
                  tuple(m for m in ours if m != "SPT" and m not in rivals[c]) for c in done if c not in judged}
    trends = [trend_of(v) for v in budget["validation curve at the end"]] if budget is not None and len(budget) else []
    counts = dict(runs=len(trends), rising=trends.count(Trend.RISING), stuck=trends.count(Trend.STUCK))
    if not judged:
        return Table1Judgement("cannot be judged", not_judged=not_judged, reason=(
            f"in every setting SPT, or both baselines, score at or below the obstacle-blind Euclidean heuristic "
            f"({NOT_LEARNED_TEXT})"), **counts)
    gaps = {c: min(ours["SPT"][c] - ours[m][c] for m in rivals[c]) for c in judged}
    h = our_rows(hard, profile) if hard is not None else {}
    hard_gaps = {c: min(h["SPT"][c] - h[m][c] for m in rivals[c]) for c in judged
                 if h and all(is_number(h[m][c]) for m in h)}
    paper = {lab: TABLE1["SPT (paper)"][i] - max(TABLE1["VIN (paper)"][i], TABLE1["GPPN (paper)"][i])
             for i, lab in enumerate(SETTING_LABELS[s] for s in SETTINGS)}
    wins = sum(g > 0 for g in gaps.values())
    word = ("holds" if wins == len(judged) else "does not hold" if not wins else
            "holds in most settings" if 2 * wins > len(judged) else "does not hold in most settings")
    return Table1Judgement(word, gaps, hard_gaps, paper, not_judged, **counts)


def _span(gaps: dict) -> str:
    lo, hi = min(gaps.values()), max(gaps.values())
    return f"{lo:+.2f}" if abs(hi - lo) < 0.005 else f"{lo:+.2f} to {hi:+.2f}"


def table1_md(j: Table1Judgement) -> str:
    """The Claim 1 paragraph under Table 1, from the record alone."""
    if j.word == "cannot be judged":
        return f"Claim 1 cannot be judged{' at this budget' if j.not_judged else ' yet'}: {j.reason}."
    n = len(j.judged)
    partial = n < 5
    scope = "" if not partial else (" in the one setting that can be judged" if n == 1 else
                                    f" in the {n} settings that can be judged")
    out = [f"On action accuracy SPT beats every baseline that learned in {len(j.wins)} of {n} "
           f"setting{'s' if n > 1 else ''}{' that can be judged' if partial else ''} "
           f"(margin over the better such baseline: {_span(j.action_gaps)} points; in the paper {_span(j.paper_gaps)})."]
    if j.not_judged:
        out.append("Not judged: " + ", ".join(f"{c} ({' and '.join(who)} {NOT_LEARNED_TEXT})"
                                              for c, who in j.not_judged.items()) + ".")
    if j.hard_gaps:
        out.append(f"On the hard cells it beats them in {sum(g > 0 for g in j.hard_gaps.values())} of "
                   f"{len(j.hard_gaps)} (margin {_span(j.hard_gaps)} points).")
    head = f"{j.word} here{scope}" if j.word in ("holds", "does not hold") else j.word.replace(" in most", " here in most")
    out.append(f"Claim 1 **{head}**" + (f" ({', '.join(j.losses)} against it)." if j.wins and j.losses else "."))
    if j.runs:
        out.append(f"{j.rising} of the {j.runs} runs were still improving when their CPU budget ended"
                   + (f", {j.stuck} never left the uniform policy" if j.stuck else "")
                   + ", and every run saw a small fraction of the paper's training budget, so this compares "
                   "budget-limited planners, not converged ones.")
    return " ".join(out)


def claim1_verdict(table: pd.DataFrame, profile: str, hard: pd.DataFrame | None = None,
                   budget: pd.DataFrame | None = None) -> str:
    """Whether Claim 1 (SPT beats VIN and GPPN, by 7-19 points in the paper) holds in our Table 1 rows, in words."""
    return table1_md(judge_table1(table, profile, hard, budget))


@dataclass(frozen=True)
class DetourJudgement:
    """Claim 2 on Table 1's navigation M=15 runs: each planner's action accuracy on cells with no detour and on
    cells with the longest detours, and where SPT loses less or more than each baseline (one run each)."""
    drops: dict = field(default_factory=dict)        # planner -> (no-detour accuracy, longest-detour accuracy)
    seeds: int = 1                                   # runs per planner behind each accuracy (their mean)
    spread: dict = field(default_factory=dict)       # planner -> 95 % half-width of its loss over seeds

    @property
    def lost(self) -> dict:
        return {k: a - b for k, (a, b) in self.drops.items()}

    @property
    def spt_loses_less_than(self) -> tuple:
        lost = self.lost
        return tuple(k for k in lost if k != "SPT" and "SPT" in lost and lost["SPT"] < lost[k])

    @property
    def spt_loses_more_than(self) -> tuple:
        return tuple(k for k in self.lost if k != "SPT" and k not in self.spt_loses_less_than)


def judge_detours(strata: pd.DataFrame) -> DetourJudgement:
    """The record from a strata table (``spt.report.strata.stratified``); reference predictors are left out."""
    counted = strata[(strata["predictor"] == "SPT") & (strata["seeds"] > 0)] if "seeds" in strata else ()
    seeds = int(counted["seeds"].min()) if len(counted) else 1
    drops = {k: v for k, v in detour_drops(strata).items() if k in ("SPT",) + BASELINES and not np.isnan(v[0])}
    spread = {k: v for k, v in detour_loss_spread(strata).items() if k in drops}
    return DetourJudgement(drops, seeds=seeds, spread=spread)


def detours_md(j: DetourJudgement) -> str:
    """The detour half of the Claim 2 paragraph, from the record alone."""
    if "SPT" not in j.drops:
        return "No Table 1 navigation M=15 SPT run to stratify."
    text = ("From cells with no detour to cells whose path is over 1.5 times the obstacle-free one, "
            + ", ".join(f"{k} falls from {a:.2f} to {b:.2f} %" for k, (a, b) in j.drops.items()) + ".")
    said = ([f"less than {' and '.join(j.spt_loses_less_than)}"] if j.spt_loses_less_than else []) + \
           ([f"more than {' and '.join(j.spt_loses_more_than)}"] if j.spt_loses_more_than else [])
    if not said:
        return text
    loss = lambda k: f"{j.lost[k]:.2f}" + (f" ± {j.spread[k]:.2f}" if k in j.spread else "")
    others = ", ".join(f"{k} {loss(k)}" for k in j.lost if k != "SPT")
    how = ("one run each, no interval" if j.seeds < 2 else
           f"means over {j.seeds} seeds" + (", ± a 95 % t-interval of each seed's loss" if j.spread else ""))
    return text + f" SPT loses {loss('SPT')} points on long detours ({others}): {' but '.join(said)} ({how})."


def claim2_verdict(strata: pd.DataFrame, maze: dict, verdict=None, transfer: str = "") -> str:
    """Claim 2 in a few sentences: the verdict's word and caveat (``spt.report.verdicts.claim2``) where given, the
    obstacle transfer sentence (``strata.transfer_md``) where given, the detour losses of the stratified runs, then
    the maze comparison: its hard-cell differences where they count (the chapter's maze section has every metric),
    else the maze report's verdict."""
    lead = f"**{verdict.word.capitalize()}** ({verdict.caveat}). " if verdict is not None else ""
    hard = [c for c in (verdict.comparisons if verdict is not None else ()) if c.metric == "hard_action_accuracy"]
    if hard and all(c.counts for c in hard):
        mazes = (f"On mazes ({maze['budget']:g} CPU-minutes a run), SPT minus each baseline on hard cells: "
                 + ", ".join(f"{c.other} {c.difference:+.2f} ({c.interval})" for c in hard) + ".")
    else:
        mazes = maze["verdict"]
    return f"{lead}{transfer + ' ' if transfer else ''}{detours_md(judge_detours(strata))} {mazes}"
