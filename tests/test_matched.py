import json
import math

import pandas as pd
import pytest

from spt.recipes import make_config
from spt.report.comparisons import comparisons_md, from_differences
from spt.report.matched import curve_bands, differences, matched_summary
from helpers import TINY_RUN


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


def test_the_matched_curves_and_table1_dots_draw():
    from spt.report.figures import plot_matched_curves, plot_table1_dots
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


def test_throughput_sentences_say_only_what_the_benchmark_stored():
    from spt.report.throughput import throughput_levers_md, throughput_single_thread
    assert throughput_single_thread({}) == "" and throughput_levers_md(None) == ""
    bench = {"levers": {"math_attention": {"speedup": 0.6}, "torch_compile": {"speedup": 1.2, "compile_seconds": 50.0}}}
    text = throughput_levers_md(bench)
    assert "0.60×" in text and "after 50 s of compiling" in text and "`torch.compile` — a candidate" in text
    bench["levers"] = {"math_attention": {"speedup": 0.6}, "heads_1": {"speedup": 1.4, "fraction_of_peak": 0.56}}
    text = throughput_levers_md(bench)
    assert "No lever that keeps the model is faster" in text and "different model: 1 head of dimension 64" in text
    assert "1.40× (0.56 of the peak)" in text


def test_the_fraction_of_peak_says_how_far_its_paired_measurements_spread():
    from spt.report.throughput import fraction_spread_md
    assert fraction_spread_md(None) == "" and fraction_spread_md({"fraction_of_peak_repeats": [0.4]}) == ""
    text = fraction_spread_md({"fraction_of_peak_repeats": [0.41, 0.38, 0.47]})
    assert "median of 3 measurements" in text and "from 0.38 to 0.47" in text


def test_a_model_levers_fraction_of_peak_names_its_turns_or_says_it_is_missing():
    from spt.report.throughput import lever_fraction_md
    assert "not measured yet" in lever_fraction_md(None, "heads_2")
    assert "not measured yet" in lever_fraction_md({"levers": {"math_attention": {"speedup": 0.6}}}, "math_attention")
    bench = {"levers": {"heads_2": {"fraction_of_peak": 0.4767, "repeats": 3}, "heads_1": {"fraction_of_peak": 0.59}}}
    assert lever_fraction_md(bench, "heads_2") == "0.48 (the median of 3 turns)"
    assert lever_fraction_md(bench, "heads_1") == "0.59"
    # a benchmark of a profile that already has two heads measured them as the profile, not as a lever
    profile = {"profile_config": {"heads": 2, "ff": 256}, "fraction_of_peak": 0.561,
               "fraction_of_peak_repeats": [0.55, 0.56, 0.58], "levers": {"heads_4": {"fraction_of_peak": 0.41}}}
    assert lever_fraction_md(profile, "heads_2", {"heads": 2}) == \
        "0.56 (as the profile's configuration, the median of 3 paired measurements)"
    assert "not measured yet" in lever_fraction_md(profile, "heads_2", {"heads": 2, "ff": 512})
    assert "not measured yet" in lever_fraction_md(profile, "heads_2")


def test_a_staged_point_counts_its_earlier_stages_and_they_are_not_compared(tmp_data, tmp_path, monkeypatch):
    import yaml

    import spt.report.matched as matched
    from spt.report.matched import finished_points, matched_curves, matched_runs
    from spt.store import RunStore
    from spt.runs.sweep import sweep_configs
    from spt.training.train import train
    tiny = dict(TINY_RUN,
                budget_minutes=0.05, threads=1)
    spec = dict(train=dict(task="nav", map_size=9, profile="smoke"),
                points=[dict(tiny, label="SPT small", map_size=7), dict(tiny, label="SPT", init_from={"point": "SPT small"})])
    configs = sweep_configs(spec)
    for c in configs:
        train(c, RunStore(), progress=False)
    points = finished_points(spec, configs)
    parent = RunStore().run(configs[0])
    runs = matched_runs(points).set_index("planner")
    assert runs.loc["SPT", "budget_minutes"] == 0.1 and runs.loc["SPT small", "budget_minutes"] == 0.05
    assert runs.loc["SPT", "cpu_minutes"] > parent.cpu_seconds / 60 > 0
    curves = matched_curves(points)
    assert curves[curves.planner == "SPT"]["cpu_minutes"].min() > parent.cpu_seconds / 60  # starts after stage 1
    (tmp_path / "staged.yaml").write_text(yaml.safe_dump(spec))
    monkeypatch.setattr(matched, "SWEEP_DIR", tmp_path)
    report = matched.matched_report("nav", 9, "smoke", name="staged")
    assert report["planners"] == ["SPT"] and list(report["runs"]["planner"]) == ["SPT"] and report["budget"] == 0.1


def test_seeded_lever_findings_compare_each_point_with_the_first_over_seeds():
    from spt.report.levers import seeded_lever_findings
    rows = []
    for label, acc, hard, secs in (("4 heads", (97.0, 97.2, 97.1), (40.0, 41.0, 40.5), 240.0),
                                   ("1 head", (96.0, 96.1, 96.2), (40.2, 40.9, 40.4), 180.0)):
        rows += [dict(label=label, val_action_accuracy=a, val_hard_action_accuracy=h, train_seconds=secs)
                 for a, h in zip(acc, hard)]
    rows.append(dict(label="2 heads", val_action_accuracy=float("nan"), val_hard_action_accuracy=float("nan"),
                     train_seconds=float("nan")))
    text = seeded_lever_findings(pd.DataFrame(rows), "heads")
    assert text.startswith("Against 4 heads (3 seeds)") and "1 head: -1.00 action points (" in text
    assert "in 0.75× the minutes (3 seeds)" in text and text.endswith("1 run(s) not stored yet.")
    # CPU time, where the sweep recorded it, is the clock: a busy machine inflates wall-clock time, not CPU time
    frame = pd.DataFrame(rows).assign(cpu_seconds=lambda d: d["train_seconds"] * 2 * (d["label"] != "1 head")
                                      + d["train_seconds"] * (d["label"] == "1 head"))
    assert "in 0.38× the CPU-minutes (3 seeds)" in seeded_lever_findings(frame, "heads")
    assert seeded_lever_findings(None, "heads") == "The sweep on heads has not run yet."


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


def test_a_seeded_lever_table_reads_as_mean_and_interval_per_point():
    from spt.report.levers import seeded_lever_table
    rows = [dict(label="ref", val_action_accuracy=a, val_hard_action_accuracy=50.0, train_seconds=120.0)
            for a in (97.0, 98.0, 99.0)]
    rows.append(dict(label="new", val_action_accuracy=float("nan"), val_hard_action_accuracy=float("nan"),
                     train_seconds=float("nan")))
    table = seeded_lever_table(pd.DataFrame(rows))
    assert list(table["point"]) == ["ref", "new"] and list(table["seeds"]) == ["3 of 3", "0 of 1"]
    assert table["validation action accuracy (%)"][0] == "98.00 ± 2.48"  # t(0.975, 2) * 1 / sqrt(3)
    assert table["validation hard-cell accuracy (%)"][0] == "50.00 ± 0.00"
    assert table["minutes"][0] == "2.00 ± 0.00" and table["minutes"][1] == "not run"
    assert seeded_lever_table(None) is None


def test_a_benchmark_reads_as_one_row_per_figure():
    from spt.report.throughput import bench_frame
    df = bench_frame({"result": {"maps_per_s": 138.20794, "levers": {"heads_1": {"speedup": 1.2624}}, "threads": 2},
                      "git_dirty": False})
    assert list(df["figure"]) == ["result / maps_per_s", "result / levers / heads_1 / speedup", "result / threads", "git_dirty"]
    assert list(df["value"]) == ["138.21", "1.26", "2", "False"]


def test_bench_config_says_when_the_profile_changed_since_the_benchmark():
    from spt.bench import PROFILE_FIELDS
    from spt.recipes import make_config
    from spt.report.throughput import bench_config_md
    cfg = make_config("nav", 15, "cpu")
    same = {k: getattr(cfg, k) for k in PROFILE_FIELDS}
    assert "measured before" not in bench_config_md({"profile_config": same}, cfg)
    older = {k: v for k, v in same.items() if k != "attn_bias"}  # a benchmark from before the field existed
    text = bench_config_md({"profile_config": older}, cfg)
    assert f"measured before the profile changed to `attn_bias={cfg.attn_bias}`" in text
    assert "not measured yet" in bench_config_md(None, cfg)


def test_lever_cores_say_whether_the_runs_minutes_compare(tmp_path):
    from spt.report.levers import lever_cores
    from spt.store import RunStore, write_json
    store = RunStore(tmp_path)
    thread = dict(clock="thread_cpu")
    for name, machine in (("a", {"one_thread_matmul_gflops": 60.0, **thread}), ("b", {"one_thread_matmul_gflops": 90.0, **thread}),
                          ("c", {}), ("d", {"one_thread_matmul_gflops": 30.0})):
        cfg = dict(task="nav", map_size=7, profile="smoke")
        (tmp_path / name).mkdir()
        write_json(tmp_path / name / "run.json", dict(name=name, status="complete", config=cfg, machine=machine))
    assert "ranged 60–90 GFLOP/s; 1 run(s) do not record it: the minutes are not the same work" in lever_cores(
        ["a", "b", "c"], store)
    assert lever_cores(["a"], store) == " One core's matmul speed, as the runs recorded it: 60–60 GFLOP/s."
    assert "do not record how fast" in lever_cores(["c", "missing"], store)
    coarse = lever_cores(["a", "d"], store)
    assert "30–60 GFLOP/s; 1 timed once on the wall clock, a coarse figure." in coarse and "not the same work" not in coarse


def test_bf16_md_reads_the_benchmark_and_says_when_it_is_missing():
    from spt.report.throughput import bf16_md
    bench = dict(matmul_gflops=135.0, bf16_matmul_gflops=18.6, levers=dict(bf16_autocast=dict(speedup=0.39)))
    assert bf16_md(bench) == ("the benchmark's machine multiplies bf16 matrices at 19 GFLOP/s against 135 fp32 "
                              "(slower: PyTorch finds no fast bf16 matrix unit on this CPU); "
                              "autocast trained at 0.39× the maps/s")
    assert "(faster, but the casts" in bf16_md(dict(bench, bf16_matmul_gflops=360.0))
    assert bf16_md(None) == "not measured yet"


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


def test_a_figure_wider_than_the_page_is_scaled_to_it_keeping_its_proportions():
    import matplotlib.pyplot as plt
    from spt.report.figures import PAGE_INCHES, _done
    fig = _done(plt.subplots(1, 5, figsize=(20, 4))[0])
    assert tuple(fig.get_size_inches()) == pytest.approx((PAGE_INCHES, 4 * PAGE_INCHES / 20))
    assert tuple(_done(plt.subplots(figsize=(6, 3))[0]).get_size_inches()) == pytest.approx((6, 3))
