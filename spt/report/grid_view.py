"""How an ablation grid reads in the ablations chapter: its figure, whether it learned, what each axis changes, the
12-layer question and the obstacle transfer, in that order; while none of its runs is stored, only how far it is."""
from __future__ import annotations

import pandas as pd
from IPython.display import Markdown, display

from spt.report.ablations import (ablation_table, axis_differences, axis_findings, bars, grid_learned_md,
                                  paper_recipe_points, shown_axis_differences, total_cpu_hours, twelve_layer_verdict)
from spt.report.figures import plot_ablation_axes
from spt.report.glue import rescorable_note, show
from spt.report.strata import obstacle_transfer

TWELVE_LAYERS = ("**The 12-layer question.** The 12-layer point trains under our recipe (pre-norm, AdamW) and under "
                 "the paper's (post-norm, SGD at learning rate 1.0), with 5 layers under the paper's recipe as the "
                 "control (the depth or the recipe?):")
TRANSFER = ("**Claim 2 (a): trained on few obstacles, tested on more.** The grid's runs trained on at most 5, 10 and "
            "15 obstacles, each scored on the test splits of all three (same generator, same size; a point's seeds "
            "as mean ± 95 % t-interval):")


def grid_status_md(points: pd.DataFrame, name: str) -> str:
    """How many of the grid's runs are stored and what they cost, and how the rest trains."""
    done = int(points["action_accuracy"].notna().sum())
    text = f"{done} of {len(points)} runs of `sweeps/{name}.yaml` are stored"
    text += f" ({total_cpu_hours(points):.2f} CPU-hours of one core)." if done else "."
    if done < len(points):
        text += " The rest resume with `make protocol` (or `spt sweep --workers 2 sweeps/" + name + ".yaml`)."
    return text


def show_grid(points: pd.DataFrame, name: str, profile: str = "cpu") -> None:
    """The grid ``points`` (``ablation_points(name)``): its status, then, once a run is stored, the axes figure, the
    learned check, the per-axis findings (Holm-corrected), the 12-layer question and the obstacle transfer."""
    display(Markdown(grid_status_md(points, name)))
    if not points["action_accuracy"].notna().any():
        return
    note = rescorable_note(points["run"][points["status"] == "complete"])
    if note:
        display(Markdown(note))
    show(plot_ablation_axes(points, heuristic=lambda k: bars(k, profile)["heuristic"]))
    display(Markdown("**Did the grid learn?** " + grid_learned_md(points)),
            Markdown("**What an axis changes.** " + axis_findings(points)),
            Markdown(TWELVE_LAYERS), paper_recipe_points(points), Markdown(twelve_layer_verdict(points, profile)),
            Markdown(TRANSFER), obstacle_transfer(points, profile=profile))


def show_every_point(points: pd.DataFrame) -> None:
    """The lab notebook's view of a grid: every point (``ablation_table``), then every test against the default
    once two seeds of a point and of the default are stored."""
    display(ablation_table(points))
    tests = axis_differences(points)
    if len(tests):
        display(shown_axis_differences(tests))

