"""Safe by default: no code runs from a checkpoint, no name reaches outside the store, nothing stored is lost."""
import json
import os

import numpy as np
import pytest
import torch

from spt.cli import main
from spt.recipes import make_config
from spt.data.datasets import generate, load, save
from spt.errors import SPTError
from spt.store import RunStore, write_json
from spt.store.runs import recover_swap
from spt.training.train import retrain_folder, train
from helpers import TINY_MODEL

TINY = dict(TINY_MODEL, epochs=1, evals_per_epoch=1, warmup_steps=2)


def tiny(**kw):
    return make_config("nav", 7, "smoke", overrides=dict(TINY, **kw))


def run_cli(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


class Payload:
    """Unpickling this runs code: it writes the file named by ``path``."""
    def __init__(self, path):
        self.path = path

    def __reduce__(self):
        return (open, (self.path, "w"))


def crafted_checkpoint(path, marker):
    torch.save({"state_dict": {}, "model_name": "spt", "evil": Payload(str(marker))}, path)


def one_line(err):
    return len(err.strip().splitlines()) == 1 and "Traceback" not in err


@pytest.fixture
def dataset(tmp_path):
    path = tmp_path / "ok.npz"
    save(generate("nav", 7, 4, seed=0, progress=False), path)
    return path


def test_a_crafted_reproduction_checkpoint_runs_no_code(tmp_path, capsys, dataset):
    ckpt, marker = tmp_path / "evil.ckpt", tmp_path / "pwned"
    crafted_checkpoint(ckpt, marker)
    code, _, err = run_cli(capsys, "evaluate", "--data", dataset, "--model", f"repro:{ckpt}")
    assert code == 2 and one_line(err) and "refused" in err and str(ckpt) in err
    assert not marker.exists()


@pytest.mark.parametrize("kind", ["run", "transfer"])
def test_a_crafted_checkpoint_in_the_store_runs_no_code(tmp_data, tmp_path, capsys, dataset, kind):
    folder, marker = tmp_data / "runs" / "evilrun", tmp_path / "pwned"
    folder.mkdir(parents=True)
    write_json(folder / "run.json", {"name": "evilrun", "status": "complete", "config": {}})
    crafted_checkpoint(folder / "best.pt", marker)
    code, _, err = run_cli(capsys, "evaluate", "--data", dataset, "--model", f"{kind}:evilrun")
    assert code == 2 and one_line(err) and "refused" in err
    assert not marker.exists()


@pytest.mark.parametrize("spec", ["run:/tmp/evilrun", "run:../../evilrun", "transfer:../x", "run:a/b", "run:*"])
def test_run_arguments_are_store_names_not_paths(tmp_data, tmp_path, capsys, dataset, spec):
    evil = tmp_path / "evilrun"
    evil.mkdir()
    write_json(evil / "run.json", {"name": "x", "status": "complete", "config": {}})
    code, _, err = run_cli(capsys, "evaluate", "--data", dataset, "--model", spec)
    assert code == 2 and one_line(err) and "not a valid name" in err


@pytest.mark.parametrize("name", ["../../evilrun", "/tmp/evilrun", "a/b", "..", ".hidden"])
def test_init_from_and_planner_run_are_names(name):
    for key in ("init_from", "planner_run"):
        with pytest.raises(SPTError, match="not a valid name"):
            make_config("nav", 7, "smoke", overrides={key: name})


@pytest.mark.parametrize("name", ["../../../../tmp/x", "/tmp/x", "a/b", ".."])
def test_a_sweep_name_cannot_write_outside_the_data_folder(tmp_data, tmp_path, capsys, name):
    spec = tmp_path / "s.yaml"
    spec.write_text(json.dumps({"name": name, "train": {"task": "nav", "map_size": 7, "profile": "smoke"},
                                "points": [dict(TINY)]}))
    before = set(os.listdir("/tmp"))
    code, _, err = run_cli(capsys, "sweep", spec, "--quiet")
    assert code == 2 and one_line(err) and "not a valid name" in err
    assert set(os.listdir("/tmp")) - before <= {p for p in set(os.listdir("/tmp")) - before if p.startswith("pytest")}
    assert not (tmp_data / "runs").exists()


def test_an_empty_run_record_is_refused_and_never_trained_over(tmp_data, capsys):
    cfg, store = tiny(), RunStore(tmp_data / "runs")
    train(cfg, store, progress=False)
    best = (store.folder(cfg) / "best.pt").read_bytes()
    (store.folder(cfg) / "run.json").write_text("{}")
    with pytest.raises(SPTError, match="not a run record"):
        train(cfg, store, progress=False)
    assert (store.folder(cfg) / "best.pt").read_bytes() == best
    code, _, err = run_cli(capsys, "runs")
    assert code == 2 and one_line(err) and "not a run record" in err


def test_a_string_metric_is_a_one_line_error(tmp_data, capsys):
    cfg, store = tiny(), RunStore(tmp_data / "runs")
    rec = train(cfg, store, progress=False)
    rec["metrics"]["action_accuracy"] = "ninety"
    write_json(store.folder(cfg) / "run.json", rec)
    code, _, err = run_cli(capsys, "runs")
    assert code == 2 and one_line(err) and "non-numeric metrics" in err


@pytest.mark.parametrize("killed_after", [1, 2])
def test_a_kill_inside_the_swap_of_a_retrain_loses_nothing(tmp_data, monkeypatch, killed_after):
    """``--force`` swaps the complete retrain in with two renames; a kill after either leaves the store readable
    with a complete run, the new one where the retrain had finished."""
    import spt.training.train as train_module
    cfg, store = tiny(), RunStore(tmp_data / "runs")
    train(cfg, store, progress=False)
    real, real_swap, real_rmtree = os.replace, train_module._replace, train_module.shutil.rmtree

    def killed_swap(new, old):
        calls = []

        def replace(a, b):  # the kill comes after the first rename, or (killed_after 2) after both
            calls.append((a, b))
            if len(calls) > killed_after:
                raise KeyboardInterrupt("killed")
            real(a, b)

        def rmtree(path, ignore_errors=False):
            if len(calls) >= 2:
                raise KeyboardInterrupt("killed")
            real_rmtree(path, ignore_errors=ignore_errors)
        monkeypatch.setattr(train_module.os, "replace", replace)
        monkeypatch.setattr(train_module.shutil, "rmtree", rmtree)
        try:
            real_swap(new, old)
        finally:
            monkeypatch.setattr(train_module.os, "replace", real)
            monkeypatch.setattr(train_module.shutil, "rmtree", real_rmtree)
    monkeypatch.setattr(train_module, "_replace", killed_swap)
    with pytest.raises(KeyboardInterrupt):
        train(cfg, store, force=True, progress=False)
    rec = store.record(cfg)
    assert rec is not None and rec["status"] == "complete"
    assert [r["name"] for r in store.list()] == [cfg.run_name]
    assert not retrain_folder(store, cfg).exists()


def test_recovery_moves_the_old_run_back_when_no_retrain_completed(tmp_path):
    root = tmp_path / "runs"
    old = root / ".old-r1"
    old.mkdir(parents=True)
    (old / "run.json").write_text("{}")
    recover_swap(root / "r1")
    assert (root / "r1" / "run.json").is_file() and not old.exists()


@pytest.mark.parametrize("override", ["budget_minutes=nan", "grad_clip=nan", "hard_weight=nan", "weight_decay=nan",
                                      "lr=inf", "depth_noise=-inf", "seed=-1", "data_seed=-1", "num_train=0"])
def test_nan_infinite_and_negative_values_are_refused_before_anything_is_made(tmp_data, capsys, override):
    code, _, err = run_cli(capsys, "train", "--map-size", "7", "--profile", "smoke", "--quiet", "--no-wandb",
                           "--set", override)
    assert code == 2 and one_line(err) and override.split("=")[0] in err
    assert not (tmp_data / "runs").exists() or not any((tmp_data / "runs").iterdir())


def _edited(path, edit):
    """Save ``path``'s dataset after ``edit(data)`` with its hash recomputed (an edit the hash cannot catch)."""
    from spt.data.datasets import array_hash
    d = load(path)
    edit(d)
    d.manifest["sha256"] = array_hash(d.obstacles, d.goals, d.labels)
    save(d, path)


@pytest.mark.parametrize("edit,needle", [
    (lambda d: d.obstacles.__setitem__((50, *divmod(int(d.goals[50]), d.map_size)), 1), "map 50 lies on an obstacle"),
    (lambda d: d.labels.__setitem__(60, 0), "first: map 60"),
    (lambda d: d.obstacles.__setitem__(70, 0), "first: map 70"),
    (lambda d: d.obstacles.__setitem__(np.s_[5, 0, 0], 2), "must be 0 or 1"),
])
def test_every_map_of_a_dataset_is_checked(tmp_path, edit, needle):
    path = tmp_path / "d.npz"
    data = generate("nav", 9, 100, seed=2, progress=False)
    data.obstacles[70, 2:5, 2:5] = 1  # make sure map 70 has obstacles whose removal changes its labels
    from spt.data.labels import distance_labels
    data.obstacles[70].reshape(-1)[data.goals[70]] = 0
    data.labels[70] = distance_labels(data.obstacles[70:71].astype(bool), data.goals[70:71])[0]
    from spt.data.datasets import array_hash
    data.manifest["sha256"] = array_hash(data.obstacles, data.goals, data.labels)
    save(data, path)
    load(path)
    _edited(path, edit)
    with pytest.raises(SPTError, match=needle):
        load(path)


def test_a_navigation_file_relabelled_as_mazes_is_refused(tmp_path):
    path = tmp_path / "d.npz"
    save(generate("nav", 9, 20, seed=2, progress=False), path)
    _edited(path, lambda d: d.manifest.update(task="maze"))
    with pytest.raises(SPTError, match="not a maze"):
        load(path)
    save(generate("maze", 9, 20, seed=2, progress=False), path)
    _edited(path, lambda d: d.manifest.update(task="nav"))
    with pytest.raises(SPTError, match="every map is a maze"):
        load(path)


def _sweep(tmp_path, points, train=None):
    spec = tmp_path / "s.yaml"
    spec.write_text(json.dumps({"train": train or {"task": "nav", "map_size": 7, "profile": "smoke"}, "points": points}))
    return spec


@pytest.mark.parametrize("points,train,needle", [
    ([dict(TINY, label="a"), dict(TINY, label="a", lr=0.01)], None, "given to two points"),
    ([dict(TINY, seed="abc")], None, "expects int"),
    ([dict(TINY, train_maps=[1, 2])], None, "expects int"),
    ([dict(TINY, label=["x"])], None, "label must be text"),
    ([dict(TINY, init_from=["x"])], None, "expects str"),
    ([dict(TINY)], {"task": "nav", "map_size": [7], "profile": "smoke"}, "expects int"),
])
def test_bad_sweep_values_are_refused_in_one_line(tmp_data, tmp_path, capsys, points, train, needle):
    code, _, err = run_cli(capsys, "sweep", _sweep(tmp_path, points, train), "--quiet")
    assert code == 2 and one_line(err) and needle in err


def test_typed_sweep_values_are_coerced():
    from spt.runs.sweep import sweep_configs
    spec = {"train": {"task": "nav", "map_size": 7, "profile": "smoke"}, "points": [dict(TINY, lr="1e-3", epochs=2.0)]}
    cfg = sweep_configs(spec)[0]
    assert cfg.lr == 0.001 and cfg.epochs == 2 and isinstance(cfg.epochs, int)


def test_a_missing_dask_scheduler_file_is_a_one_line_error(tmp_data, tmp_path, capsys):
    code, _, err = run_cli(capsys, "sweep", _sweep(tmp_path, [dict(TINY)]), "--executor", "dask",
                           "--scheduler-file", tmp_path / "MISSING.json", "--quiet")
    assert code == 2 and one_line(err) and "scheduler file not found" in err


@pytest.mark.parametrize("argv,needle", [
    (["--max-obstacles", "100000", "--num", "2"], "max obstacles must be"),
    (["--num", "100000000"], "number of maps must be"),
    (["--num", "5000000"], "--yes"),
])
def test_generation_is_bounded_and_asks_before_a_long_job(tmp_path, capsys, argv, needle):
    out = tmp_path / "g.npz"
    code, _, err = run_cli(capsys, "generate", "--task", "nav", "--map-size", "15", "--out", out, *argv)
    assert code == 2 and one_line(err) and needle in err and not out.exists()


@pytest.mark.parametrize("kind", ["run", "transfer"])
def test_a_damaged_checkpoint_in_the_store_is_a_one_line_error(tmp_data, capsys, dataset, kind):
    cfg, store = tiny(), RunStore(tmp_data / "runs")
    train(cfg, store, progress=False)
    (store.folder(cfg) / "best.pt").write_bytes(b"not a zip file at all")
    code, _, err = run_cli(capsys, "evaluate", "--data", dataset, "--model", f"{kind}:{cfg.run_name}")
    assert code == 2 and one_line(err) and "damaged checkpoint" in err


def test_a_foreign_torch_file_is_named(tmp_path, capsys, dataset):
    ckpt = tmp_path / "foreign.ckpt"
    torch.save({"weights": torch.zeros(3)}, ckpt)
    code, _, err = run_cli(capsys, "evaluate", "--data", dataset, "--model", f"repro:{ckpt}")
    assert code == 2 and one_line(err) and "not one of the reproduction's" in err


def test_verify_agrees_with_an_untouched_run_and_catches_a_tampered_one(tmp_data, capsys):
    cfg, store = tiny(), RunStore(tmp_data / "runs")
    train(cfg, store, progress=False)
    code, out, _ = run_cli(capsys, "verify", "--run", cfg.run_name, "--quiet")
    assert code == 0 and "1 of 1 runs agree" in out
    rec = json.loads((store.folder(cfg) / "run.json").read_text())
    rec["metrics"]["action_accuracy"] += 0.5  # a changed metric
    write_json(store.folder(cfg) / "run.json", rec)
    code, out, err = run_cli(capsys, "verify", "--run", cfg.run_name, "--quiet")
    assert code != 0 and "action_accuracy" in out and " NO" in out and "do not agree" in err
    rec["metrics"]["action_accuracy"] -= 0.5
    write_json(store.folder(cfg) / "run.json", rec)
    ckpt = torch.load(store.folder(cfg) / "best.pt", weights_only=True)
    for tensor in ckpt["state_dict"].values():  # a tampered checkpoint
        if tensor.is_floating_point():
            tensor.mul_(-1.0)
    torch.save(ckpt, store.folder(cfg) / "best.pt")
    code, out, _ = run_cli(capsys, "verify", "--run", cfg.run_name, "--quiet")
    assert code != 0 and " NO" in out


def test_verify_re_scores_the_complete_runs_of_a_sweep_and_names_the_rest(tmp_data, tmp_path, capsys):
    from spt.runs.executor import run_configs
    from spt.runs.sweep import load_spec, sweep_configs
    point = "{num_train: 32, num_val: 8, num_test: 8, d_model: 16, heads: 2, layers: 1, ff: 32, batch_size: 16, epochs: 1"
    path = tmp_path / "claim.yaml"
    path.write_text(f"train: {{task: nav, map_size: 7, profile: smoke}}\npoints:\n"
                    f"  - {point}, label: a}}\n  - {point}, label: b, lr: 0.0123}}\n")
    code, _, err = run_cli(capsys, "verify", "--sweep", path, "--quiet")
    assert code != 0 and one_line(err) and "no complete run to verify" in err
    run_configs(sweep_configs(load_spec(path))[:1], progress=False)
    code, out, err = run_cli(capsys, "verify", "--sweep", path)
    assert code == 0 and out.splitlines()[-1] == "1 of 1 runs agree"
    assert "1 of its 2 runs are not complete" in err and "(1 of 1)" in err
    code, _, err = run_cli(capsys, "verify", "--sweep", tmp_path / "missing.yaml")
    assert code != 0 and one_line(err) and "missing.yaml" in err


def test_verify_says_when_a_run_has_no_checkpoint(tmp_data, capsys):
    cfg, store = tiny(), RunStore(tmp_data / "runs")
    train(cfg, store, progress=False)
    (store.folder(cfg) / "best.pt").unlink()
    code, out, _ = run_cli(capsys, "verify", "--run", cfg.run_name, "--quiet")
    assert code != 0 and "not re-scorable" in out


def test_a_full_disk_while_checkpointing_is_one_line_and_marks_the_run_failed(tmp_data, capsys, monkeypatch):
    import spt.fileio as fileio

    def full(obj, f):
        raise RuntimeError("[enforce fail at inline_container.cc] . PytorchStreamWriter failed writing file data/0: file write failed")
    monkeypatch.setattr(torch, "save", full)
    code, _, err = run_cli(capsys, "train", "--map-size", "7", "--profile", "smoke", "--quiet", "--no-wandb",
                           *[f"--set={k}={v}" for k, v in TINY.items()])
    assert code == 2 and one_line(err) and "cannot write" in err and "disk full" in err
    rec = json.loads(next((tmp_data / "runs").glob("*/run.json")).read_text())
    assert rec["status"] == "failed"
    assert fileio  # the atomic writer left no temporary behind
    assert not list((tmp_data / "runs").glob("*/*.tmp"))


def test_an_empty_dataset_is_a_one_line_error(tmp_path, capsys):
    path = tmp_path / "empty.npz"
    save(generate("nav", 7, 0, seed=0, progress=False), path)
    code, _, err = run_cli(capsys, "evaluate", "--data", path, "--model", "oracle")
    assert code == 2 and one_line(err) and "no maps" in err


def test_the_scoring_commands_take_a_thread_count_and_refuse_a_negative_one(tmp_data, capsys):
    import torch
    before = torch.get_num_threads()
    try:
        code, _, err = run_cli(capsys, "verify", "--run", "no-such-run", "--threads", "1", "--quiet")
        assert code == 2 and "no-such-run" in err and torch.get_num_threads() == 1  # set before the run is looked up
        with pytest.raises(SystemExit):
            run_cli(capsys, "verify", "--threads", "-1")
        assert "non-negative" in capsys.readouterr().err
    finally:
        torch.set_num_threads(before)
