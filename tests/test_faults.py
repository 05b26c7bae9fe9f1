"""Faults and bad input: nothing stored is lost, nothing wrong is silent, every refusal is one line."""
import json
import os
import socket
import stat

import pytest
import torch

from spt.cli import main
from spt.recipes import make_config
from spt.data.datasets import generate, load, save
from spt.errors import SPTError
from spt.store import RunLock, RunStore, write_json
from spt.store.runs import _process_start
from spt.training.loop import Interrupted
from spt.training.train import retrain_folder, train
from helpers import TINY_MODEL

TINY = dict(TINY_MODEL, epochs=2, evals_per_epoch=2, warmup_steps=2)
TINY_SET = [f"{k}={v}" for k, v in TINY.items()]


def tiny(**kw):
    return make_config("nav", 7, "smoke", overrides=dict(TINY, **kw))


def run_cli(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_force_keeps_the_stored_run_until_the_retrain_is_complete(tmp_data):
    cfg, store = tiny(), RunStore(tmp_data / "runs")
    first = train(cfg, store, progress=False)
    best = (store.folder(cfg) / "best.pt").read_bytes()
    with pytest.raises(Interrupted):
        train(cfg, store, force=True, progress=False, stop_after_steps=3)  # the retrain is killed
    assert store.record(cfg) == first and (store.folder(cfg) / "best.pt").read_bytes() == best
    assert [r["name"] for r in store.list()] == [cfg.run_name]  # the retrain aside is not listed
    again = train(cfg, store, force=True, progress=False)  # forced again: resumes the retrain, then replaces
    assert again["status"] == "complete" and again["metrics"] == first["metrics"]
    assert not retrain_folder(store, cfg).exists()
    assert store.record(cfg)["status"] == "complete"


def test_a_truncated_state_is_named_and_training_restarts(tmp_data, capsys):
    cfg = tiny()
    whole = train(cfg, RunStore(tmp_data / "a"), progress=False)
    store = RunStore(tmp_data / "b")
    with pytest.raises(Interrupted):
        train(cfg, store, progress=False, stop_after_steps=4)
    state = store.folder(cfg) / "state.pt"
    state.write_bytes(state.read_bytes()[:100])
    capsys.readouterr()
    rec = train(cfg, store, progress=False)
    assert "state.pt is damaged" in capsys.readouterr().err
    assert rec["status"] == "complete" and rec["metrics"] == whole["metrics"]


def test_an_edited_manifest_is_refused(tmp_path):
    data = generate("nav", 9, 40, seed=3, progress=False)
    data.manifest.update(task="manip", wrap=True)
    save(data, tmp_path / "edited.npz")
    with pytest.raises(SPTError, match="are not the shortest-path"):
        load(tmp_path / "edited.npz")
    data.manifest.update(task="nav", wrap=True)
    save(data, tmp_path / "wrap.npz")
    with pytest.raises(SPTError, match="wrap"):
        load(tmp_path / "wrap.npz")


def test_manifest_missing_keys_and_bad_goals_are_named(tmp_path):
    data = generate("nav", 9, 10, seed=3, progress=False)
    del data.manifest["wrap"]
    save(data, tmp_path / "nokey.npz")
    with pytest.raises(SPTError, match="manifest lacks wrap"):
        load(tmp_path / "nokey.npz")
    data = generate("nav", 9, 10, seed=3, progress=False)
    data.goals[0] = 999
    from spt.data.datasets import array_hash
    data.manifest["sha256"] = array_hash(data.obstacles, data.goals, data.labels)
    save(data, tmp_path / "goal.npz")
    with pytest.raises(SPTError, match="goal of map 0 lies outside"):
        load(tmp_path / "goal.npz")


def test_a_diverged_run_exits_nonzero_and_says_where(tmp_data, capsys):
    code, _, err = run_cli(capsys, "train", "--map-size", "7", "--profile", "smoke", "--quiet", "--no-wandb",
                           *[f"--set={s}" for s in TINY_SET], "--set", "optimizer=sgd", "--set", "lr=1e30",
                           "--set", "lr_schedule=constant", "--set", "grad_clip=0")
    assert code != 0 and "diverged" in err and "step" in err and "Traceback" not in err


@pytest.mark.parametrize("override,needle", [
    ("lr=-1", "lr must be"), ("d_model=7", "divisible"), ("dropout=5", "dropout must be"),
    ("pos_encoding=bogus", "unknown pos_encoding"), ("num_test=0", "num_test must be"), ("norm=mid", "unknown norm"),
    ("augment=flip", "unknown augment"),
])
def test_bad_overrides_are_refused_in_the_config(override, needle):
    key, value = override.split("=")
    with pytest.raises(SPTError, match=needle):
        make_config("nav", 15, "smoke", overrides=[override])


@pytest.mark.parametrize("argv,needle", [
    (["generate", "--task", "nav", "--map-size", "15", "--num", "0", "--out", "x.npz"], "--num must be"),
    (["generate", "--task", "nav", "--map-size", "10000", "--num", "1", "--out", "x.npz"], "from 5 to 128"),
    (["generate", "--task", "nav", "--map-size", "9", "--num", "5", "--out", "."], "is a directory"),
    (["generate", "--task", "nav", "--map-size", "9", "--num", "5", "--out", "afile/x.npz"], "cannot write"),
    (["evaluate", "--data", "ok.npz", "--model", "run:/abs/nowhere"], "not a valid name"),
])
def test_cli_refusals_are_one_line(tmp_path, monkeypatch, capsys, argv, needle):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "afile").write_text("a file, not a folder")
    save(generate("nav", 9, 3, seed=0, progress=False), tmp_path / "ok.npz")
    before = sorted(p.name for p in tmp_path.iterdir())
    code, _, err = run_cli(capsys, *argv)
    assert code == 2 and needle in err and len(err.strip().splitlines()) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == before


@pytest.mark.parametrize("blocker,needle", [("link", "is a link to"), ("file", "is a file, not a folder")])
def test_a_write_under_a_dangling_link_or_a_file_names_what_is_in_the_way(tmp_path, blocker, needle):
    from spt.fileio import atomic_write
    datasets = tmp_path / "datasets"  # a worktree's data/datasets linked to a store that is gone
    datasets.symlink_to(tmp_path / "gone") if blocker == "link" else datasets.write_text("x")
    with pytest.raises(SPTError, match=needle) as e:
        atomic_write(datasets / "nav15" / "train.npz", lambda f: f.write(b"maps"))
    assert str(datasets) in str(e.value) and "\n" not in str(e.value)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["datasets"]


def test_an_unwritable_store_is_one_line(tmp_path, monkeypatch, capsys):
    (tmp_path / "blocker").write_text("a file where the store's folder should be")
    monkeypatch.setenv("SPT_DATA", str(tmp_path / "blocker"))
    code, _, err = run_cli(capsys, "train", "--map-size", "7", "--profile", "smoke", "--quiet", "--no-wandb",
                           *[f"--set={s}" for s in TINY_SET])
    assert code == 2 and "cannot" in err and len(err.strip().splitlines()) == 1


def test_paper_profile_on_a_cpu_asks_before_hours_of_training(tmp_data, capsys, monkeypatch):
    from spt import commands
    monkeypatch.setattr(commands, "_start_training", lambda cfg, a: {"name": cfg.run_name, "status": "complete"})
    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)
    monkeypatch.setattr("spt.commands.splits_stored", lambda cfg, root: True)  # the maps are not the question here
    code, _, err = run_cli(capsys, "train", "--profile", "paper", "--quiet", "--no-wandb")
    assert code == 2 and "hours" in err and "--yes" in err and len(err.strip().splitlines()) == 1
    code, _, err = run_cli(capsys, "train", "--profile", "paper", "--quiet", "--no-wandb", "--yes")
    assert code == 0 and "hours" in err


def test_a_large_map_size_asks_before_generating(tmp_data, capsys):
    code, _, err = run_cli(capsys, "train", "--map-size", "128", "--profile", "cpu", "--quiet", "--no-wandb")
    assert code == 2 and "minutes" in err and "--yes" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_data / "datasets").exists() or not any((tmp_data / "datasets").iterdir())


def test_runs_piped_into_head_is_not_an_error(tmp_data):
    import subprocess
    import sys
    cfg = tiny(epochs=1)
    for seed in range(2):
        train(make_config("nav", 7, "smoke", seed=seed, overrides=dict(TINY, epochs=1)), progress=False)
    r = subprocess.run(f"{sys.executable} -m spt runs | head -1", shell=True, capture_output=True, text=True,
                       env=dict(os.environ, SPT_DATA=str(tmp_data)))
    assert "BrokenPipe" not in r.stderr and "Traceback" not in r.stderr
    assert r.stdout.startswith("     status") and cfg.model == "spt"


def test_a_failed_start_leaves_no_empty_folder(tmp_data):
    store = RunStore(tmp_data / "runs")
    cfg = tiny(init_from="spt-nav7-smoke-000000000000")  # the parent does not exist
    with pytest.raises(SPTError, match="train that run first"):
        train(cfg, store, progress=False)
    assert not store.folder(cfg).exists()


def test_a_failure_after_the_record_is_written_is_recorded(tmp_data, monkeypatch):
    from spt.training import loop as loop_module
    cfg, store = tiny(), RunStore(tmp_data / "runs")

    def broken(self, p, clock):
        raise RuntimeError("disk on fire")
    monkeypatch.setattr(loop_module.Run, "evaluate_point", broken)
    with pytest.raises(RuntimeError):
        train(cfg, store, progress=False)
    rec = store.record(cfg)
    assert rec["status"] == "failed" and "disk on fire" in rec["error"]


def test_a_killed_run_is_listed_as_interrupted_and_temporaries_are_cleaned(tmp_data):
    cfg, store = tiny(), RunStore(tmp_data / "runs")
    with pytest.raises(Interrupted):
        train(cfg, store, progress=False, stop_after_steps=3)
    assert store.list()[0]["status"] == "interrupted"
    (store.folder(cfg) / "best.pt.abc.tmp").write_bytes(b"half")
    train(cfg, store, progress=False)
    assert not list(store.folder(cfg).glob("*.tmp"))


def test_a_lock_whose_pid_was_reused_is_taken_over(tmp_path):
    folder = tmp_path / "run"
    folder.mkdir()
    parent = os.getppid()
    (folder / "lock").write_text(f"{socket.gethostname()} {parent} {_process_start(parent)}")
    with pytest.raises(SPTError, match=r"if it is not, delete .*lock"):
        RunLock(folder).__enter__()
    (folder / "lock").write_text(f"{socket.gethostname()} {parent} 1")  # same PID, another process's start
    with RunLock(folder):
        assert str(os.getpid()) in (folder / "lock").read_text()


def test_a_corrupt_record_names_the_file_and_the_fix(tmp_data):
    store = RunStore(tmp_data / "runs")
    (store.root / "spt-x").mkdir(parents=True)
    (store.root / "spt-x" / "run.json").write_text("{not json")
    with pytest.raises(SPTError, match=r"spt-x/run.json: corrupt JSON.*git checkout"):
        store.list()


def test_written_files_are_readable_by_others(tmp_path):
    write_json(tmp_path / "r.json", {"a": 1})
    save(generate("nav", 6, 2, seed=0, progress=False), tmp_path / "d.npz")
    for name in ("r.json", "d.npz"):
        assert stat.S_IMODE((tmp_path / name).stat().st_mode) & 0o044 == 0o044
    assert json.loads((tmp_path / "r.json").read_text()) == {"a": 1}


def test_the_package_exposes_its_public_api_lazily():
    import spt
    assert callable(spt.generate) and callable(spt.train_run) and spt.RunStore().root.name == "runs"
    assert set(spt.__all__) <= set(dir(spt))
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        spt.nothing


def test_a_terminated_training_leaves_no_lock_and_resumes(tmp_data):
    """SIGTERM (a `kill`, a scheduler's pre-emption) unwinds: the lock goes, the run is resumable."""
    import signal
    import subprocess
    import sys
    import time
    env = dict(os.environ, SPT_DATA=str(tmp_data), WANDB_MODE="disabled")
    args = [sys.executable, "-m", "spt", "train", "--task", "nav", "--map-size", "9", "--profile", "smoke",
            "--set", "num_train=4000", "--set", "epochs=50", "--quiet"]
    proc = subprocess.Popen(args, env=env, stderr=subprocess.PIPE, text=True)
    runs = tmp_data / "runs"
    deadline = time.time() + 60
    while time.time() < deadline and not list(runs.glob("*/run.json")):
        time.sleep(0.2)
    time.sleep(1.0)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "interrupted" in err
    folder = next(runs.glob("*/run.json")).parent
    assert not (folder / "lock").exists()
    assert RunStore(runs).list()[0]["status"] == "interrupted"
