import math

import pytest

from spt.config import make_config
from spt.errors import SPTError
from spt.store import RunRecord, RunStore, Status
from spt.loop import Interrupted
from spt.train import train

TINY = dict(num_train=32, num_val=16, num_test=16, d_model=16, heads=2, layers=1, ff=32, batch_size=16, epochs=1)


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
