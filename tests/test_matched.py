import json
import math

import pandas as pd
import pytest

from spt.recipes import make_config
from spt.report.comparisons import comparisons_md, failed_seeds_md, from_differences
from spt.report.matched import curve_bands, differences, matched_summary


def _runs(spt, vin, gppn):
    rows = []
    for planner, vals in (("SPT", spt), ("VIN", vin), ("GPPN", gppn)):
        for seed, v in enumerate(vals):
            rows.append(dict(planner=planner, seed=seed, cpu_minutes=5.0, maps_seen=1000, budget_minutes=5.0,
                             action_accuracy=v, hard_action_accuracy=v - 50, pct_opt=v - 5))
    return pd.DataFrame(rows)


def _by(compared, other, metric="action_accuracy"):
    return next(c for c in compared if c.other == other and c.metric == metric)


def test_a_baseline_below_the_heuristic_does_not_count():
    runs = _runs([98.0, 98.2, 98.1], [95.0, 95.5, 95.2], [97.5, 97.6, 97.55])
    summary = matched_summary(runs, bar=97.0)
    assert list(summary["learned?"]) == ["yes", "not learned at this budget", "yes"]
    diffs = differences(runs, summary)
    assert list(diffs["comparison"]) == ["SPT − VIN", "SPT − GPPN"]
    compared = from_differences(diffs)
    vin, gppn = _by(compared, "VIN"), _by(compared, "GPPN")
    assert not vin.counts and vin.why == "VIN not learned at this budget"
    assert gppn.counts and gppn.direction == "ahead" and gppn.difference == pytest.approx(0.55)
    assert {c.metric for c in compared} == {"action_accuracy", "hard_action_accuracy", "pct_opt"}


def test_the_learned_gate_reads_validation_not_test():
    runs = _runs([98.0, 98.2, 98.1], [97.5, 97.6, 97.55], [97.5, 97.6, 97.55])
    # on validation VIN sits under the heuristic's score on the same maps, GPPN above it; the test scores (all above
    # the test bar of 97) decide nothing; a planner without validation scores falls back to its test scores
    val = {"SPT": 99.0, "VIN": 96.0, "GPPN": 97.9}
    runs = runs.assign(val_action_accuracy=runs["planner"].map(val).fillna(math.nan), val_bar=97.8)
    assert list(matched_summary(runs, bar=97.0)["learned?"]) == ["yes", "not learned at this budget", "yes"]
    runs.loc[runs["planner"] == "VIN", "val_action_accuracy"] = math.nan
    assert list(matched_summary(runs, bar=97.0)["learned?"]) == ["yes", "yes", "yes"]


def test_a_learned_planner_with_a_seed_that_did_not_learn_is_named():
    runs = _runs([98.0, 98.2, 98.1], [99.5, 99.4, 90.0], [97.5, 97.6, 97.55])
    runs = runs.assign(val_action_accuracy=runs["action_accuracy"], val_bar=91.2)
    assert list(matched_summary(runs, bar=91.0)["learned?"]) == ["yes", "yes", "yes"]  # VIN's mean clears it
    assert failed_seeds_md(runs).startswith("1 of VIN's 3 seeds did not learn")
    runs.loc[runs["planner"] == "GPPN", "val_action_accuracy"] = [91.2, 97.6, 97.55]  # at the bar counts as failed
    assert failed_seeds_md(runs).startswith("1 of VIN's 3 seeds and 1 of GPPN's 3 seeds did not learn")
    runs.loc[runs["planner"] == "SPT", "val_action_accuracy"] = [91.0, 98.2, 98.1]
    assert failed_seeds_md(runs).startswith("1 of SPT's 3 seeds, 1 of VIN's 3 seeds and 1 of GPPN's 3 seeds did not")
    runs.loc[runs["planner"] == "SPT", "val_action_accuracy"] = runs["action_accuracy"]
    runs.loc[runs["planner"] == "GPPN", "val_action_accuracy"] = 80.0  # every seed: the gate says so, not this
    assert failed_seeds_md(runs).startswith("1 of VIN's 3 seeds did not learn")
    assert failed_seeds_md(runs.drop(columns="val_bar")) == ""


def test_overlapping_seeds_are_not_distinguishable():
    runs = _runs([98.0, 98.5, 97.5], [98.4, 97.6, 98.0], [98.1, 97.9, 98.3])
    compared = from_differences(differences(runs, matched_summary(runs, bar=90.0)))
    assert _by(compared, "VIN").direction == "tied" and _by(compared, "VIN", "pct_opt").direction == "tied"
    # %Opt can separate planners whose action accuracy does not
    opt = runs.assign(pct_opt=runs["pct_opt"] + 5 * (runs["planner"] == "SPT"))
    compared = from_differences(differences(opt, matched_summary(opt, bar=90.0)))
    assert _by(compared, "VIN").direction == "tied" and _by(compared, "VIN", "pct_opt").direction == "ahead"


def test_one_seed_gives_a_sign_and_no_interval():
    runs = _runs([98.0], [97.0], [96.0])
    c = _by(from_differences(differences(runs, matched_summary(runs, bar=90.0))), "VIN")
    assert c.direction == "ahead" and math.isnan(c.low) and c.interval == "one seed"


def test_the_renderer_says_only_what_the_records_hold():
    runs = _runs([98.0, 98.2, 98.1], [95.0, 95.5, 95.2], [97.5, 97.6, 97.55])
    text = comparisons_md("Nav M=15", 5, from_differences(differences(runs, matched_summary(runs, bar=97.0))))
    assert text.startswith("Nav M=15, 5 CPU-minutes each:")
    assert "the comparison with VIN does not count (VIN not learned at this budget)" in text
    assert "SPT is ahead of GPPN: +0.55 action points" in text
    assert comparisons_md("Nav M=15", 5, ()) == "Nav M=15: no matched-compute comparison is stored yet."


def test_curve_bands_line_up_seeds_by_evaluation():
    curves = pd.DataFrame([dict(planner="SPT", seed=s, index=i, cpu_minutes=i + 1 + 0.1 * s,
                                action_accuracy=90 + i + s) for s in range(3) for i in range(2)])
    b = curve_bands(curves, "action_accuracy")
    assert list(b["mean"]) == [91.0, 92.0] and list(b["seeds"]) == [3, 3]
    assert (b["lo"] < b["mean"]).all() and (b["hi"] > b["mean"]).all()
    assert b["cpu_minutes"].iloc[0] == pytest.approx(1.1)
    wide = curve_bands(curves.assign(action_accuracy=[99.0, 99.0, 10.0, 99.0, 99.5, 99.9]), "action_accuracy")
    assert (wide["hi"] <= 100.0).all() and (wide["lo"] >= 0.0).all() and wide["hi"].iloc[0] == 100.0


def test_when_only_spt_clears_the_heuristic_no_comparison_counts():
    runs = _runs([98.0, 98.2, 98.1], [95.0, 95.5, 95.2], [90.0, 91.0, 92.0])
    compared = from_differences(differences(runs, matched_summary(runs, bar=97.0)))
    assert not any(c.counts for c in compared) and {c.why for c in compared} == {
        "VIN not learned at this budget", "GPPN not learned at this budget"}
    assert "SPT is the only planner above the obstacle-blind heuristic" in comparisons_md("Nav M=15", 10, compared)


def test_the_longest_budget_with_finished_runs_is_the_one_judged():
    from spt.report.matched import longest_available
    short, long_, empty = (dict(available=True, budget=5.0, complete=True), dict(available=True, budget=15.0,
                           complete=True), dict(available=False, budget=None, verdict="not run", complete=False))
    assert longest_available([short, long_]) is long_
    assert longest_available([short, empty]) is short
    assert longest_available([empty]) is empty
    # a longer sweep with some seeds still missing waits until it holds them all; alone, it is what there is
    started = dict(available=True, budget=40.0, complete=False)
    assert longest_available([short, long_, started]) is long_
    assert longest_available([started, empty]) is started


def test_machine_speeds_say_when_cores_differed_between_matched_runs():
    from spt.report.matched import machine_speeds
    runs = pd.DataFrame(dict(planner=["SPT", "SPT", "VIN"], core_gflops=[40.0, 42.0, 80.0]))
    text = machine_speeds(runs)
    assert "SPT 40–42; VIN 80–80" in text and "2.00× the slowest" in text
    assert "not matched in work: VIN's cores 1.95× SPT's." in text and "on average" not in text
    # speeds that differ from run to run but not between planners on average are matched on average
    mixed = pd.DataFrame(dict(planner=["SPT", "SPT", "VIN", "VIN", "GPPN"], core_gflops=[40.0, 80.0, 42.0, 78.0, 90.0]))
    text = machine_speeds(mixed)
    assert "Mean per planner: SPT 60, VIN 60, GPPN 90 GFLOP/s" in text
    assert "Against VIN, SPT's runs were matched in work on average" in text and "GPPN's cores 1.50× SPT's." in text
    assert "VIN 44–44. The runs do not record when they finished" in machine_speeds(runs.assign(core_gflops=[40.0, 41.0, 44.0]))
    older = runs.assign(core_gflops=[40.0, float("nan"), float("nan")])
    assert "(2 run(s) stored before it was recorded)" in machine_speeds(older)
    assert "do not record" in machine_speeds(runs.assign(core_gflops=float("nan")))
    coarse = machine_speeds(runs.assign(core_clock=["wall", "wall", "thread_cpu"]))
    assert "(2 timed once at the run's start on the wall clock" in coarse and "not matched in work" not in coarse


def test_the_sitting_span_reads_the_runs_finish_times():
    from spt.report.matched import sitting_span
    runs = pd.DataFrame(dict(finished_at=["2026-12-16T19:05:00+00:00", "2026-12-16T18:40:10+00:00", ""]))
    assert sitting_span(runs) == (" They finished between 2026-12-16 18:40 and 19:05 UTC; "
                                  "1 run(s) from before finish times were recorded.")
    two_days = runs.assign(finished_at=["2026-12-16T23:50:00+00:00", "2026-12-17T00:20:00+00:00", "2026-12-17T00:30:00+00:00"])
    assert sitting_span(two_days) == " They finished between 2026-12-16 23:50 and 2026-12-17 00:30 UTC."
    assert "do not record" in sitting_span(runs.assign(finished_at=""))


def test_maps_per_cpu_second_reads_the_last_history_point(tmp_path):
    from spt.report.matched import maps_per_cpu_second
    from spt.store import RunStore
    store = RunStore(tmp_path)
    cfg = make_config("nav", 7, "smoke")
    folder = store.folder(cfg)
    folder.mkdir(parents=True)
    (folder / "run.json").write_text(json.dumps(dict(name=cfg.run_name, status="complete", config=cfg.to_dict(),
                                                     history=[dict(samples=100, cpu_seconds=50.0),
                                                              dict(samples=300, cpu_seconds=100.0)])))
    assert maps_per_cpu_second([cfg.run_name, "not-stored"], store) == 3.0
    assert math.isnan(maps_per_cpu_second(["not-stored"], store))


def test_a_sweeps_recipes_are_named_per_planner_from_its_configs():
    from spt.recipes import make_config
    from spt.report.matched import recipes_md
    points = [dict(label="SPT"), dict(label="SPT"), dict(label="VIN")]
    configs = [make_config("maze", 15, "cpu", "spt", seed=s, overrides=dict(recipe="lean")) for s in (0, 1)]
    configs.append(make_config("maze", 15, "cpu", "vin"))
    assert recipes_md(dict(points=points), configs) == "SPT `lean`, VIN `native`"
    spec = {"points": [{"label": "SPT"}] * 2}
    sweep = [configs[0], make_config("maze", 15, "cpu", "spt", overrides=dict(recipe="local_l1"))]
    assert recipes_md(spec, sweep) == "SPT `lean` / `local_l1`"  # a planner trained under two recipes says both


def test_a_matched_sweep_says_when_a_planner_ended_inside_its_warmup():
    from spt.report.matched import warmup_caveat, warmup_md
    runs = _runs([97.0, 97.2, 97.4], [95.0, 95.2, 95.1], [40.0, 41.0, 42.0])
    runs["warmup_share"] = [1.0, 1.0, 1.0] + [float("nan")] * 6
    assert warmup_md(runs).startswith("Learning-rate warm-up, share of each run's training: SPT 100 % (VIN, GPPN:")
    assert "still rising" in warmup_md(runs) and "under-trains SPT" in warmup_caveat(runs)
    runs["warmup_share"] = [0.25, 0.3, 0.2] + [float("nan")] * 6
    assert "SPT 25 %" in warmup_md(runs) and "still rising" not in warmup_md(runs) and warmup_caveat(runs) == ""


def test_matched_sweeps_under_an_older_spt_recipe_are_named(tmp_path, monkeypatch):
    import yaml

    import spt.report.matched as matched
    from spt.recipes import profile_recipe
    base = dict(train=dict(task="nav", map_size=15, profile="cpu"), seeds=[0])
    vin = dict(label="VIN", model="vin", budget_minutes=1)
    (tmp_path / "now.yaml").write_text(yaml.safe_dump(dict(base, points=[
        dict(label="SPT", model="spt", recipe=profile_recipe("cpu"), budget_minutes=1), vin])))
    (tmp_path / "then.yaml").write_text(yaml.safe_dump(dict(base, points=[
        dict(label="SPT", model="spt", recipe="lean", budget_minutes=1), vin])))
    monkeypatch.setattr(matched, "SWEEP_DIR", tmp_path)
    monkeypatch.setattr(matched, "MATCHED", {("nav", 15): "now"})
    monkeypatch.setattr(matched, "CLAIM2_MATCHED", {("maze", 15): ("then",)})
    text = matched.outdated_recipes_md("cpu")
    assert "`then` under `lean`" in text and "`now`" not in text and profile_recipe("cpu") in text
    monkeypatch.setattr(matched, "CLAIM2_MATCHED", {})
    assert matched.outdated_recipes_md("cpu") == ""  # VIN's own recipe is not the SPT recipe: it does not count


def test_the_protocol_arm_of_each_baseline_is_its_point_best_on_validation_over_seeds():
    from spt.report.protocol import choice_md, protocol_choice
    df = pd.DataFrame([dict(model=m, label=l, status=s, val_hard_action_accuracy=v) for m, l, s, v in (
        ("spt", "SPT", "complete", 99.0),
        ("gppn", "GPPN a", "complete", 80.0), ("gppn", "GPPN a", "complete", 70.0),  # mean 75
        ("gppn", "GPPN b", "complete", 78.0), ("gppn", "GPPN b", "not stored", None),  # mean 78: the arm
        ("vin", "VIN a", "complete", 97.0), ("vin", "VIN b", "complete", 96.0))])
    choice = protocol_choice(df)
    assert choice == {"gppn": "GPPN b", "vin": "VIN a"}
    text = choice_md(choice, df)
    assert "GPPN b (1 seed) over GPPN a (2 seeds)" in text and "VIN a (1 seed) over VIN b (1 seed)" in text
    assert protocol_choice(df[df["model"] == "spt"]) == {} and "No baseline run" in choice_md({}, df)


def test_a_half_run_budget_says_how_many_runs_it_holds_instead_of_comparing():
    from spt.report.matched import budgets_md
    done = dict(available=True, complete=True, verdict="Maze M=15, 15 CPU-minutes each: SPT is ahead.")
    half = dict(available=True, complete=False, setting="Maze M=15", budget=40.0, name="protocol_maze15",
                runs=[1, 2, 3, 4], planners=["SPT", "VIN", "GPPN"], seeds_planned=3, verdict="SPT is behind VIN")
    none = dict(available=False, verdict="Maze M=15: not run yet.")
    text = budgets_md([done, half])
    assert text.startswith(done["verdict"]) and "SPT is behind VIN" not in text
    assert "40 CPU-minutes each (`sweeps/protocol_maze15.yaml`): 4 of 9 runs stored" in text
    assert budgets_md([none]) == "Maze M=15: not run yet."


def test_the_chapter_shows_the_judged_budget_and_longer_ones_and_names_its_source():
    from spt.report.matched import from_shown_budget_md, protocol_source_md
    short = dict(available=True, complete=True, budget=5.0, name="matched_maze15", verdict="Five minutes: SPT not learned.")
    mid = dict(available=True, complete=True, budget=15.0, name="matched_maze15_long", verdict="15 min: SPT ahead.")
    half = dict(available=True, complete=False, setting="Maze M=15", budget=40.0, name="protocol_maze15",
                runs=[1, 2], planners=["SPT", "VIN", "GPPN"], seeds_planned=3, verdict="SPT is behind VIN")
    text = from_shown_budget_md([short, mid, half])
    assert text.startswith("15 min: SPT ahead.") and "Five minutes" not in text and "2 of 9 runs stored" in text
    assert "until then the longest earlier budget speaks" in protocol_source_md(mid, "protocol_maze15")
    done = dict(half, complete=True, runs=list(range(9)), verdict="40 min: SPT behind GPPN.")
    assert from_shown_budget_md([short, mid, done]) == "40 min: SPT behind GPPN."
    assert protocol_source_md(done, "protocol_maze15").startswith("The verdict comes from Claim 1's protocol")


def test_a_one_seed_comparison_states_its_differences_without_an_interval():
    import math
    from spt.report.comparisons import METRICS, Comparison, comparisons_md
    one = [Comparison("SPT", "VIN", m, d, math.nan, math.nan, True, "") for m, d in zip(METRICS, (-4.34, -28.17, -11.91))]
    text = comparisons_md("Maze M=15", 40.0, one)
    assert "SPT is behind VIN (one seed, no interval): -4.34 action points, hard cells -28.17, %Opt -11.91" in text
    assert "interval one seed" not in text and "95 %" not in text
