"""Validation curves against CPU-minutes, the protocol's figures: one setting's planners on every metric, the
summary's headline, and every Table 1 setting's stage side by side (matplotlib; every function returns the figure)."""
from __future__ import annotations

import math

import matplotlib.pyplot as plt

from spt.report.figures import PLANNER_COLOURS, finish_figure, zoom_to_data
from spt.report.matched import METRICS, curve_bands


def plot_matched_curves(curves, bars: dict | None = None, title: str = ""):
    """Validation accuracy against CPU-minutes at matched compute: per planner the mean over seeds and its 95 %
    t-band; ``bars`` maps a metric to the Euclidean heuristic's score, drawn as a dashed line. Sized so that its text
    is about 10 px at the book's page width."""
    with plt.rc_context({"font.size": 12, "legend.fontsize": 10}):
        return _matched_curves(curves, bars, title)


def _matched_curves(curves, bars, title):
    fig, axes = plt.subplots(1, len(METRICS), figsize=(4.4 * len(METRICS), 4.0))
    for ax, (m, label) in zip(axes, METRICS.items()):
        for planner in dict.fromkeys(curves["planner"]):
            b = curve_bands(curves[curves.planner == planner], m)
            colour = PLANNER_COLOURS.get(planner.split()[0])  # a tuned arm ("VIN q10") keeps its planner's colour
            ax.plot(b["cpu_minutes"], b["mean"], "-o", ms=3, color=colour,
                    label=f"{planner} ({int(b['seeds'].min())} seeds)")
            ax.fill_between(b["cpu_minutes"], b["lo"], b["hi"], color=colour, alpha=0.2, lw=0)
        if bars and m in bars and bars[m] > 0:  # on hard cells it scores 0 by construction: no line pins the axis there
            ax.axhline(bars[m], color="grey", ls="--", lw=1, label="Euclidean heuristic")
        ax.set_xlabel("CPU-minutes")
        ax.set_ylabel(f"validation {label}")
        ax.grid(alpha=0.3)
    axes[0].legend()
    if title:
        fig.suptitle(title)
    return finish_figure(fig)


def plot_headline(curves, title: str = ""):
    """The summary's figure: validation hard-cell accuracy against CPU-minutes for each planner at matched compute,
    the mean over seeds with its 95 % t-band; the y-axis follows the data; text large enough at page width."""
    fig, ax = plt.subplots(figsize=(7.5, 3.6))
    low, high = 100.0, 0.0
    for planner in dict.fromkeys(curves["planner"]):
        b = curve_bands(curves[curves.planner == planner], "hard_action_accuracy")
        colour = PLANNER_COLOURS.get(planner.split()[0])
        ax.plot(b["cpu_minutes"], b["mean"], "-o", ms=4, lw=2, color=colour,
                label=f"{planner} ({int(b['seeds'].min())} seeds)")
        ax.fill_between(b["cpu_minutes"], b["lo"], b["hi"], color=colour, alpha=0.2, lw=0)
        low, high = min(low, float(b["lo"].min())), max(high, float(b["hi"].max()))
    zoom_to_data(ax, [low, high], min_pad=2.0)
    ax.set_xlabel("CPU-minutes of one core", fontsize=12)
    ax.set_ylabel("validation hard-cell accuracy (%)", fontsize=12)
    ax.tick_params(labelsize=11)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=11, loc="best")
    if title:
        ax.set_title(title, fontsize=12)
    return finish_figure(fig)


def plot_stage_curves(reports: list[dict], metric: str = "hard_action_accuracy"):
    """One panel per setting with stored runs (``matched_report`` dicts): validation ``metric`` against the CPU-minutes
    of the setting's own stage (a fine-tuned setting's minutes count from the start of its fine-tuning), per planner
    the mean over seeds and its 95 % t-band; the y-axes follow the data."""
    shown = [r for r in reports if r.get("available")]
    if not shown:
        return None
    cols = min(3, len(shown))
    rows = math.ceil(len(shown) / cols)
    with plt.rc_context({"font.size": 11, "legend.fontsize": 9}):
        fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.5 * rows), squeeze=False)
        for ax, r in zip(axes.flat, shown):
            low, high = 100.0, 0.0
            curves = r["curves"].assign(cpu_minutes=r["curves"]["stage_minutes"])
            for planner in dict.fromkeys(curves["planner"]):
                b = curve_bands(curves[curves.planner == planner], metric)
                colour = PLANNER_COLOURS.get(planner.split()[0])
                ax.plot(b["cpu_minutes"], b["mean"], "-o", ms=3, color=colour,
                        label=f"{planner} ({int(b['seeds'].min())} of {r['seeds_planned']} seeds)")
                ax.fill_between(b["cpu_minutes"], b["lo"], b["hi"], color=colour, alpha=0.2, lw=0)
                low, high = min(low, float(b["lo"].min())), max(high, float(b["hi"].max()))
            zoom_to_data(ax, [low, high], min_pad=2.0)
            ax.set_title(r["setting"])
            ax.set_xlabel("CPU-minutes of its stage")
            ax.set_ylabel(f"validation {METRICS[metric]}")
            ax.grid(alpha=0.3)
            ax.legend(loc="lower right")
        for ax in list(axes.flat)[len(shown):]:
            ax.set_visible(False)
    return finish_figure(fig)
