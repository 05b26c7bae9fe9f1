"""The cpu profile's budget levers: a cap on training/validation maps, and fine-tuning from a stored run."""
import pytest
import torch

from spt.config import effective_train_maps
from spt.recipes import PROFILE_PER_SETTING, make_config
from spt.report.curves import Trend, trend_of
from spt.errors import SPTError
from spt.fileio import save_torch
from spt.models import build_model
from spt.models.spt import repro_1d_encoding
from spt.paper import SETTINGS
from spt.store import ROOT, RunStore
from spt.training.loop import init_weights
from spt.training.train import train
from helpers import TINY_MODEL

TINY = dict(TINY_MODEL, epochs=1, evals_per_epoch=1, hidden=8, q_channels=4)


def tiny(model="spt", size=7, **kw):
    return make_config("nav", size, "smoke", model=model, overrides=dict(TINY, **kw))


def test_every_table1_cell_has_a_cpu_config_and_its_parent_is_a_table1_cell_or_a_committed_run():
    names = {make_config(t, M, "cpu", m).run_name for t, M in SETTINGS for m in ("spt", "vin", "gppn")}
    assert len(names) == 15
    committed = {p.name for p in (ROOT / "data" / "runs").iterdir()}
    for (profile, model, task, M) in PROFILE_PER_SETTING:
        cfg = make_config(task, M, profile, model)
        assert effective_train_maps(cfg) <= cfg.num_train
        if cfg.init_from:
            assert (cfg.init_from in names or cfg.init_from in committed) and cfg.init_from.startswith(f"{model}-")
            assert cfg.init_from != cfg.run_name
    # the paper profile keeps the seed's full settings: no caps, no fine-tuning, the authors' widths
    for t, M in SETTINGS:
        for m in ("spt", "vin", "gppn"):
            cfg = make_config(t, M, "paper", m)
            assert (cfg.train_maps, cfg.val_maps, cfg.init_from, cfg.num_train) == (0, 0, "", 100_000)
            assert (cfg.hidden, cfg.q_channels) == (150, 600)


def test_train_and_val_caps_are_used_and_recorded(tmp_data):
    rec = train(tiny(train_maps=20, val_maps=5, batch_size=8), RunStore(tmp_data / "runs"), progress=False)
    assert rec["used_sizes"]["train"] == 20 and rec["used_sizes"]["val"] == 5
    assert rec["data_sizes"]["train"] == 48
    assert rec["history"][-1]["step"] == 3  # ceil(20 / 8) steps in the one epoch


@pytest.mark.parametrize("model", ["spt", "vin", "gppn"])
def test_fine_tuning_starts_from_the_parent_weights_at_another_size(tmp_data, model):
    store = RunStore(tmp_data / "runs")
    parent = tiny(model)
    train(parent, store, progress=False)
    child = build_model(model, 9, **{k: v for k, v in _kwargs(tiny(model, 9)).items()})
    init_weights(child, store, parent.run_name)
    saved = torch.load(store.folder(parent) / "best.pt", weights_only=False)["state_dict"]
    for k, v in child.state_dict().items():
        if k.endswith("pos_encoder.pe"):  # a fixed encoding is rebuilt for the new size, not copied
            assert torch.equal(v, repro_1d_encoding(16, 81))
        else:
            assert torch.equal(v, saved[k]), k


def test_fine_tuned_run_records_its_parent(tmp_data):
    store = RunStore(tmp_data / "runs")
    parent = tiny("vin")
    train(parent, store, progress=False)
    rec = train(tiny("vin", 9, init_from=parent.run_name), store, progress=False)
    assert rec["status"] == "complete" and rec["config"]["init_from"] == parent.run_name
    child = store.run(rec["name"])
    assert child.parent["run"] == parent.run_name and child.parent_changed(store) is False
    ckpt = store.folder(parent) / "best.pt"
    saved = torch.load(ckpt, weights_only=False)
    saved["state_dict"] = {k: v + 1 for k, v in saved["state_dict"].items()}
    save_torch(ckpt, saved)  # as a retrain with another outcome would leave it
    assert child.parent_changed(store) is True
    assert store.run(parent.run_name).parent_changed(store) is None  # trained from scratch: nothing to compare


def test_bad_init_from_is_a_clear_error(tmp_data):
    store = RunStore(tmp_data / "runs")
    with pytest.raises(SPTError, match="has no best.pt"):
        train(tiny("vin", init_from="vin-nav7-smoke-000000000000"), store, progress=False)
    train(tiny("spt"), store, progress=False)
    with pytest.raises(SPTError, match="holds a spt model"):
        train(tiny("vin", init_from=tiny("spt").run_name), store, progress=False)
    assert not (store.folder(tiny("vin", init_from=tiny("spt").run_name)) / "run.json").exists()


def test_negative_caps_are_refused():
    with pytest.raises(SPTError, match="train_maps"):
        tiny(train_maps=-1)


def _kwargs(cfg):
    from spt.models import model_kwargs
    return model_kwargs(cfg)


def _table(spt, vin, gppn, profile="cpu"):
    import pandas as pd
    from spt.paper import SETTING_LABELS
    cols = [SETTING_LABELS[s] for s in SETTINGS]
    return pd.DataFrame([spt, vin, gppn], columns=cols,
                        index=[f"{m} (ours, {profile})" for m in ("SPT", "VIN", "GPPN")])


def test_claim1_on_table1_is_a_record_read_off_the_numbers():
    from spt.report.judgements import judge_table1
    win = judge_table1(_table([99.0] * 5, [80.0] * 5, [95.0] * 5), "cpu")
    assert win.word == "holds" and len(win.wins) == 5 and set(win.action_gaps.values()) == {4.0}
    part = judge_table1(_table([99.0] * 5, [80.0] * 5, [95.0] * 4 + [99.5]), "cpu")
    assert part.word == "holds in most settings" and part.losses == ("Manip M=36",)
    assert part.action_gaps["Manip M=36"] == -0.5
    lose = judge_table1(_table([90.0] * 5, [80.0] * 5, [95.0] * 5), "cpu")
    assert lose.word == "does not hold" and lose.wins == ()
    missing = judge_table1(_table(["not run"] * 5, [80.0] * 5, [95.0] * 5), "cpu")
    assert missing.word == "cannot be judged" and missing.judged == ()


def test_claim1_on_table1_renders_what_the_record_holds():
    from spt.report.judgements import claim1_verdict
    part = claim1_verdict(_table([99.0] * 5, [80.0] * 5, [95.0] * 4 + [99.5]), "cpu")
    assert "4 of 5" in part and "**holds here in most settings**" in part and "(Manip M=36 against it)" in part
    assert "margin over the better such baseline: -0.50 to +4.00 points" in part  # the span over judged settings
    assert "cannot be judged yet" in claim1_verdict(_table(["not run"] * 5, [80.0] * 5, [95.0] * 5), "cpu")


def test_budget_table_reports_each_cell_and_marks_unconverged(tmp_data):
    from spt.report.tables import budget_table, mark_unconverged, table1
    store = RunStore(tmp_data / "runs")
    empty = budget_table("smoke", store=store)
    assert len(empty) == 15 and set(empty["status"]) == {"not run"}
    cfg = make_config("nav", 15, "smoke", model="spt",
                      overrides=dict(num_train=48, num_val=16, num_test=16, d_model=16, heads=2, layers=1, ff=32,
                                     epochs=1, evals_per_epoch=2, batch_size=8))
    store_run = train(cfg, store, progress=False)
    # find_run falls back to any stored run of the setting when the profile's default is absent
    budget = budget_table("smoke", store=store)
    row = budget[(budget.planner == "SPT") & (budget.setting == "Nav M=15")].iloc[0]
    assert row["status"] == "complete" and row["run"] == store_run["name"]
    table, missing = table1("smoke", sanity=False, store=store)
    assert len(missing) == 14
    shown = mark_unconverged(table, budget, "smoke")
    cell = shown.loc["SPT (ours, smoke)", "Nav M=15"]
    assert str(cell).endswith("†") == (trend_of(row["validation curve at the end"]) is Trend.RISING)


def test_budget_table_counts_the_maps_a_cpu_time_budget_let_a_cell_see(tmp_data):
    from spt.report.tables import budget_table
    store = RunStore(tmp_data / "runs")
    cfg = tiny(size=15, batch_size=8, epochs=50, budget_minutes=0.01, threads=1)
    train(cfg, store, progress=False)
    rec = store.run(cfg.run_name)
    assert rec.complete and 0 < rec.maps_seen < 48 * 50  # the budget ended it before its 50 epochs
    row = budget_table("smoke", store=store).query("planner == 'SPT' and setting == 'Nav M=15'").iloc[0]
    assert row["run"] == cfg.run_name
    assert row["training maps"] == min(rec.maps_seen, 48) and row["epochs"] == round(rec.maps_seen / 48, 2)
    assert row["epochs"] != 50


def test_curve_trend_names_a_stuck_run():
    import pandas as pd
    from spt.report.analysis import curve_trend
    stuck = pd.DataFrame(dict(val_loss=[1.3863, 1.3862], val_action_accuracy=[50.7, 50.7]))
    assert curve_trend(stuck, cross_entropy=True).startswith("never left")
    assert curve_trend(stuck).startswith("flat")
    assert curve_trend(pd.DataFrame(dict(val_loss=[9.0, 8.0], val_action_accuracy=[50.0, 52.0]))).startswith("still rising")
    assert curve_trend(pd.DataFrame(dict(val_loss=[9.0], val_action_accuracy=[50.0]))) == "too few evaluations"


def test_a_cell_at_or_below_the_euclidean_heuristic_counts_neither_way():
    from spt.report.judgements import judge_table1
    from spt.report.tables import mark_not_learned
    t = _table([99.0] * 5, [80.0] * 5, [95.0] * 4 + [99.5])
    t.loc["Euclidean (obstacle-blind)"] = [90.0] * 5
    v = judge_table1(t, "cpu")
    # VIN never beats the heuristic, so SPT is judged against GPPN only; at Manip M=36 GPPN wins
    assert len(v.wins) == 4 and v.action_gaps["Nav M=15"] == 4.0 and v.losses == ("Manip M=36",)
    t.loc["SPT (ours, cpu)", "Nav M=15"] = 90.0  # at the bar: SPT has not learned here
    v = judge_table1(t, "cpu")
    assert (len(v.wins), len(v.judged)) == (3, 4) and v.not_judged == {"Nav M=15": ("SPT",)}
    shown = mark_not_learned(t, "cpu")
    assert shown.loc["SPT (ours, cpu)", "Nav M=15"] == "not learned (90.00)"
    assert shown.loc["VIN (ours, cpu)", "Nav M=30"] == "not learned (80.00)"
    assert shown.loc["GPPN (ours, cpu)", "Nav M=15"] == 95.0
    t.loc["GPPN (ours, cpu)", "Nav M=30"] = 85.0
    assert judge_table1(t, "cpu").not_judged["Nav M=30"] == ("VIN", "GPPN")
    t.loc["Euclidean (obstacle-blind)"] = [99.9] * 5
    nothing = judge_table1(t, "cpu")
    assert nothing.word == "cannot be judged" and nothing.judged == () and len(nothing.not_judged) == 5


def test_a_budgeted_runs_time_estimate_is_capped_by_its_budget():
    """The cost warning before a run reads the stored benchmark; a CPU-minute budget ends a run before its map cap."""
    import pytest

    from spt.recipes import make_config
    from spt.runs.plan import estimate_training_hours
    capped = make_config("nav", 50, "cpu", overrides=dict(budget_minutes=0.0))
    hours = estimate_training_hours(capped)
    if hours is None:
        pytest.skip("no stored planner benchmark for nav M=50 here")
    assert hours > 1  # 20 000 M=50 maps at the benchmark's few maps/s
    assert estimate_training_hours(make_config("nav", 50, "cpu", overrides=dict(budget_minutes=29.0))) == 29.0 / 60
