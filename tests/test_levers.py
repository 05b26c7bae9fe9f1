"""Lever sweeps: staged points, seeded findings and tables, and whether their minutes compare."""
import pandas as pd

from helpers import TINY_RUN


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
