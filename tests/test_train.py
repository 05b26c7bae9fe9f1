import json
import math

import pytest
import torch

from spt.config import parse_overrides
from spt.recipes import make_config
from spt.errors import SPTError
from spt.store import RunStore
from spt.training.loop import Interrupted
from spt.training.objectives import lr_at
from spt.training.train import train
from helpers import TINY_MODEL

TINY = dict(TINY_MODEL, epochs=2, evals_per_epoch=2, dropout=0.1, warmup_steps=2)


def tiny(**kw):
    return make_config("nav", 7, "smoke", overrides=dict(TINY, **kw))


def test_resume_equals_uninterrupted(tmp_data):
    cfg = tiny()
    whole = train(cfg, RunStore(tmp_data / "a"), progress=False)
    store = RunStore(tmp_data / "b")
    with pytest.raises(Interrupted):
        train(cfg, store, progress=False, stop_after_steps=4)  # killed after step 4; state saved at step 2
    rec = json.loads((store.folder(cfg) / "run.json").read_text())
    assert rec["status"] == "running"
    earlier = dict(rec, git_commit="e" * 40, git_dirty=False)  # as if the first steps ran in a sitting at another commit
    (store.folder(cfg) / "run.json").write_text(json.dumps(earlier))
    saved_at = torch.load(store.folder(cfg) / "state.pt", weights_only=False)["step"]
    resumed = train(cfg, store, progress=False)
    assert resumed["status"] == "complete"
    first, second = resumed["code_segments"]  # the record keeps both code versions and where the second took over
    assert (first["git_commit"], first["from_step"]) == ("e" * 40, 0)
    assert second["git_commit"] == resumed["git_commit"] != "e" * 40 and second["from_step"] == saved_at > 0
    assert "code_segments" not in whole
    assert resumed["metrics"] == whole["metrics"]
    assert [h["val_loss"] for h in resumed["history"]] == [h["val_loss"] for h in whole["history"]]
    a = torch.load(RunStore(tmp_data / "a").folder(cfg) / "best.pt", weights_only=False)["state_dict"]
    b = torch.load(store.folder(cfg) / "best.pt", weights_only=False)["state_dict"]
    assert all(torch.equal(a[k], b[k]) for k in a)
    assert not (store.folder(cfg) / "state.pt").exists()


def test_complete_run_is_returned_not_retrained(tmp_data):
    cfg = tiny(epochs=1)
    store = RunStore(tmp_data / "runs")
    first = train(cfg, store, progress=False)
    stamp = (store.folder(cfg) / "run.json").stat().st_mtime_ns
    again = train(cfg, store, progress=False)
    assert again == first and (store.folder(cfg) / "run.json").stat().st_mtime_ns == stamp
    assert [r["name"] for r in store.list()] == [cfg.run_name]
    assert store.find(model="spt", map_size=7)[0]["status"] == "complete"
    # a run on the CPU records how fast one core was, so CPU-time budgets can be checked for matched work
    assert store.run(cfg).machine["one_thread_matmul_gflops"] > 0


def test_divergence_is_recorded(tmp_data):
    cfg = tiny(optimizer="sgd", lr=1e30, lr_schedule="constant", grad_clip=0.0, epochs=2)
    rec = train(cfg, RunStore(tmp_data / "runs"), progress=False)
    assert rec["status"] == "diverged" and "metrics" not in rec


def test_overrides_are_type_checked():
    assert parse_overrides(["lr=0.5", "epochs=3"]) == {"lr": 0.5, "epochs": 3}
    with pytest.raises(SPTError, match="unknown config key"):
        parse_overrides(["learning_rate=1"])
    with pytest.raises(SPTError, match="expects int"):
        parse_overrides(["epochs=three"])
    with pytest.raises(SPTError, match="unknown profile"):
        make_config(profile="huge")
    a, b = make_config(), make_config(overrides={"lr": 0.1})
    assert a.hash != b.hash and a.run_name.startswith("spt-nav15-cpu-")


def test_todays_profile_cells_are_the_runs_table1_freezes():
    # a changed default or sizing would give the profile's cells other names than the runs Table 1's manifest holds
    from spt.report.tables import table1_runs
    frozen = table1_runs("cpu")
    assert len(frozen) == 15
    for (model, task, size), name in frozen.items():
        assert make_config(task, size, "cpu", model).run_name == name, (model, task, size)


def test_a_history_recipe_is_refused_for_training_with_where_its_runs_are():
    from spt.recipes import HISTORY_RECIPES, recipe_fields
    with pytest.raises(SPTError, match="recipe 'detour' is history"):
        make_config(overrides={"recipe": "detour"})
    assert recipe_fields("detour") == HISTORY_RECIPES["detour"]  # still readable for a stored run's label
    with pytest.raises(SPTError, match="unknown recipe"):
        make_config(overrides={"recipe": "detur"})


def test_a_second_trainer_is_refused(tmp_data):
    import os
    cfg = tiny(epochs=1)
    store = RunStore(tmp_data / "runs")
    folder = store.folder(cfg)
    folder.mkdir(parents=True)
    (folder / "lock").write_text(str(os.getppid()))  # a live process holds it
    with pytest.raises(SPTError, match="being trained"):
        train(cfg, store, progress=False)
    (folder / "lock").write_text("999999999")  # a dead one: the stale lock is taken over
    assert train(cfg, store, progress=False)["status"] == "complete"
    assert not (folder / "lock").exists()


def test_wandb_sees_only_the_fields_of_the_runs_model():
    from spt.training.loop import logged_config
    spt_fields = logged_config(make_config("nav", 15, "smoke"))
    vin_fields = logged_config(make_config("nav", 15, "smoke", "vin"))
    assert "heads" in spt_fields and "q_channels" not in spt_fields and "mapper_loss" not in spt_fields
    assert "q_channels" in vin_fields and "heads" not in vin_fields


def test_a_budgeted_run_stops_when_its_cpu_minutes_are_spent(tmp_data):
    # 200 epochs would take minutes; a budget of 1.2 CPU-seconds stops it after a few evaluations
    cfg = tiny(epochs=200, budget_minutes=0.02, budget_evals=3, threads=1)
    before = torch.get_num_threads()
    rec = train(cfg, RunStore(tmp_data / "runs"), progress=False)
    assert torch.get_num_threads() == before  # the run's thread count does not leak into the caller
    assert rec["status"] == "complete"
    steps = [h["step"] for h in rec["history"]]
    assert steps == sorted(steps) and steps[-1] < 200 * math.ceil(48 / cfg.batch_size)
    assert len(rec["history"]) == 3  # even fractions of the budget, the last where it runs out
    cpu = [h["cpu_seconds"] for h in rec["history"]]
    assert cpu[-1] >= 1.2 and all(b > a for a, b in zip(cpu, cpu[1:]))
    assert rec["history"][-1]["lr"] < cfg.lr * 0.1  # the cosine ran on the budget's clock to (near) zero


def test_lr_under_a_budget_follows_the_budget_used():
    cfg = tiny(lr_schedule="cosine", warmup_steps=0, epochs=100)
    assert lr_at(cfg, 10, 5, budget_used=0.0) == pytest.approx(cfg.lr)
    assert lr_at(cfg, 10, 5, budget_used=0.5) == pytest.approx(cfg.lr / 2)
    assert lr_at(cfg, 10, 5, budget_used=1.5) == pytest.approx(0.0)


def test_warmup_frac_sizes_the_warmup_by_the_run_or_its_budget():
    cfg = tiny(lr_schedule="cosine", warmup_steps=300, warmup_frac=0.1, epochs=10)  # 10 x 5 = 50 steps
    assert lr_at(cfg, 0, 5, budget_used=0.05) == pytest.approx(cfg.lr / 2)  # half-way through its warmup
    assert lr_at(cfg, 0, 5, budget_used=0.1) == pytest.approx(cfg.lr)  # the warmup ends at a tenth of the budget
    assert lr_at(cfg, 0, 5, budget_used=0.55) == pytest.approx(cfg.lr / 2)  # the cosine runs on what is left
    assert lr_at(cfg, 0, 5, budget_used=2.0) == pytest.approx(0.0)
    assert lr_at(cfg, 4, 5) == pytest.approx(cfg.lr)  # by steps: 5 of 50 steps warm up, not 300
    assert lr_at(cfg, 49, 5) == pytest.approx(0.0)
    old = tiny(lr_schedule="cosine", warmup_steps=300, epochs=1000)  # 5000 steps: a 300-step warmup
    assert lr_at(old, 99, 5, budget_used=0.5) == pytest.approx(old.lr / 3)  # by steps, whatever the budget


def test_warmup_frac_is_checked():
    with pytest.raises(SPTError, match="warmup_frac must be in"):
        tiny(lr_schedule="cosine", warmup_frac=1.0)
    with pytest.raises(SPTError, match="warmup_frac needs lr_schedule=cosine"):
        tiny(lr_schedule="step", warmup_frac=0.1)


def test_a_budget_spent_inside_the_warmup_is_reported(tmp_data, capsys):
    from spt.training.train import train
    cfg = tiny(lr_schedule="cosine", epochs=5000, warmup_steps=10_000, budget_minutes=0.005, budget_evals=1, threads=1)
    train(cfg, progress=False)
    assert "spent its budget inside its warmup" in capsys.readouterr().err


def test_a_cpu_run_records_its_cores_speed_at_every_validation_and_keeps_the_median(tmp_data):
    import numpy as np
    from spt.recipes import make_config
    from spt.training.train import train
    cfg = make_config("nav", 7, "smoke", overrides=dict(num_train=32, num_val=8, num_test=8, d_model=16, heads=2,
                                                        layers=1, ff=32, batch_size=16, epochs=2, evals_per_epoch=2))
    rec = train(cfg, progress=False)
    speeds = [h["core_gflops"] for h in rec["history"]]
    assert len(speeds) == len(rec["history"]) >= 2 and all(s > 0 for s in speeds)
    machine = rec["machine"]
    assert machine["clock"] == "thread_cpu"
    assert machine["one_thread_matmul_gflops"] == round(float(np.median([machine["one_thread_matmul_gflops_at_start"], *speeds])), 1)


def test_gradient_accumulation_equals_the_larger_batch(tmp_data):
    """Two micro-batches of 16 per step train the same weights as batches of 32 (mse_all averages every cell, so
    the mean of the micro-batches' losses is the batch's loss)."""
    from spt.fileio import load_torch
    base = dict(TINY, num_train=64, epochs=1, evals_per_epoch=1, dropout=0.0, attn_dropout=0.0, optimizer="sgd",
                lr=0.05, lr_schedule="constant", loss="mse_all", warmup_steps=0, recipe="paper")
    store = RunStore(tmp_data / "runs")
    whole = tiny(**dict(base, batch_size=32))
    parts = tiny(**dict(base, batch_size=16, grad_accumulation=2))
    a, b = train(whole, store, progress=False), train(parts, store, progress=False)
    assert a["history"][-1]["step"] == b["history"][-1]["step"] == 2
    assert a["history"][-1]["samples"] == b["history"][-1]["samples"] == 64
    wa = load_torch(store.folder(whole) / "best.pt")["state_dict"]
    wb = load_torch(store.folder(parts) / "best.pt")["state_dict"]
    for k in wa:
        assert torch.allclose(wa[k], wb[k], atol=1e-5), k
