"""Each claim's verdict as a small typed record, decided from the stores, and one renderer for all of them.

A verdict word is one of ``WORDS``. The rules are stated where they are applied: a comparison counts only
where every planner in it has learned (above the obstacle-blind heuristic on action accuracy); a test that
cannot come out either way (its planner bounded below the baseline it must beat) is inconclusive.
"""
from __future__ import annotations

from dataclasses import dataclass

import pandas as pd
from spt.store import RunStore
from spt.paper import OVERALL, TABLE1
from spt.report.comparisons import failed_seeds_md, report_comparisons
from spt.report.glue import NOT_RESCORABLE, listed, mean_pm, missing_checkpoints
from spt.report.matched import budget_reports, longest_available, matched_report
from spt.report.mapping import _kind_runs, baselines
from spt.report.protocol import protocol_ready, protocol_report, protocol_table1_reports
from spt.report.table1_words import (by_planner_md, overall_md, rising_planners, still_rising_md, table1_progress,
                                     table1_so_far_md, table1_tally)
from spt.report.regimes import regime_table
from spt.evaluation.scoring import peer_score, score
import numpy as np

PAPER_OVERALL = f"SPT {OVERALL['SPT (paper)']:.2f}, GPPN {OVERALL['GPPN (paper)']:.2f}, VIN {OVERALL['VIN (paper)']:.2f} % overall"
WORDS = ("supported", "partly supported", "not supported", "inconclusive")


def _marked(caveat: str, runs) -> str:
    """The caveat, with the mark where some run behind the verdict has no checkpoint here."""
    missing = missing_checkpoints(runs)
    return f"{caveat}; {len(missing)} of {len(runs)} runs {NOT_RESCORABLE}" if missing else caveat


@dataclass(frozen=True)
class Verdict:
    claim: str
    test: str
    ours: str
    paper: str
    word: str
    caveat: str
    runs: tuple = ()  # the stored runs the verdict rests on
    learned: tuple = ()  # the planners above the obstacle-blind heuristic in the comparison
    comparisons: tuple = ()  # the differences it reads (``Comparison``), where it compares planners

    def __post_init__(self):
        if self.word not in WORDS:
            raise ValueError(f"verdict word {self.word!r} is not one of {WORDS}")


def decide(compared) -> str:
    """The verdict word from the comparisons that count: supported where SPT is ahead of every baseline (each
    interval above 0); partly supported where it is ahead of some; not supported where it is ahead of none and behind
    at least one; inconclusive where none counts or no interval leaves 0 (the seeds do not resolve a difference)."""
    counted = [c for c in compared if c.counts]
    ahead, behind = (sum(c.resolved == d for c in counted) for d in ("ahead", "behind"))
    if not counted or not (ahead or behind):
        return "inconclusive"
    if ahead == len(counted):
        return "supported"
    return "partly supported" if ahead else "not supported"


def _failed(report: dict, where: str = "") -> str:
    """"; 1 of VIN's 3 seeds did not learn …" where a learned planner has a seed that did not ("" if none)."""
    text = failed_seeds_md(report.get("runs"))
    return f"; {where + ': ' if where else ''}{text}" if text else ""


def learned_planners(report: dict) -> tuple:
    s = report.get("summary")
    return tuple(s.loc[s["learned?"] == "yes", "planner"]) if s is not None else ()


def _row(summary: pd.DataFrame, planner: str) -> dict:
    rows = summary[summary["planner"] == planner]
    return rows.iloc[0].to_dict() if len(rows) else {}


def _pm(row: dict, column: str) -> str:
    mean, half = row.get(column), row.get(f"{column} ±")
    if mean is None or pd.isna(mean):
        return "—"
    return f"{mean:.2f}" if half is None or pd.isna(half) else f"{mean:.2f} ± {half:.2f}"


def claim1_report(profile: str = "cpu") -> dict:
    """The report Claim 1's verdict reads: the protocol's once ``protocol_ready``, else the first matched sweep's."""
    p = protocol_report(profile)
    return p if protocol_ready(p) else matched_report("nav", 15, profile)


def protocol_progress_md(protocol: dict) -> str:
    """How far the protocol that will replace the first round has come ("tuned, converged runs under way" until it
    has a run)."""
    if not protocol.get("available"):
        return "tuned, converged runs under way"
    return (f"the protocol ({protocol['budget']:g} CPU-minutes a run, tuned baselines) has {len(protocol['runs'])} of "
            f"its chosen arms' {len(protocol['planners']) * protocol['seeds_planned']} runs stored")


def claim1_table1(reports: list[dict]) -> Verdict:
    """Claim 1 across Table 1 under the protocol (``spt.report.protocol.protocol_table1_reports``, every setting
    holding its seeds): every setting's hard-cell differences, SPT minus each baseline, decided together."""
    compared = [c for r in reports for c in report_comparisons(r)]
    settings = len(reports)
    ours = overall_md(reports) + "hard cells, SPT minus each baseline: " + table1_tally(reports)
    runs = tuple(run for r in reports for run in r["runs"]["run"])
    counted = sum(c.counts for c in compared)
    paper = PAPER_OVERALL
    learned = tuple(dict.fromkeys(p for r in reports for p in learned_planners(r)))
    return Verdict("1. SPT plans more accurately than VIN and GPPN",
                   f"{reports[0]['budget']:g} CPU-minutes of one core a run (more for fine-tunes), tuned baselines, "
                   f"3 seeds, {settings} settings", ours, paper, decide(compared),
                   _marked(f"{counted} of {len(compared)} comparisons count (both planners learned); per CPU-minute "
                           "of one core"
                           + by_planner_md(reports, lambda r: [p for p in r["summary"]["planner"]
                                                               if p not in learned_planners(r)], "not learned")
                           + by_planner_md(reports, lambda r: rising_planners(r.get("curves")),
                                           "still rising at the end of the budget")
                           + "".join(_failed(r, r.get("setting", "")) for r in reports), runs), runs, learned,
                   tuple(compared))


def table1_md(reports: list[dict]) -> str:
    """Claim 1 across Table 1 under the protocol, for prose: its word and numbers once every setting holds its seeds;
    while the sweep is under way the provisional Overall margins and tally ("" before SPT and a baseline each hold a
    whole chain)."""
    if reports and all(r.get("available") and r.get("complete") for r in reports):
        v = claim1_table1(reports)
        return f"Across Table 1 under the protocol, Claim 1 reads *{v.word}*: {v.ours}."
    margins = overall_md(reports)
    if not margins:
        return ""
    stored, planned, started = table1_progress(reports)
    return (f"Across Table 1 so far ({stored} of {planned} runs stored, provisional): {margins}hard cells, SPT minus "
            f"each baseline: {table1_tally(started, 'settings with runs')}.")


def claim1(profile: str = "cpu", report=None, protocol=None, table1=None) -> Verdict:
    """SPT against VIN and GPPN (a hard-cell difference counts only where both planners learned): across Table 1
    under the protocol once every setting holds its seeds (``claim1_table1``); else at navigation M=15 under the
    protocol (tuned baselines, 40 CPU-minutes from scratch, 3 seeds) once its sweep has finished; else at the first
    matched compute. ``report``, ``protocol`` and ``table1`` force those reports."""
    explicit = report is not None or protocol is not None
    table1 = table1 if table1 is not None else ([] if explicit else protocol_table1_reports(profile))
    if table1 and all(r.get("available") and r.get("complete") for r in table1):
        return claim1_table1(table1)
    p = protocol if protocol is not None else (protocol_report(profile) if report is None else {})
    if protocol_ready(p):
        r, arms = p, {"VIN": p["choice"].get("vin"), "GPPN": p["choice"].get("gppn")}
        test = f"{p['budget']:g} CPU-minutes of one core from scratch, tuned baselines, 3 seeds (nav M=15)"
        scope = "navigation M=15 only; per CPU-minute of one core, the baselines' arms chosen on validation" + \
            still_rising_md(p.get("curves")) + table1_so_far_md(table1)
    else:
        r, arms = report or matched_report("nav", 15, profile), {"VIN": "VIN", "GPPN": "GPPN"}
        test = "same CPU-minutes, same maps, 3 seeds (nav M=15)"
        scope = "per CPU-minute on two cores, not at convergence"
    paper = PAPER_OVERALL
    if not r.get("available"):
        return Verdict("1. SPT plans more accurately than VIN and GPPN", test, "not run at this profile", paper,
                       "inconclusive", "the matched-compute runs are not in the store")
    s = r["summary"]
    spt, vin, gppn = _row(s, "SPT"), _row(s, arms["VIN"]), _row(s, arms["GPPN"])
    ours = (f"hard cells: SPT {_pm(spt, 'hard-cell %')}, VIN {_pm(vin, 'hard-cell %')}, GPPN "
            f"{_pm(gppn, 'hard-cell %')} % ({r['budget']:g} CPU-min)")
    runs = tuple(r["runs"]["run"])
    unlearned = [p for p, row in (("VIN", vin), ("GPPN", gppn)) if row.get("learned?") != "yes"]
    if unlearned or spt.get("learned?") != "yes":
        who = " and ".join(unlearned) if unlearned else "SPT"
        return Verdict("1. SPT plans more accurately than VIN and GPPN", test, ours, paper, "inconclusive",
                       _marked(f"{who} not learned at this budget (at or below the obstacle-blind heuristic); "
                               + protocol_progress_md(p), runs), runs, learned_planners(r), report_comparisons(r))
    compared = report_comparisons(r)
    return Verdict("1. SPT plans more accurately than VIN and GPPN", test, ours, paper, decide(compared),
                   _marked(standing_md(compared) + scope + _failed(r), runs), runs, learned_planners(r), compared)


def standing_md(compared) -> str:
    """"SPT ahead of X, behind Y, level with Z on hard cells; " from the comparisons that count ("" if none)."""
    counted = [c for c in compared if c.counts]
    if not counted:
        return ""
    where = {"ahead": "ahead of", "behind": "behind", "tied": "level with"}
    return "SPT " + ", ".join(f"{where[c.resolved]} {c.other}" for c in counted) + " on hard cells; "


def claim2(profile: str = "cpu", report=None) -> Verdict:
    """SPT on GPPN-style mazes (long detours) against the baselines at matched compute: decided on hard cells like
    Claim 1 where every planner learned, else inconclusive; the caveat says where SPT's hard-cell accuracy is at or
    below a random valid action's on the same maps."""
    r = report or longest_available(budget_reports("maze", 15, profile))
    test = "mazes M=15, matched compute, 3 seeds"
    if r.get("available"):
        arms = "tuned baselines" if r.get("name", "").startswith("protocol") else "matched compute"
        test = f"mazes M=15, {r['budget']:g} CPU-minutes of one core a run from scratch, {arms}, " \
               f"{r.get('seeds_planned', 3)} seeds"
    paper = "stays accurate"
    if not r.get("available"):
        return Verdict("2. SPT stays accurate on harder obstacles", test, "not run at this profile", paper,
                       "inconclusive", "the maze runs are not in the store")
    s = r["summary"]
    spt = _row(s, "SPT")
    others = [p for p in s["planner"] if p != "SPT" and _row(s, p).get("learned?") != "yes"]
    ours = f"SPT %Opt {_pm(spt, '%Opt')}, hard cells {_pm(spt, 'hard-cell %')} % ({r['budget']:g} CPU-min)"
    runs = tuple(r["runs"]["run"])
    chance = score("random", "maze", 15, profile)["metrics"]["hard_action_accuracy"]
    below_chance = (f"SPT's hard cells ({spt['hard-cell %']:.2f} %) are at or below a random valid action's "
                    f"({chance:.2f} %); " if spt.get("hard-cell %", 100.0) <= chance else "")
    if spt.get("learned?") != "yes" or others:
        who = " and ".join(others) if spt.get("learned?") == "yes" else "SPT"
        return Verdict("2. SPT stays accurate on harder obstacles", test, ours, paper, "inconclusive",
                       _marked(below_chance + f"{who} not learned at this budget: no comparison; longer, tuned runs "
                               "under way", runs), runs, learned_planners(r), report_comparisons(r))
    compared = report_comparisons(r)
    return Verdict("2. SPT stays accurate on harder obstacles", test, ours, paper, decide(compared),
                   _marked(below_chance + standing_md(compared) + "per CPU-minute of one core on mazes"
                           + still_rising_md(r.get("curves")) + _failed(r), runs), runs, learned_planners(r), compared)


def claim3(profile: str = "cpu") -> Verdict:
    """The planning-loss mapper against classical mapping with exact planning on the same views: under every handicap
    of the regime sweep where it has trained (``spt.report.regimes``), else the mapping chapter's first sweep."""
    table = regime_table(profile)
    planning = table[(table["mapper"] == "planning loss") & (table["verdict"] != "not trained yet")]
    if len(planning):
        return _claim3_regimes(planning, table)
    return _claim3_first_sweep(profile)


def _claim3_regimes(planning: pd.DataFrame, table: pd.DataFrame) -> Verdict:
    test = "mapper through the profile's SPT vs classical mapping on the same views, per handicap, 3 seeds"
    words = list(planning["verdict"])
    ahead, behind = words.count("supported"), words.count("not supported")
    word = ("inconclusive" if not (ahead or behind) else "supported" if ahead == len(words) else
            "not supported" if not ahead else "partly supported")
    where = lambda w: "; ".join(planning["point"][planning["verdict"] == w]) or "none"
    base = planning[planning["handicap"] == "none"]
    lead = "".join(f"no handicap: hard cells {mean_pm(b['hard-cell %'], b['hard-cell % ±'])} % ({b['seeds run']} of "
                   f"{b['seeds planned']} seeds), classical {b['classical hard-cell %']:.2f} %; "
                   for _, b in base.head(1).iterrows())
    unlearned = int(sum(not v for v in planning["learned"]))
    ours = (lead + f"above classical in {ahead} of {len(words)} handicaps ({where('supported')}), below in {behind}, "
            f"not learned in {unlearned}")
    own = table[table["mapper"] == "planning loss"]
    untrained = int((own["verdict"] == "not trained yet").sum())
    upper = table[table["mapper"] != "planning loss"]
    upper_missing = int((upper["verdict"] == "not trained yet").sum())
    empty = int((planning["obstacle IoU %"] < 1.0).sum())
    not_learned = listed(planning["point"][[not v for v in planning["learned"]]])
    caveat = (f"the planning-loss mapper has not learned for {not_learned} (at or below the obstacle-blind heuristic "
              "on action accuracy)" + (f", drawing an empty map (obstacle IoU under 1 %) in {empty}" if empty else "")
              + "; " if unlearned else "")
    partial = int((own["seeds run"] < own["seeds planned"]).sum())
    plain = "none" in set(planning["point"][planning["verdict"] == "not supported"])
    caveat += (f"below classical in {behind} of {len(words)}" + (", with no handicap among them" if plain else "")
               + "; " if behind else "") + (
        f"{partial} of {len(own)} handicaps with fewer seeds than planned" + (f", {untrained} not trained yet"
                                                                             if untrained else "") + "; "
        if partial else "")
    caveat += (f"the map-supervised upper bound not trained yet at this budget in {upper_missing} of {len(upper)}"
               if upper_missing else "")
    caveat = caveat.rstrip("; ")
    return Verdict("3. A mapper trains through the frozen SPT", test, ours, "it can", word, caveat)


def _claim3_first_sweep(profile: str) -> Verdict:
    """The planning-loss mapper against classical mapping with exact planning on the same views."""
    rows = baselines(profile)["rows"]
    test = "mapper through the frozen SPT vs classical mapping, 3 seeds"
    paper = "it can"
    runs = _kind_runs(profile, RunStore(), mapper_loss="planning")
    if not runs or "classical" not in rows:
        return Verdict("3. A mapper trains through the frozen SPT", test, "not run at this profile", paper,
                       "inconclusive", "no planning-loss mapper run is stored")
    hard = [r.metric("hard_action_accuracy") for r in runs]
    ceiling, classical = rows.get("ceiling") or {}, rows["classical"]
    ours = (f"hard cells {np.mean(hard):.2f} % (classical {classical['hard_action_accuracy']:.2f} %; planner on "
            f"true map {ceiling.get('hard_action_accuracy', float('nan')):.2f} %)")
    names = tuple(r.name for r in runs) + tuple(dict.fromkeys(r.config.planner_run for r in runs))
    if ceiling and ceiling["hard_action_accuracy"] < classical["hard_action_accuracy"]:
        return Verdict("3. A mapper trains through the frozen SPT", test, ours, paper, "inconclusive",
                       _marked("the frozen planner is below classical even on the true map: the test cannot come out "
                               "for the mapper; re-run through the profile's SPT under way", names),
                       names)
    word = "supported" if np.mean(hard) > classical["hard_action_accuracy"] else "not supported"
    return Verdict("3. A mapper trains through the frozen SPT", test, ours, paper, word,
                   _marked("noise-free depth and exact poses: classical mapping's best case", names), names)


def reproduction(profile: str = "cpu") -> Verdict:
    """The reproduction's 84 % as evidence against the paper: what its own metric gives a perfect planner."""
    oracle = score("oracle", "nav", 15, profile)["metrics"]
    peer = (peer_score("nav", 15, profile) or {}).get("metrics")
    ours = (f"its metric gives a perfect planner {oracle['repro_accuracy']:.2f} %"
            + (f"; its checkpoint: {peer['action_accuracy']:.2f} % action, {peer['hard_action_accuracy']:.2f} % "
               "hard cells" if peer else ""))
    return Verdict("The reproduction's 84 % is SPT's accuracy", "its metric and checkpoint re-scored (nav M=15)", ours,
                   f"{TABLE1['SPT (reproduction)'][0]:.2f} % (paper {TABLE1['SPT (paper)'][0]:.2f} %)",
                   "not supported", "its metric skips the last row and column and the goal's 0")


def peer_finding_md(peer: dict | None, paper_accuracy: float) -> str:
    """The summary's sentence on the reproduction's released checkpoint re-scored (``peer``: its metrics), or what
    stands in for it where neither a stored score nor the checkpoint is present."""
    if not peer:
        return ("Its released checkpoint is not re-scored at this profile (neither a stored score nor the checkpoint "
                "is present).")
    return (f"Re-scored on our test set, its checkpoint's action accuracy is {peer['action_accuracy']:.2f} % (the "
            f"paper reports {paper_accuracy:.2f} %; the reproduction's function gives the same model "
            f"{peer['repro_accuracy']:.2f} %), but on the cells that need planning around obstacles it reaches "
            f"{peer['hard_action_accuracy']:.2f} %.")


def claims(profile: str = "cpu") -> list[Verdict]:
    return [claim1(profile), claim2(profile), claim3(profile), reproduction(profile)]


def claims_frame(verdicts) -> pd.DataFrame:
    """The one rendering of verdicts: a table a reader takes in at a glance."""
    return pd.DataFrame([{"claim": v.claim, "how we tested it": v.test, "our number": v.ours,
                          "paper": v.paper, "verdict": v.word, "main caveat": v.caveat} for v in verdicts])


def readme_rows(verdicts) -> list[str]:
    """The README's table of findings, one Markdown row per verdict (a test holds the README to these)."""
    return [f"| {v.claim} | **{v.word}** | {v.ours} |" for v in verdicts]


if __name__ == "__main__":  # python -m spt.report.verdicts: the rows to paste into the README
    print("| claim | verdict | our number |\n|---|---|---|")
    print("\n".join(readme_rows(claims("cpu"))))
