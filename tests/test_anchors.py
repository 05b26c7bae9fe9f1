"""The baselines against their authors' anchors: the trend that says when a short run would get there, and the
sentences the models chapter reads."""
import math

import pandas as pd

from spt.report.anchors import anchor_rows, anchors_md, minutes_to_goal


def curve(points):
    return pd.DataFrame(points, columns=["CPU-minutes", "val %Opt"])


def test_the_trend_is_log_linear_in_cpu_minutes_and_says_nothing_when_it_cannot():
    # %Opt = 10 + 20 ln t: 90 is reached at t = e^4
    rising = curve([(t, 10 + 20 * math.log(t)) for t in (5, 10, 20, 40)])
    assert math.isclose(minutes_to_goal(rising, 90.0), math.exp(4), rel_tol=1e-6)
    assert math.isnan(minutes_to_goal(curve([(5, 50), (10, 49), (20, 48), (40, 47)]), 90.0))  # falling
    assert math.isnan(minutes_to_goal(curve([(5, 50), (10, 60)]), 90.0))  # two validations: no trend
    assert minutes_to_goal(curve([(5, 80), (10, 91), (20, 95)]), 90.0) == 10  # reached: when it was


def row(**over):
    base = {"point": "GPPN authors", "planner": "GPPN", "status": "complete", "CPU-minutes": 60.2, "budget": 60,
            "maps seen": 21_000, "validations": 8, "val %Opt": 60.0, "test %Opt": 58.5, "goal %Opt": 97.0,
            "authors %Opt": 99.7, "reached": False, "trend reaches goal at": 5000.0}
    return {**base, **over}


def test_each_anchor_point_reads_as_a_sentence_with_its_goal_and_the_trend_where_it_falls_short():
    text = anchors_md(pd.DataFrame([row(), row(point="VIN authors", status="not run"), row(point="VIN 2", status="not run"),
                                    row(point="GPPN fb1", status="running", **{"test %Opt": math.nan}, reached=None,
                                        validations=2, **{"trend reaches goal at": math.nan})]))
    first, third, second = text.splitlines()  # a list item per point, the untrained ones last
    assert all(line.startswith("- **") and line.endswith(".") for line in (first, second, third))
    assert second.startswith("- **VIN authors and VIN 2**: not trained yet (") and third.startswith("- **GPPN fb1**")
    assert "GPPN authors**: test %Opt 58.50 after 60 CPU-minutes and 21,000 mazes (below the 97 asked" in first
    assert "the authors' 99.7 after 3,000,000" in first and "would reach 97 after about 5,000 CPU-minutes" in first
    assert "trend" not in third  # still training: no trend read from an early curve
    far = anchors_md(pd.DataFrame([row(**{"trend reaches goal at": 60 * 101})]))
    assert "would reach 97 only beyond 100 times its budget" in far
    short = anchors_md(pd.DataFrame([row(validations=2, **{"trend reaches goal at": math.nan})]))
    assert "too few validations for a trend" in short
    done = anchors_md(pd.DataFrame([row(**{"test %Opt": 98.0}, reached=True)]))
    assert "at or above the 97 asked" in done and "trend" not in done


def test_the_anchor_sweep_reads_from_the_store_with_a_row_per_point(tmp_data):
    rows = anchor_rows()  # an empty store: every point not run yet
    assert list(rows["point"]) == ["GPPN authors", "VIN authors", "GPPN authors with forget bias 1"]
    assert (rows["status"] == "not run").all() and list(rows["goal %Opt"]) == [97.0, 90.0, 97.0]
    from spt.report.anchors import plot_anchor_curves
    assert plot_anchor_curves() is None  # no curve to draw: the chapter shows none


def test_the_protocol_arms_are_set_beside_the_best_anchor_with_the_fields_that_differ(tmp_data):
    from spt.fileio import write_json
    from spt.report.anchors import ANCHOR_SWEEP, PROTOCOL_SWEEP, protocol_contrast_md
    from spt.runs.sweep import SWEEPS, frozen_runs, load_spec, sweep_configs
    from spt.store import RunStore
    assert protocol_contrast_md() == ""  # no protocol run stored yet: nothing to set beside the anchors

    def store(sweep, pct_opt_of):
        spec = load_spec(SWEEPS / f"{sweep}.yaml")
        configs = sweep_configs(spec)
        for point, cfg, name in zip(spec["points"], configs, frozen_runs(spec, configs)):
            value = pct_opt_of(point, cfg)
            if value is not None:
                folder = RunStore().root / name
                folder.mkdir(parents=True, exist_ok=True)
                write_json(folder / "run.json", dict(name=name, status="complete", config=cfg.to_dict(),
                                                     metrics={"pct_opt": value}))
    # the anchors: GPPN's forget-bias-1 point is its best, VIN has one point
    store(ANCHOR_SWEEP, lambda p, c: {"GPPN authors": 70.0, "VIN authors": 30.0}.get(p["label"], 85.0))
    store(PROTOCOL_SWEEP, lambda p, c: {"vin": 96.0 + c.seed, "gppn": None}.get(c.model))
    text = protocol_contrast_md()
    assert text.count("VIN (") == 1 and "GPPN" not in text  # GPPN's protocol runs are not stored
    assert "VIN (q_channels 10, lr 0.003, where its anchor has 600, 0.001)" in text
    assert "test %Opt 97.00 ± 2.48 after 40 CPU-minutes (3 seeds), against 30.00 for its anchor after 60" in text
    store(PROTOCOL_SWEEP, lambda p, c: 90.0 if c.model == "gppn" else None)
    # GPPN's anchor leaves K and F to the model (30 and 11 at M=15), and its best anchor has the arm's forget bias
    assert ("GPPN (hidden 64, iterations 20, kernel 5, where its anchor has 150, 30, 11): test %Opt 90.00 ± 0.00 "
            "after 40 CPU-minutes (3 seeds), against 85.00") in protocol_contrast_md()
