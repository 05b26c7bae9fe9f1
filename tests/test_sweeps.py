"""Sweeps: stable results on re-run, a printed summary, and the same runs through a real Dask cluster."""
import pytest

from spt.runs.executor import local_layout, run_configs
from spt.store import RunStore
from spt.errors import SPTError
from spt.runs.sweep import list_sweeps, run_sweep, summary

POINT = "{num_train: 32, num_val: 8, num_test: 8, d_model: 16, heads: 2, layers: 1, ff: 32, batch_size: 16, epochs: 1"


def write_sweep(path, name="tiny"):
    path.write_text(f"name: {name}\ntrain: {{task: nav, map_size: 7, profile: smoke}}\npoints:\n"
                    f"  - {POINT}, lr: 0.001, label: first}}\n  - {POINT}, lr: 0.002, seed: 1}}\n")
    return path


def test_rerunning_a_finished_sweep_leaves_its_csv_untouched(tmp_data, tmp_path):
    spec = write_sweep(tmp_path / "tiny.yaml")
    out, df = run_sweep(spec, progress=False)
    text, stamp = out.read_text(), out.stat().st_mtime_ns
    assert list(df.columns[:3]) == ["num_train", "num_val", "num_test"] and len(df) == 2
    assert "action_accuracy" in summary(df) and "val_hard_action_accuracy" in df.columns
    out2, _ = run_sweep(spec, progress=False)
    assert out2.read_text() == text and out2.stat().st_mtime_ns == stamp
    assert out == spec.with_suffix(".csv")  # a user's sweep writes beside its file, not into data/sweeps/
    assert list_sweeps(committed_only=False) == []
    assert df["label"].iloc[0] == "first" and "label" not in df["run"].iloc[0]


def test_sweep_results_go_where_asked_and_the_project_sweeps_to_the_store(tmp_data, tmp_path):
    from spt.fileio import ROOT
    from spt.runs.sweep import load_spec, results_path
    spec = write_sweep(tmp_path / "tiny.yaml")
    out, _ = run_sweep(spec, progress=False, out=f"{tmp_path}/results/")
    assert out == tmp_path / "results" / "tiny.csv" and out.is_file()
    own = ROOT / "sweeps" / "tune_baselines_nav15.yaml"
    assert results_path(own, load_spec(own)) == tmp_data / "sweeps" / "tune_baselines_nav15.csv"


def test_local_layout_uses_every_core():
    assert local_layout(0, cores=2) == (1, 2)
    assert local_layout(2, cores=2) == (2, 1)
    assert local_layout(8, cores=4) == (4, 1)


def test_a_sweep_on_a_dask_cluster_fills_the_shared_store(tmp_data, tmp_path, monkeypatch):
    distributed = pytest.importorskip("dask.distributed")
    from spt.runs.sweep import load_spec, sweep_configs
    configs = sweep_configs(load_spec(write_sweep(tmp_path / "tiny.yaml")))
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None,
                                  processes=True) as cluster:
        records = run_configs(configs, "dask", scheduler=cluster.scheduler_address, progress=False)
    assert [r["status"] for r in records] == ["complete", "complete"]
    stored = {r["name"]: r for r in RunStore(tmp_data / "runs").list()}
    assert set(stored) == {c.run_name for c in configs}
    monkeypatch.setenv("SPT_DATA", str(tmp_path / "elsewhere"))  # the same points trained here, from scratch
    local = run_configs(configs, "local", progress=False)
    for a, b in zip(local, records):  # equal up to summation order (a worker may use another thread count)
        flat = {k: v for k, v in a["metrics"].items() if k != "ci95"}
        assert flat == pytest.approx({k: b["metrics"][k] for k in flat}, rel=1e-6)
        for k, (lo, hi) in a["metrics"]["ci95"].items():
            assert [lo, hi] == pytest.approx(b["metrics"]["ci95"][k], rel=1e-6)


def test_several_sweeps_share_one_queue_the_first_sweep_first_and_each_writes_its_csv(tmp_data, tmp_path, monkeypatch):
    import spt.runs.executor as executor
    from spt.runs.sweep import run_sweeps
    order, real_train = [], executor.train
    monkeypatch.setattr(executor, "train", lambda cfg, **kw: order.append(cfg.run_name) or real_train(cfg, **kw))
    first, second = tmp_path / "first.yaml", tmp_path / "second.yaml"
    first.write_text(f"train: {{task: nav, map_size: 7, profile: smoke}}\nseeds: [0, 1]\npoints:\n  - {POINT}}}\n")
    second.write_text(f"train: {{task: nav, map_size: 7, profile: smoke}}\npoints:\n  - {POINT}, lr: 0.0123}}\n")
    (out1, df1), (out2, df2) = run_sweeps([first, second], progress=False)
    assert out1 == first.with_suffix(".csv") and out2 == second.with_suffix(".csv")
    assert len(df1) == 2 and len(df2) == 1 and out1.is_file() and out2.is_file()
    assert order == [*df1["run"], *df2["run"]]  # seed 1 of the first sweep before seed 0 of the second
    with pytest.raises(SPTError, match="give each sweep once"):
        run_sweeps([first, first], progress=False)
    with pytest.raises(SPTError, match="give a folder"):
        run_sweeps([first, second], progress=False, out=tmp_path / "one.csv")
    with pytest.raises(SPTError, match="--points selects points of one sweep"):
        run_sweeps([first, second], progress=False, points="*")
    chapter = tmp_path / "chapter.yaml"
    chapter.write_text("chapter: results\npoints:\n  - {PROFILE: smoke}\n")
    with pytest.raises(SPTError, match="chapter sweep: give it to `spt sweep` on its own"):
        run_sweeps([first, chapter], progress=False)


def test_seeds_expand_every_point_and_summaries_give_intervals(tmp_path):
    import pandas as pd

    from spt.errors import SPTError
    from spt.runs.sweep import load_spec, seed_summary, sweep_configs
    path = tmp_path / "grid.yaml"
    path.write_text("train: {task: nav, map_size: 7, profile: smoke}\nseeds: [0, 1, 2]\n"
                    "points:\n  - {label: a, layers: 1}\n  - {label: b, layers: 2}\n")
    spec = load_spec(path)
    configs = sweep_configs(spec)
    assert [(c.layers, c.seed) for c in configs] == [(1, 0), (1, 1), (1, 2), (2, 0), (2, 1), (2, 2)]
    df = pd.DataFrame({"label": ["a"] * 3 + ["b"], "action_accuracy": [90.0, 92.0, 94.0, 80.0],
                       "hard_action_accuracy": [1.0] * 4, "pct_opt": [1.0] * 4, "val_loss": [1.0] * 4})
    out = seed_summary(df).set_index("label")
    assert out.loc["a", "seeds"] == 3 and out.loc["a", "action_accuracy"] == 92.0
    assert 4.9 < out.loc["a", "action_accuracy ±"] < 5.0  # t(0.975, 2) * 2 / sqrt(3) = 4.97
    assert pd.isna(out.loc["b", "action_accuracy ±"])
    path.write_text("train: {task: nav, map_size: 7, profile: smoke}\nseeds: [0]\npoints:\n  - {seed: 1}\n")
    with pytest.raises(SPTError, match="not both"):
        load_spec(path)


def test_a_sweep_starts_every_point_once_before_any_second_seed(monkeypatch):
    import spt.runs.executor
    from spt.recipes import make_config
    from spt.runs.executor import run_configs
    order = []
    monkeypatch.setattr(spt.runs.executor, "train", lambda cfg, progress=True, **kw: order.append((cfg.lr, cfg.seed)) or
                        {"name": cfg.run_name})
    configs = [make_config("nav", 7, "smoke", seed=s, overrides=dict(lr=lr)) for lr in (1e-3, 2e-3) for s in (0, 1)]
    records = run_configs(configs, workers=1, progress=False)
    assert order == [(1e-3, 0), (2e-3, 0), (1e-3, 1), (2e-3, 1)]
    assert [r["name"] for r in records] == [c.run_name for c in configs]  # results in the order given


def test_a_point_can_start_from_another_point_and_trains_after_it(tmp_path, monkeypatch):
    import spt.runs.executor
    from spt.errors import SPTError
    from spt.runs.sweep import load_spec, sweep_configs
    path = tmp_path / "curriculum.yaml"
    path.write_text("train: {task: nav, map_size: 9, profile: smoke}\nseeds: [0, 1]\npoints:\n"
                    "  - {label: then nine, init_from: {point: small}, lr: 0.002}\n"
                    "  - {label: small, map_size: 7}\n")
    with pytest.raises(SPTError, match="name an earlier point"):  # a reference must point back, not forward
        sweep_configs(load_spec(path))
    path.write_text("train: {task: nav, map_size: 9, profile: smoke}\nseeds: [0, 1]\npoints:\n"
                    "  - {label: small, map_size: 7}\n"
                    "  - {label: then nine, init_from: {point: small}, lr: 0.002}\n")
    configs = sweep_configs(load_spec(path))
    small, nine = configs[:2], configs[2:]
    assert [c.init_from for c in nine] == [c.run_name for c in small]  # the same seed's parent
    assert [c.map_size for c in configs] == [7, 7, 9, 9]
    order = []
    monkeypatch.setattr(spt.runs.executor, "train", lambda cfg, progress=True, **kw: order.append(cfg.run_name) or {"name": cfg.run_name})
    records = run_configs(list(reversed(configs)), workers=1, progress=False)
    # seed by seed, each fine-tune right after its parent (a sweep stopped part-way has covered every point)
    assert order == [small[0].run_name, nine[0].run_name, small[1].run_name, nine[1].run_name]
    assert [r["name"] for r in records] == [c.run_name for c in reversed(configs)]


def test_a_pool_hands_out_only_as_many_points_as_it_has_idle_workers_in_seed_order():
    """With every ready point queued at once, a fine-tune waited behind every later seed of the other points."""
    from types import SimpleNamespace as P
    from spt.runs.executor import next_ready
    parent0, parent1 = P(run_name="a0", init_from=""), P(run_name="a1", init_from="")
    child0, other0 = P(run_name="b0", init_from="a0"), P(run_name="c0", init_from="")
    waiting = [parent0, child0, other0, parent1]
    names = {c.run_name for c in waiting}
    assert next_ready(waiting, names, {}, 2) == [parent0, other0]
    assert next_ready(waiting[1:], names, {"a0": {}}, 1) == [child0]  # its parent done: it goes first
    assert next_ready(waiting, names, {}, 0) == []
    assert next_ready([P(run_name="x", init_from="elsewhere")], names, {}, 1)[0].run_name == "x"  # parent outside


def test_a_two_worker_sweep_trains_a_child_point_from_its_finished_parent(tmp_data, tmp_path):
    from spt.runs.sweep import load_spec, sweep_configs
    path = tmp_path / "curriculum.yaml"
    path.write_text(f"train: {{task: nav, map_size: 9, profile: smoke}}\npoints:\n"
                    f"  - {POINT}, label: small, map_size: 7}}\n"
                    f"  - {POINT}, label: then nine, init_from: {{point: small}}}}\n")
    configs = sweep_configs(load_spec(path))
    records = run_configs(configs, workers=2, progress=False)
    assert [r["status"] for r in records] == ["complete", "complete"]
    from spt.runs.sweep import point_row
    assert point_row(load_spec(path)["points"][1], records[1])["init_from"] == configs[0].run_name
    child = RunStore(tmp_data / "runs").run(configs[1].run_name)
    assert child.parent["run"] == configs[0].run_name and child.parent_changed(RunStore(tmp_data / "runs")) is False


def test_a_dask_sweep_trains_a_child_point_from_its_finished_parent(tmp_data, tmp_path):
    """One submission: the child waits on its parent's future (submitted in the wrong order on purpose)."""
    distributed = pytest.importorskip("dask.distributed")
    from spt.runs.sweep import load_spec, sweep_configs
    path = tmp_path / "curriculum.yaml"
    path.write_text(f"train: {{task: nav, map_size: 9, profile: smoke}}\npoints:\n"
                    f"  - {POINT}, label: small, map_size: 7}}\n"
                    f"  - {POINT}, label: then nine, init_from: {{point: small}}}}\n")
    configs = sweep_configs(load_spec(path))
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None,
                                  processes=True) as cluster:
        records = run_configs(configs[::-1], "dask", scheduler=cluster.scheduler_address, progress=False)
    assert [r["status"] for r in records] == ["complete", "complete"]
    child = RunStore(tmp_data / "runs").run(configs[1].run_name)
    assert child.parent["run"] == configs[0].run_name and child.parent_changed(RunStore(tmp_data / "runs")) is False


def test_a_pool_sweep_generates_each_missing_dataset_once_before_its_workers_start(tmp_data, tmp_path):
    """Two workers starting together on a new dataset used to generate it twice."""
    from spt.runs.executor import prepare_datasets
    from spt.runs.sweep import load_spec, sweep_configs
    from spt.data.datasets import splits_stored
    path = tmp_path / "two.yaml"
    path.write_text(f"train: {{task: nav, map_size: 7, profile: smoke}}\nseeds: [0, 1]\npoints:\n  - {POINT}}}\n")
    configs = sweep_configs(load_spec(path))
    assert len(configs) == 2 and len({c.data.key for c in configs}) == 1
    assert not splits_stored(configs[0].data, tmp_data / "datasets")
    assert prepare_datasets(configs, str(tmp_data)) == [configs[0].data.key]
    assert splits_stored(configs[0].data, tmp_data / "datasets")
    assert prepare_datasets(configs, str(tmp_data)) == []  # stored: nothing made again


def test_a_run_is_trained_unless_it_finished_and_no_retrain_date_reaches_it():
    """The one rule the trainer and the pool's dataset preparation share (a diverged run is finished too)."""
    from spt.training.train import retrains
    done = dict(status="complete", finished_at="2026-12-20T10:00:00+00:00")
    assert retrains(None) and retrains(dict(status="running")) and retrains(dict(status="failed"))
    assert not retrains(done) and not retrains(dict(done, status="diverged"))
    assert not retrains(done, "2026-12-20T09:00:00") and retrains(done, "2026-12-21")


def test_retrain_before_retrains_older_runs_once_and_then_reuses_them(tmp_data, tmp_path, capsys):
    import time
    from datetime import timedelta
    from spt.cli import main
    from spt.training.train import parse_utc
    spec = write_sweep(tmp_path / "tiny.yaml")
    _, first = run_sweep(spec, progress=False)
    store = RunStore()
    stamps = {r: store.run(r).finished_at for r in first["run"]}
    latest = max(parse_utc(s) for s in stamps.values())
    run_sweep(spec, progress=False, retrain_before=min(stamps.values()))  # nothing finished before its first run
    assert {r: store.run(r).finished_at for r in first["run"]} == stamps
    time.sleep(1.1)  # stamps are to the second: the retrains must finish after the cutoff
    cutoff = (latest + timedelta(seconds=1)).isoformat()
    _, again = run_sweep(spec, progress=False, retrain_before=cutoff)
    retrained = {r: store.run(r).finished_at for r in again["run"]}
    assert all(parse_utc(retrained[r]) > parse_utc(stamps[r]) for r in stamps)
    assert list(again["action_accuracy"]) == list(first["action_accuracy"])  # same config, same seed: same result
    run_sweep(spec, progress=False, retrain_before=cutoff)  # the same date again: every run is now newer, reused
    assert {r: store.run(r).finished_at for r in again["run"]} == retrained
    assert main(["sweep", str(spec), "--retrain-before", "last tuesday", "--quiet"]) != 0
    assert "not an ISO date" in capsys.readouterr().err


def test_a_half_run_sweep_shows_its_stored_runs_and_names_the_missing_ones(tmp_data, tmp_path):
    from spt.runs.sweep import load_spec, stored_results, sweep_configs
    from spt.training.train import train
    spec = write_sweep(tmp_path / "tiny.yaml")
    assert stored_results(spec) is None  # nothing stored: the chapter says "not run yet"
    first, second = sweep_configs(load_spec(spec))
    train(first, progress=False)  # the sweep was stopped after its first run
    df = stored_results(spec)
    assert list(df["status"]) == ["complete", "not stored"] and list(df["run"]) == [first.run_name, second.run_name]
    assert df["action_accuracy"].notna().tolist() == [True, False]
    _, whole = run_sweep(spec, progress=False)
    done = stored_results(spec)
    assert list(done["action_accuracy"]) == list(whole["action_accuracy"]) and list(done["status"]) == ["complete"] * 2
    assert stored_results(tmp_path / "absent.yaml") is None


def test_a_stopped_two_worker_sweep_stops_its_workers_and_leaves_resumable_runs(tmp_data, tmp_path):
    """`kill` of `spt sweep --workers 2` ends the workers too (they used to go on training), with no run lock left."""
    import os
    import signal
    import subprocess
    import sys
    import time

    import psutil
    long = POINT.replace("epochs: 1", "epochs: 5000")  # minutes of training: still running when it is stopped
    path = tmp_path / "long.yaml"
    path.write_text(f"train: {{task: nav, map_size: 7, profile: smoke}}\npoints:\n"
                    f"  - {long}, label: a}}\n  - {long}, lr: 0.0037, label: b}}\n")  # two runs (no default lr)
    env = dict(os.environ, SPT_DATA=str(tmp_data), WANDB_MODE="disabled")
    sweep = subprocess.Popen([sys.executable, "-m", "spt", "sweep", "--workers", "2", "--quiet", str(path)], env=env,
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 240
    while time.time() < deadline and len(list((tmp_data / "runs").glob("*/state.pt"))) < 2:  # both have trained a while
        assert sweep.poll() is None, sweep.stderr.read()
        time.sleep(0.5)
    assert len(list((tmp_data / "runs").glob("*/state.pt"))) == 2, "both points should be training"
    workers = psutil.Process(sweep.pid).children(recursive=True)
    assert len(workers) >= 2
    sweep.send_signal(signal.SIGTERM)
    assert sweep.wait(timeout=90) == 130
    gone, alive = psutil.wait_procs(workers, timeout=30)
    assert not alive, f"{len(alive)} worker(s) still running after the sweep was stopped"
    assert not list((tmp_data / "runs").glob("*/lock"))  # nothing holds a run; both resume from their checkpoints



def test_a_sweep_signalled_as_a_process_group_takes_no_further_point_and_leaves_no_lock(tmp_data, tmp_path):
    """SIGTERM to the whole group (parent and workers at once, as Ctrl-C or a scheduler sends it): each worker unwinds
    its point and ends, instead of taking the queued third point, and no run lock is left behind."""
    import os
    import signal
    import subprocess
    import sys
    import time

    import psutil
    long = POINT.replace("epochs: 1", "epochs: 5000")
    path = tmp_path / "three.yaml"
    path.write_text(f"train: {{task: nav, map_size: 7, profile: smoke}}\npoints:\n"
                    f"  - {long}, label: a}}\n  - {long}, lr: 0.0037, label: b}}\n  - {long}, lr: 0.0041, label: c}}\n")
    env = dict(os.environ, SPT_DATA=str(tmp_data), WANDB_MODE="disabled")
    sweep = subprocess.Popen([sys.executable, "-m", "spt", "sweep", "--workers", "2", "--quiet", str(path)], env=env,
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, start_new_session=True)
    deadline = time.time() + 240
    while time.time() < deadline and len(list((tmp_data / "runs").glob("*/state.pt"))) < 2:
        assert sweep.poll() is None, sweep.stderr.read()
        time.sleep(0.5)
    assert len(list((tmp_data / "runs").glob("*/state.pt"))) == 2, "two points should be training"
    workers = psutil.Process(sweep.pid).children(recursive=True)
    assert len(workers) >= 2
    os.killpg(sweep.pid, signal.SIGTERM)
    started = set()  # every run folder seen until the sweep is gone (a point started and unwound leaves none)
    deadline = time.time() + 90
    while sweep.poll() is None and time.time() < deadline:
        started |= {p.name for p in (tmp_data / "runs").iterdir()}
        time.sleep(0.02)
    assert sweep.wait(timeout=5) != 0
    gone, alive = psutil.wait_procs(workers, timeout=30)
    assert not alive, f"{len(alive)} worker(s) still running after the sweep was stopped"
    started |= {p.name for p in (tmp_data / "runs").iterdir()}
    assert len(started) == 2, "a worker started the queued third point after it was told to stop"
    assert not list((tmp_data / "runs").glob("*/lock"))


def test_a_pool_worker_ignores_further_signals_once_its_first_one_has_it_unwinding():
    """The parent's own SIGTERM (``stop_pool``) or a second Ctrl-C must not interrupt a worker's unwinding, which is
    what releases its run lock: the first signal unwinds, the later ones are ignored."""
    import subprocess
    import sys
    code = ("import os, signal\nfrom spt.runs.executor import _pool_worker_init\n_pool_worker_init()\n"
            "try:\n    os.kill(os.getpid(), signal.SIGTERM)\n    signal.pause()\nexcept KeyboardInterrupt:\n"
            "    os.kill(os.getpid(), signal.SIGTERM); os.kill(os.getpid(), signal.SIGINT)\n"
            "    print('unwound', signal.getsignal(signal.SIGTERM) is signal.SIG_IGN)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0 and out.stdout.split() == ["unwound", "True"], out.stderr


def test_a_dask_worker_with_four_threads_trains_one_point_at_a_time(tmp_data, tmp_path, monkeypatch):
    distributed = pytest.importorskip("dask.distributed")
    import threading
    import time

    import spt.runs.executor as executor
    from spt.runs.sweep import load_spec, sweep_configs
    configs = sweep_configs(load_spec(write_sweep(tmp_path / "tiny.yaml")))
    spans, guard = [], threading.Lock()

    def fake_train_point(config, data_root=None, threads=0, retrain_before=None):
        start = time.perf_counter()
        time.sleep(0.4)
        with guard:
            spans.append((start, time.perf_counter()))
        return {"name": config["seed"], "status": "complete"}
    monkeypatch.setattr(executor, "train_point", fake_train_point)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=4, processes=False, dashboard_address=None) as cluster:
        run_configs(configs, "dask", scheduler=cluster.scheduler_address, progress=False)
    spans.sort()
    assert len(spans) == len(configs) == 2
    assert spans[0][1] <= spans[1][0]  # the second started after the first ended


def test_a_sweeps_csv_is_its_manifest_when_todays_code_would_name_a_point_otherwise(tmp_data, tmp_path, monkeypatch):
    """Stored results are read through the names the sweep's CSV recorded, so a changed profile or recipe
    cannot rename or orphan them; points the CSV lacks are named by today's code."""
    import pandas as pd

    from spt.runs.sweep import frozen_runs, load_spec, stored_results, sweep_configs
    spec_path = write_sweep(tmp_path / "tiny.yaml")
    spec = load_spec(spec_path)
    configs = sweep_configs(spec)
    first = run_configs(configs[:1], "local", progress=False)[0]  # the first point, trained under today's names
    (tmp_data / "sweeps").mkdir(parents=True, exist_ok=True)
    pd.DataFrame([dict(spec["points"][0], run=first["name"])]).to_csv(tmp_data / "sweeps" / "tiny.csv", index=False)
    import spt.recipes
    recipe = spt.recipes.profile_recipe("smoke")
    monkeypatch.setitem(spt.recipes.RECIPE_DEFAULTS, recipe, dict(spt.recipes.RECIPE_DEFAULTS[recipe], weight_decay=0.01))
    renamed = sweep_configs(spec)
    assert renamed[0].run_name != first["name"]  # today's code would name the point otherwise
    assert frozen_runs(spec, renamed) == [first["name"], renamed[1].run_name]
    df = stored_results(spec_path)
    assert df["run"].tolist()[0] == first["name"] and df["status"].tolist() == ["complete", "not stored"]


def test_table1_is_a_sweep_whose_points_are_the_profiles_cells():
    from spt.fileio import ROOT
    from spt.runs.plan import table1_configs
    from spt.runs.sweep import load_spec, sweep_configs
    configs = sweep_configs(load_spec(ROOT / "sweeps" / "table1_cpu.yaml"))
    assert sorted(c.run_name for c in configs) == sorted(c.run_name for c in table1_configs("cpu"))


def test_a_chapter_sweep_runs_its_chapter_per_point_through_the_runner_it_is_given(tmp_data, tmp_path):
    spec = tmp_path / "chapters.yaml"
    spec.write_text("chapter: models\nprofile: smoke\npoints:\n  - {MAP_SIZE: 15}\n  - {MAP_SIZE: 30}\n")
    calls = []
    out, df = run_sweep(spec, progress=False, run_chapter=lambda ch, p, i, name: calls.append((ch, p, i, name)) or f"{ch}-{i}.ipynb")
    assert [c[1]["MAP_SIZE"] for c in calls] == [15, 30] and calls[0][1]["PROFILE"] == "smoke"
    assert list(df["notebook"]) == ["models-0.ipynb", "models-1.ipynb"] and out.is_file()
    with pytest.raises(SPTError, match="chapter sweep"):
        run_sweep(spec, progress=False)


def test_points_trains_only_the_matching_labels_and_writes_the_csv_once_the_whole_sweep_is_finished(tmp_data, tmp_path):
    spec = tmp_path / "two.yaml"
    spec.write_text(f"train: {{task: nav, map_size: 7, profile: smoke}}\nseeds: [0, 1]\npoints:\n"
                    f"  - {POINT}, lr: 0.001, label: planning a}}\n  - {POINT}, lr: 0.002, label: map b}}\n")
    out, df = run_sweep(spec, progress=False, points="planning*")
    assert df is None and not out.exists()  # the map points are not trained yet: no CSV
    stored = {(r["config"]["lr"], r["config"]["seed"]) for r in RunStore(tmp_data / "runs").list()}
    assert stored == {(0.001, 0), (0.001, 1)}  # both seeds of the matching point, none of the other
    with pytest.raises(SPTError, match="matches no point's label.*map b, planning a"):
        run_sweep(spec, progress=False, points="depth*")
    out, df = run_sweep(spec, progress=False)
    assert len(df) == 4 and out.is_file()
    again, rows = run_sweep(spec, progress=False, points="map*")  # everything finished: the same CSV
    assert rows.equals(df) and again == out


def test_a_sweeps_plan_counts_what_is_left_and_how_long_it_takes_with_n_workers(tmp_data, tmp_path):
    from spt.fileio import write_json
    from spt.runs.plan import makespan_minutes
    from spt.runs.sweep import frozen_runs, load_spec, sweep_configs, sweep_plan_text
    from spt.store import RunStore
    path = tmp_path / "plan.yaml"
    path.write_text("train: {task: nav, map_size: 7, profile: smoke}\nseeds: [0, 1]\npoints:\n"
                    "  - {label: a, budget_minutes: 10, threads: 1}\n  - {label: b, budget_minutes: 30, threads: 1}\n")
    spec = load_spec(path)
    configs = sweep_configs(spec)
    names = frozen_runs(spec, configs)
    store = RunStore()
    stored = {("a", 0): dict(status="complete", cpu_seconds=600.0),  # finished
              ("b", 0): dict(status="running", history=[{"cpu_seconds": 720.0}])}  # 12 of 30 CPU-minutes
    for name, cfg, point in zip(names, configs, spec["points"]):  # the spec holds a point per seed
        rec = stored.get((point["label"], cfg.seed))
        if rec:
            (store.root / name).mkdir(parents=True)
            write_json(store.root / name / "run.json", dict(rec, name=name, config=cfg.to_dict()))
    text = sweep_plan_text(path, workers=2)
    lines = text.splitlines()
    # 18 + 10 + 30 minutes left, seed by seed: b0 (18) and a1 (10) start at once, b1 (30) follows a1: 40 minutes
    assert lines[-1] == ("1 of 4 runs finished; 3 to train: about 1.0 CPU-hours of one core, about 0.7 hours with "
                         "--workers 2")
    assert [line.split()[:4] for line in lines[1:-1]] == [["b", "0", "running", "12.0"], ["a", "1", "not", "run"],
                                                        ["b", "1", "not", "run"]]
    assert "about 0.2 CPU-hours" in sweep_plan_text(path, workers=1, points="a")  # only a's unrun seed: 10 minutes
    assert makespan_minutes([30, 10, 10, 10], 2) == 30 and makespan_minutes([None, 5], 1) == 5
    chapter = tmp_path / "chapter.yaml"
    chapter.write_text("chapter: results\npoints:\n  - {PROFILE: smoke}\n")
    with pytest.raises(SPTError, match="chapter sweep: it has no runs to plan"):
        sweep_plan_text(chapter)
    from spt.commands import _plan_text
    other = tmp_path / "other.yaml"
    other.write_text("train: {task: nav, map_size: 7, profile: smoke}\npoints:\n"
                     "  - {label: c, budget_minutes: 20, threads: 1}\n")
    both = _plan_text([path, other], workers=2).splitlines()
    # one pool: 18, 10, 30 and 20 minutes left; b0 and a1 start, b1 follows a1 (40), c follows b0 (38)
    assert both[-1] == ("together, in one pool: 1 of 5 runs finished; 4 to train: about 1.3 CPU-hours of one core, "
                        "about 0.7 hours with --workers 2") and f"{other}:" in both
