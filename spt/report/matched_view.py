"""How a matched-compute report reads in a chapter: its tables formatted for reading, and the whole report shown
in the order every chapter uses (heading, per-planner summary, differences, notes, validation curves)."""
from __future__ import annotations

import pandas as pd
from IPython.display import Markdown, display

from spt.report.curve_figures import plot_matched_curves, plot_stage_curves
from spt.report.glue import mean_pm, rescorable_note, show
from spt.report.matched import METRICS
from spt.report.protocol import (maps_seen_md, maps_seen_table, overall_margins, per_cpu_minute, protocol_table1,
                                 sitting_spread, sitting_spread_md, stage_per_cpu_minute)


def shown(summary: pd.DataFrame) -> pd.DataFrame:
    """The per-planner summary for reading: "mean ± half-width" cells, no index."""
    out = summary[["planner", "seeds", "CPU-minutes", "maps seen"]].copy()
    out["CPU-minutes"] = out["CPU-minutes"].round(2)
    for label in METRICS.values():
        out[label] = [mean_pm(m, h) for m, h in zip(summary[label], summary[f"{label} ±"])]
    out["learned?"] = summary["learned?"]
    return out


def shown_differences(diffs: pd.DataFrame) -> pd.DataFrame:
    """The differences for reading: the mean difference and its interval per metric, and whether it counts."""
    cols = ["comparison"]
    for label in METRICS.values():
        cols += [label, f"{label} 95 % interval"]
    if not len(diffs):
        return pd.DataFrame(columns=cols + ["counts?"])
    out = diffs[cols + ["counts?"]].copy()
    for label in METRICS.values():
        out[label] = out[label].map(lambda v: f"{v:+.2f}")
    return out


def show_report(r: dict, heading: str, title: str, notes=()) -> None:
    """Display report ``r`` (``matched_report`` / ``budget_reports``): ``heading`` (a Markdown template filled from
    the report, e.g. ``"{budget:g} CPU-minutes"``; the count of stored runs is added while its sweep is unfinished),
    the per-planner summary, the differences SPT minus each baseline, ``notes`` (templates like the heading, or
    tables) and the curves titled ``title`` (a template too); only its verdict when nothing is stored."""
    if not r["available"]:
        display(Markdown(r["verdict"]))
        return
    unfinished = "" if r["complete"] else f" (sweep not finished: {len(r['runs'])} runs stored)"
    display(Markdown(heading.format_map(r) + unfinished), shown(r["summary"]))
    note = rescorable_note(r["runs"]["run"])
    if note:
        display(Markdown(note))
    if len(r["differences"]):
        display(Markdown("Differences, SPT minus each baseline:"), shown_differences(r["differences"]))
    for note in notes:
        display(Markdown(note.format_map(r)) if isinstance(note, str) else note)
    show(plot_matched_curves(r["curves"], r["bars"], title=title.format_map(r)))


PER_CPU_MINUTE_NOTE = ("Per CPU-minute, from the same runs: validation hard-cell accuracy of the checkpoint each run "
                       "would have chosen had its budget ended earlier, over seeds, and whether it was still rising at "
                       "the end (a planner still rising did not reach its plateau in the budget):")


def show_protocol(protocol: dict) -> None:
    """Claim 1's protocol at its setting (``protocol.protocol_report``): the report, then the per-CPU-minute
    statement from the same runs and how alike their cores were; nothing while no run is stored (its verdict says
    so where the chapter states it)."""
    if protocol["available"]:
        show_report(protocol, "{budget:g} CPU-minutes per run; Euclidean heuristic {bar:.2f} % action accuracy on "
                    "test, {val_bar:.2f} % on the validation maps", "{setting}, protocol",
                    notes=[PER_CPU_MINUTE_NOTE, per_cpu_minute(protocol["curves"]), "{machine}"])


OVERALL_NOTE = ("The paper's \"7–19 points\" checked as it was meant: SPT's margin over each baseline on the "
                "Overall (each seed's mean over the five settings) of test action accuracy, beside the paper's.")
OVERALL_PROVISIONAL = (" *Provisional*: only the seeds whose chain holds every setting count (\"seeds\", SPT's and "
                       "the baseline's); with one seed a side there is no interval.")
DIFFERENCES_NOTE = ("The differences the verdicts read, SPT minus each baseline at every setting (Welch's 95 % "
                    "interval over seeds; \"one seed\" where a side has one, which decides nothing; \"counts?\": both "
                    "planners learned):")
SITTING_NOTE = ("Sitting to sitting: a budgeted run's maps, and so its accuracy, depend on the core of the sitting "
                "that trained it (the first round trained configurations twice; the lab notebook, \"What made it "
                "fast\" and \"Across map sizes\", says how far they moved). Each cell's seeds, by the sittings they "
                "were trained in (a sitting starts its sweep from a new commit, which each run records), and their "
                "test hard-cell accuracy: ")
STAGE_NOTE = ("Per CPU-minute at every setting, from the same runs: validation hard-cell accuracy of the checkpoint "
              "each run would have chosen had its budget ended earlier, over seeds, with the minutes counted within "
              "the setting's own stage (a fine-tuned setting's from the start of its fine-tuning, "
              "so \"full budget\" is the end of those), and the seeds still rising when their budget ended:")


def sitting_cell(r) -> str:
    """A cell of the sitting table: its seeds, their sittings and their hard-cell range."""
    values = f"{r['lowest']:.2f}–{r['highest']:.2f} %" if r["seeds"] > 1 else f"{r['lowest']:.2f} %"
    return f"{r['seeds']} seed{'s' * (r['seeds'] != 1)}, {r['sittings']} sitting{'s' * (r['sittings'] != 1)}: {values}"


def by_setting(table: pd.DataFrame, cell) -> pd.DataFrame:
    """A long setting-by-planner table for reading: a row per setting, a column per planner, ``cell(row)`` in each."""
    wide = table.assign(cell=[cell(r) for _, r in table.iterrows()])
    return wide.pivot(index="setting", columns="planner", values="cell").reindex(
        index=list(dict.fromkeys(table["setting"])), columns=list(dict.fromkeys(table["planner"]))).reset_index()


def show_protocol_table1(reports: list[dict], shown_above: str | None = None) -> None:
    """Table 1 under the protocol (``protocol.protocol_table1_reports``): hard-cell, %Opt and action tables, the
    Overall margins once every setting holds its seeds, and each setting's core speeds (except ``shown_above``'s)."""
    for metric in ("hard-cell %", "%Opt", "action %"):
        display(Markdown(f"**{metric}** on each setting's test split"), protocol_table1(reports, metric))
    diffs = [shown_differences(r["differences"]).assign(setting=r["setting"])
             for r in reports if r.get("available") and len(r.get("differences", ()))]
    if diffs:
        table = pd.concat(diffs, ignore_index=True)
        display(Markdown(DIFFERENCES_NOTE), table[["setting", *[c for c in table.columns if c != "setting"]]])
    maps = maps_seen_table(reports)
    if len(maps):
        display(Markdown(maps_seen_md(maps)),
                by_setting(maps, lambda r: f"{r['maps seen']:,} ({r['passes over the training maps']:.2g} passes)"))
    sittings = sitting_spread(reports)
    if len(sittings):
        display(Markdown(SITTING_NOTE + sitting_spread_md(sittings)),
                by_setting(sittings, sitting_cell))
    margins = overall_margins(reports)
    if not len(margins):
        display(Markdown("The Overall margins wait for a whole chain of every planner (one seed at every setting)."))
    else:
        final = all(r.get("complete") for r in reports)
        display(Markdown(OVERALL_NOTE + ("" if final else OVERALL_PROVISIONAL)), margins)
    stages = stage_per_cpu_minute(reports)
    if len(stages):
        display(Markdown(STAGE_NOTE), stages)
        show(plot_stage_curves(reports))
    for r in (r for r in reports if r["available"] and r["setting"] != shown_above):
        display(Markdown(f"*{r['setting']}:* {r['machine']}"))  # the runs span sittings: how alike their cores were
