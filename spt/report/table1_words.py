"""Claim 1 across Table 1 under the protocol, in words: the tally of settings SPT is ahead of or behind each baseline
in, the paper's Overall margins, and which planners were still rising when their budget ended."""
from __future__ import annotations

from spt.report.comparisons import report_comparisons
from spt.report.glue import listed
from spt.report.protocol import RISING_POINTS, last_gains, overall_margins


def rising_planners(curves) -> list[str]:
    """The planners whose validation hard-cell accuracy still rose in the last interval in most of their seeds
    (their budget did not reach a plateau)."""
    if curves is None or not len(curves):
        return []
    gains = {planner: last_gains(mine) for planner, mine in curves.groupby("planner", sort=False)}
    return [planner for planner, g in gains.items() if 2 * sum(x > RISING_POINTS for x in g) > len(g)]


def still_rising_md(curves) -> str:
    """"; X still rising at the end of the budget" (``rising_planners``), else ""."""
    rising = rising_planners(curves)
    return f"; {' and '.join(rising)} still rising at the end of the budget" if rising else ""


def by_planner_md(reports: list[dict], pick, words: str) -> str:
    """"; GPPN {words} at Nav M=15 and Nav M=50": the settings where ``pick(report)`` lists each planner."""
    where = {}
    for r in reports:
        for planner in pick(r):
            where.setdefault(planner, []).append(r["setting"])
    return "".join(f"; {planner} {words} at {listed(settings)}" for planner, settings in where.items())


def table1_tally(reports: list[dict], settings: str = "settings") -> str:
    """"ahead of VIN in a, behind in b of n settings; …": per baseline, the settings where SPT's hard-cell interval
    leaves 0 on either side, among the comparisons that count (a setting with one seed a side resolves none)."""
    counts = {}
    for c in (c for r in reports for c in report_comparisons(r)):
        ahead, behind = counts.get(c.other, (0, 0))
        side = c.resolved if c.counts else None
        counts[c.other] = (ahead + (side == "ahead"), behind + (side == "behind"))
    return "; ".join(f"ahead of {o} in {a}, behind in {b} of {len(reports)} {settings}" for o, (a, b) in counts.items())


def table1_progress(reports: list[dict]) -> tuple[int, int, list[dict]]:
    """Runs stored, runs planned, and the settings started (with SPT and a baseline stored) of Table 1's reports."""
    stored = sum(len(r["runs"]) for r in reports if r.get("available"))
    planned = sum(len(r.get("planners", ())) * r.get("seeds_planned", 0) for r in reports)
    return stored, planned, [r for r in reports if r.get("available") and len(r["summary"]) > 1]


def table1_so_far_md(reports: list[dict]) -> str:
    """"; Table 1 under the protocol so far (k of n runs, provisional): …" while the sweep is under way ("" before its
    first setting has SPT and a baseline, or once every setting holds its seeds)."""
    stored, planned, started = table1_progress(reports)
    if not started or all(r.get("complete") for r in reports):
        return ""
    single = sum(r["summary"]["seeds"].min() < 2 for r in started if "seeds" in r["summary"])
    return (f"; Table 1 under the protocol so far ({stored} of {planned} runs, provisional), hard cells: "
            + table1_tally(started, "settings with runs")
            + (f" ({single} of them with one seed a side, which resolves neither way)" if single else ""))


def overall_md(reports: list[dict]) -> str:
    """"Overall action margins (the paper's "7-19 points"): SPT − GPPN +6.88 (-10.25 to +24.01; paper +7.10), …; "
    from ``protocol.overall_margins`` ("" until SPT and a baseline each hold a whole chain)."""
    margins = overall_margins(reports)
    if not len(margins):
        return ""
    parts = [f"{m['comparison']} {m['ours']:+.2f} ({m['95 % interval']}; paper {m['paper']:+.2f})"
             for _, m in margins.iterrows()]
    return "Overall action margins (the paper's \"7–19 points\"): " + ", ".join(parts) + "; "
