import math

import pytest

from spt.recipes import make_config
from spt.errors import SPTError
from spt.store import RunRecord, RunStore, Status
from spt.training.loop import Interrupted
from spt.training.train import train
from helpers import TINY_MODEL

TINY = dict(TINY_MODEL, num_train=32, epochs=1)


def test_a_stored_run_reads_back_typed(tmp_data):
    cfg = make_config("nav", 7, "smoke", overrides=TINY)
    store = RunStore()
    raw = train(cfg, store, progress=False)
    rec = store.run(cfg)
    assert rec == store.run(cfg.run_name) and rec.config == cfg and rec.status is Status.COMPLETE
    assert rec.metric("action_accuracy") == raw["metrics"]["action_accuracy"]
    assert rec.best_point["step"] == raw["best"]["step"] and rec.minutes == raw["train_seconds"] / 60
    assert [r.name for r in store.runs(model="spt", map_size=7)] == [cfg.run_name]
    assert store.run("no-such-run") is None
    retrained = RunRecord.from_dict(dict(raw, train_seconds=raw["train_seconds"] + 1))  # same name, trained again
    assert retrained.name == rec.name and retrained.signature != rec.signature


def test_an_unfinished_run_has_no_metrics(tmp_data):
    cfg = make_config("nav", 7, "smoke", overrides=dict(TINY, epochs=2))
    with pytest.raises(Interrupted):
        train(cfg, RunStore(), progress=False, stop_after_steps=1)
    rec = RunStore().run(cfg)
    assert not rec.complete and math.isnan(rec.metric("action_accuracy"))


def test_bad_records_name_the_problem():
    good = dict(name="x", status="complete", config=make_config("nav", 7, "smoke").to_dict())
    with pytest.raises(SPTError, match="unknown status 'done'"):
        RunRecord.from_dict(dict(good, status="done"))
    with pytest.raises(SPTError, match="lacks 'config'"):
        RunRecord.from_dict({k: v for k, v in good.items() if k != "config"})
    with pytest.raises(SPTError, match="cannot read"):
        RunRecord.from_dict(dict(good, config=dict(good["config"], colour="red")))


def _record(steps_taken, **overrides):
    cfg = make_config("nav", 15, "cpu", overrides=dict(dict(train_maps=3200, epochs=1, batch_size=32), **overrides))
    return RunRecord(name=cfg.run_name, status=Status.COMPLETE, config=cfg, history=({"step": steps_taken},))


def test_warmup_share_counts_the_steps_a_run_spent_warming_up():
    assert _record(100, warmup_steps=300).warmup_share == pytest.approx(0.1)  # 100 steps: capped at a tenth
    long = dict(train_maps=64_000, warmup_steps=300)  # 2000 steps in its schedule: a 200-step warm-up
    assert _record(2000, **long).warmup_share == pytest.approx(0.1)
    assert _record(150, **long, budget_minutes=5.0).warmup_share == 1.0  # the budget ran out inside the warm-up
    assert _record(150, **long, budget_minutes=5.0, warmup_frac=0.05).warmup_share == 0.05
    assert math.isnan(_record(10, lr_schedule="constant").warmup_share)


def test_the_models_chapter_names_the_budgeted_runs_that_never_left_their_warmup():
    from spt.report.analysis import warmup_trap_md

    class Store:
        def __init__(self, runs):
            self._runs = runs

        def runs(self, **match):
            return self._runs

    trapped = _record(150, train_maps=64_000, warmup_steps=300, budget_minutes=5.0)
    fine = _record(150, train_maps=64_000, warmup_steps=300, budget_minutes=5.0, warmup_frac=0.1)
    text = warmup_trap_md(store=Store([trapped, fine]))
    assert f"`{trapped.name}` (nav M=15: 150 steps taken, a warm-up of 200) spent its whole budget" in text
    assert fine.name not in text
    assert warmup_trap_md(store=Store([fine])).startswith("No stored budgeted run")


def test_a_listing_reads_each_record_again_once_its_file_changes_and_a_callers_edits_stay_its_own(tmp_path):
    import json
    store = RunStore(tmp_path / "runs")
    folder = tmp_path / "runs" / "spt-nav15-smoke-000000000000"
    folder.mkdir(parents=True)
    record = {"name": folder.name, "status": "complete", "config": {"model": "spt"}, "history": [{"step": 1}],
              "metrics": {"action_accuracy": 90.0}}
    (folder / "run.json").write_text(json.dumps(record))
    first = store.list()[0]
    first["config"]["model"] = "vin"
    first["history"].append({"step": 2})  # what a caller does to its copy does not reach the next listing
    again = store.list()[0]
    assert again["config"]["model"] == "spt" and len(again["history"]) == 1
    record["metrics"]["action_accuracy"] = 95.5  # a write replaces the file: read again
    tmp = folder / "run.json.tmp"
    tmp.write_text(json.dumps(record))
    tmp.replace(folder / "run.json")
    assert store.list()[0]["metrics"]["action_accuracy"] == 95.5
    (folder / "run.json").write_text("{not json")
    with pytest.raises(SPTError):
        store.list()
