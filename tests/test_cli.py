"""The command line, each command run in this process as ``spt`` runs it (``helpers.run_spt``)."""
import json

import pytest

from helpers import run_spt


def test_generate_then_evaluate_oracle(tmp_path, capsys):
    out = tmp_path / "nav15.npz"
    code, _, err = run_spt(capsys, "generate", "--task", "nav", "--map-size", "15", "--num", "300", "--seed", "4",
                           "--out", out, "--quiet")
    assert code == 0, err
    code, stdout, err = run_spt(capsys, "evaluate", "--data", out, "--model", "oracle", "--json")
    assert code == 0, err
    m = json.loads(stdout)
    assert m["action_accuracy"] == 100.0 and m["num_maps"] == 300
    assert m["repro_accuracy"] < 95.0
    for key in ("hard_action_accuracy", "pct_opt", "pct_suc", "mse"):
        assert key in m
    code, stdout, _ = run_spt(capsys, "evaluate", "--data", out, "--model", "euclidean", "--json")
    assert json.loads(stdout)["hard_action_accuracy"] == 0.0


@pytest.mark.parametrize("args,needle", [
    (["generate", "--task", "nav", "--map-size", "3", "--num", "5", "--out", "X"], "map size"),
    (["generate", "--task", "nav", "--map-size", "15", "--num", "-5", "--out", "X"], "non-negative"),
    (["generate", "--task", "forest", "--map-size", "15", "--num", "5", "--out", "X"], "invalid choice"),
    (["evaluate", "--data", "missing.npz", "--model", "oracle"], "not found"),
    (["evaluate", "--data", "bad.npz", "--model", "oracle"], "corrupt"),
    (["evaluate", "--data", "ok.npz", "--model", "wizard"], "unknown model"),
    (["evaluate", "--data", "ok.npz", "--model", "repro:absent.ckpt"], "not found"),
    (["train", "--profile", "smoke", "--set", "learning_rate=1"], "unknown config key"),
])
def test_bad_input_gives_one_line_error_and_writes_nothing(tmp_path, monkeypatch, capsys, args, needle):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "bad.npz").write_bytes(b"garbage")
    run_spt(capsys, "generate", "--task", "nav", "--map-size", "6", "--num", "3", "--out", "ok.npz", "--quiet")
    before = sorted(p.name for p in tmp_path.iterdir())
    code, _, err = run_spt(capsys, *args)
    assert code != 0
    lines = [ln for ln in err.strip().splitlines() if ln.startswith("spt") or "error" in ln]
    assert needle in err and len(lines) >= 1
    assert "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_every_subcommand_has_help(capsys):
    for sub in ("generate", "evaluate", "train", "runs", "bench"):
        code, out, _ = run_spt(capsys, sub, "--help")
        assert code == 0 and "usage" in out


def test_smoke_training_appears_in_runs(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("SPT_DATA", str(tmp_path / "data"))
    monkeypatch.setenv("WANDB_MODE", "disabled")
    tiny = [a for kv in ("num_train=64", "num_val=16", "num_test=16", "epochs=1", "d_model=16", "heads=2", "layers=1",
                         "ff=32") for a in ("--set", kv)]  # the whole command path, at a size that takes seconds
    code, out, err = run_spt(capsys, "train", "--task", "nav", "--map-size", "15", "--profile", "smoke", "--quiet",
                             "--json", *tiny)
    assert code == 0, err
    assert json.loads(out)["status"] == "complete"
    runs = json.loads(run_spt(capsys, "runs", "--json")[1])
    assert len(runs) == 1 and runs[0]["status"] == "complete"
    assert {"model", "task", "map_size", "profile", "seed"} <= set(runs[0]["config"])
    assert {"action_accuracy", "hard_action_accuracy", "pct_opt", "pct_suc", "repro_accuracy", "mse"} <= set(runs[0]["metrics"])
    data = tmp_path / "nav15.npz"
    run_spt(capsys, "generate", "--task", "nav", "--map-size", "15", "--num", "20", "--out", data, "--quiet")
    code, out, err = run_spt(capsys, "evaluate", "--data", data, "--model", f"run:{runs[0]['name']}", "--json")
    assert code == 0, err
    assert 0 <= json.loads(out)["action_accuracy"] <= 100
