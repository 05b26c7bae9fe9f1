"""The book's figures: what each draws, and that its text stays readable at page width."""
import pandas as pd
import pytest

from helpers import fine_tuned_curves


def test_the_matched_curves_and_table1_dots_draw():
    from spt.report.curve_figures import plot_matched_curves
    from spt.report.figures import plot_table1_dots
    curves = pd.DataFrame([dict(planner=p, seed=s, index=i, cpu_minutes=i + 1.0, action_accuracy=90 + i,
                                hard_action_accuracy=30 + i, pct_opt=80 + i)
                           for p in ("SPT", "VIN") for s in range(2) for i in range(3)])
    fig = plot_matched_curves(curves, bars={"action_accuracy": 91.5}, title="t")
    assert [ax.get_xlabel() for ax in fig.axes] == ["CPU-minutes"] * 3
    assert "SPT (2 seeds)" in [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    table = pd.DataFrame({"Nav M=15": [99.0, 95.0, 97.7, 51.0], "Overall": [99.0, 95.0, 97.7, 51.0]},
                         index=["SPT (ours, cpu)", "VIN (paper)", "Euclidean (obstacle-blind)",
                                "Chance: random valid action"])
    fig = plot_table1_dots(table)
    assert fig.axes[1].get_ylim() == (90.0, 100.0)


def test_the_ablation_and_strata_figures_draw_one_panel_per_axis_and_stratum():
    from spt.paper import REPRO_ABLATIONS
    from spt.report.figures import plot_ablation_axes, plot_strata
    points = pd.DataFrame([dict(label="default", axis=None, value=None, recipe="lean", action_accuracy=a,
                                hard_action_accuracy=h) for a, h in ((98.0, 50.0), (98.4, 55.0))]
                          + [dict(label="layers 8", axis="layers", value=8, recipe="lean", action_accuracy=98.6,
                                  hard_action_accuracy=60.0)])
    fig = plot_ablation_axes(points)
    # one row per axis (action left, hard cells right), each panel named by its axis; text that reads at page width
    named = [a.replace("_", " ") for a in REPRO_ABLATIONS]
    assert [ax.get_xlabel() for ax in fig.axes if ax.get_xlabel()][::2] == named
    assert sum(1 for ax in fig.axes if ax.get_ylabel() == "hard-cell %") == len(REPRO_ABLATIONS)
    assert fig.get_figwidth() <= 10  # 10-point text stays about 10 px when the page scales the figure to its width
    strata = pd.DataFrame([dict(stratum=s, bin=b, predictor=p, action_accuracy=90.0)
                           for s in ("obstacle regions", "detour ratio") for b in ("1", "2") for p in ("SPT", "VIN")])
    assert [ax.get_xlabel() for ax in plot_strata(strata).axes] == ["obstacle regions", "detour ratio"]


def test_a_figure_wider_than_the_page_is_scaled_to_it_keeping_its_proportions():
    import matplotlib.pyplot as plt
    from spt.report.figures import PAGE_INCHES, finish_figure
    fig = finish_figure(plt.subplots(1, 5, figsize=(20, 4))[0])
    assert tuple(fig.get_size_inches()) == pytest.approx((PAGE_INCHES, 4 * PAGE_INCHES / 20))
    assert tuple(finish_figure(plt.subplots(figsize=(6, 3))[0]).get_size_inches()) == pytest.approx((6, 3))


def test_the_stage_curves_draw_one_panel_per_setting_with_runs():
    from spt.report.curve_figures import plot_stage_curves
    curves = fine_tuned_curves()
    reports = [dict(available=True, setting=s, curves=curves, seeds_planned=3) for s in ("Nav M=30", "Nav M=50")]
    fig = plot_stage_curves([*reports, dict(available=False, setting="Manip M=36")])
    shown = [ax for ax in fig.axes if ax.get_visible()]
    assert [ax.get_title() for ax in shown] == ["Nav M=30", "Nav M=50"]
    assert shown[0].get_xlim()[1] < 40  # the stage's own minutes, not the chain's
    assert "SPT (2 of 3 seeds)" in [t.get_text() for t in shown[0].get_legend().get_texts()]
    assert plot_stage_curves([dict(available=False, setting="Nav M=50")]) is None
