"""The ablation grid's differences: every point against the default, Holm-corrected over the whole grid."""
import pandas as pd

from spt.report.ablations import axis_differences, axis_findings


def _points(effects: dict, seeds=3, spread=0.1):
    """Grid rows under the profile's recipe: the default plus one point per axis value, shifted by ``effects``."""
    from spt.recipes import make_config
    recipe = make_config("nav", 15, "cpu").recipe
    rows = []
    for (label, axis, value), shift in {("default", None, None): 0.0, **effects}.items():
        for s in range(seeds):
            noise = spread * (s - 1)
            rows.append(dict(label=label, axis=axis, value=value, seed=s, recipe=recipe,
                             action_accuracy=97.0 + shift + noise, hard_action_accuracy=80.0 + 10 * shift + noise))
    return pd.DataFrame(rows)


def test_a_clear_effect_survives_holm_and_a_marginal_one_does_not():
    points = _points({("layers 12", "layers", 12): 1.0, ("layers 8", "layers", 8): 0.25,
                      ("heads 16", "heads", 16): 0.0})
    table = axis_differences(points).set_index(["point", "metric"])
    assert len(table) == 6 and (table["Holm p"] >= table["p"]).all()
    assert table.loc[("layers 12", "action"), "changes?"] == "yes"
    assert table.loc[("heads 16", "action"), "changes?"] == "no"
    # layers 8 alone would pass at 5 %; against six tests it does not
    assert table.loc[("layers 8", "action"), "p"] < 0.05 < table.loc[("layers 8", "action"), "Holm p"]
    text = axis_findings(points)
    assert "layers 12 raises action accuracy by 1.00 points" in text and "6 tests" in text


def test_a_point_with_one_seed_is_untested():
    points = pd.concat([_points({}), _points({("d_model 32", "d_model", 32): -2.0}, seeds=1).query("label != 'default'")])
    table = axis_differences(points)
    assert set(table["changes?"]) == {"untested (fewer than two seeds)"} and table["Holm p"].isna().all()
    assert "d_model 32, 128: fewer than two seeds stored, undecided" in axis_findings(points)


def test_the_shown_differences_read_as_signed_numbers_and_one_interval():
    from spt.report.ablations import shown_axis_differences
    points = _points({("layers 12", "layers", 12): 1.0})
    shown = shown_axis_differences(axis_differences(points)).set_index("metric")
    assert shown.loc["action", "difference"] == "+1.00" and " to " in shown.loc["action", "95 % interval"]
    assert len(shown.loc["action", "Holm p"]) == 5  # "0.000"-style, three places


def test_a_point_off_the_axes_gets_a_sentence_of_its_own():
    points = _points({("heads 16", "heads", 16): 0.0, ("the reproduction's combined best", None, None): 2.0})
    text = axis_findings(points)
    assert "The reproduction's combined best against the default: action +2.00 points" in text
    assert "significant" in text.split("combined best")[1]  # +2 points over seeds 0.1 apart survives Holm


def test_an_axis_shows_the_values_the_grid_trains_beyond_the_reproductions():
    from spt.report.ablations import ablation_table, axis_values
    from spt.recipes import make_config
    points = _points({("heads 1", "heads", 1): 0.5, ("heads 4", "heads", 4): 0.0,
                      ("the reproduction's combined best", None, None): 1.0})
    default_heads = make_config("nav", 15, "cpu").heads
    assert axis_values(points, "heads") == sorted({1, 4, 8, 16, default_heads})
    table = ablation_table(points.assign(pct_opt=90.0, max_obstacles=5, val_loss=1.0, minutes=1.0, parameters=1))
    one = table[(table.axis == "heads") & (table.value == 1)].iloc[0]
    assert one["seeds"] == "3 of 3" and one["theirs %"] != one["theirs %"]  # the reproduction did not run 1 head
    best = table[table.value == "the reproduction's combined best"].iloc[0]  # off the axes: a row of its own
    assert best["axis"] == "several" and best["action %"].startswith("98.00 ± ")


def test_a_grid_with_no_run_stored_says_how_far_it_is():
    from spt.report.grid_view import grid_status_md
    from spt.report.ablations import ablation_points
    points = ablation_points("ablations_protocol").assign(action_accuracy=float("nan"))
    assert grid_status_md(points, "ablations_protocol") == (
        f"0 of {len(points)} runs of `sweeps/ablations_protocol.yaml` are stored. The rest resume with `make protocol` "
        "(or `spt sweep --workers 2 sweeps/ablations_protocol.yaml`).")


def test_a_paper_recipe_point_with_accumulated_batches_says_its_effective_batch():
    from spt.report.ablations import ablation_points, paper_recipe_points
    table = paper_recipe_points(ablation_points("ablations_protocol"))
    assert set(table["point"]) == {"12 layers, paper recipe, effective batch 200",
                                   "5 layers, paper recipe, effective batch 200"}
