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
