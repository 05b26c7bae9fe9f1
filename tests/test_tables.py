"""The tables the book renders, on a store of tiny runs: every metric per setting, the other runs, the
score cache and a forced retrain."""
import json

import pytest

from spt.recipes import make_config
from spt.evaluation.scoring import score
from spt.store import eval_folder, RunStore
from spt.report.tables import metrics_table, other_runs
from spt.training.train import train
from helpers import TINY_MODEL

TINY = dict(TINY_MODEL, epochs=1, hidden=8, q_channels=4)


@pytest.fixture
def store(tmp_data, monkeypatch):
    import spt.recipes as C
    # a tiny "smoke" Table 1 cell at nav M=7: the profile's defaults, shrunk
    monkeypatch.setitem(C.PROFILE_PER_SETTING, ("smoke", "spt", "nav", 7), dict(TINY))
    monkeypatch.setitem(C.DATA_PER_SETTING, ("smoke", "nav", 7), dict(num_train=48, num_val=16, num_test=16))
    return RunStore(tmp_data / "runs")


def test_metrics_table_has_our_run_the_sanity_rows_and_marks_missing_planners(store):
    rec = train(make_config("nav", 7, "smoke"), store, progress=False, wandb_mode="disabled")
    df = metrics_table("nav", 7, "smoke", models=("spt", "vin"), peer=False, store=store)
    assert df.loc["SPT (ours, smoke)", "action_accuracy"] == round(rec["metrics"]["action_accuracy"], 2)
    assert (df.loc["VIN (ours, smoke)"] == "not run").all()
    assert df.loc["Oracle (true distances)", "action_accuracy"] == 100.0
    assert 30 < df.loc["Chance: random valid action", "action_accuracy"] < 70
    assert df.loc["Chance: random valid action", "mse"] == "n/a"  # action scores have no distances


def test_other_runs_lists_what_differs_from_the_table1_cell(store):
    train(make_config("nav", 7, "smoke"), store, progress=False, wandb_mode="disabled")
    train(make_config("nav", 7, "smoke", overrides=dict(TINY, lr=0.004)), store, progress=False, wandb_mode="disabled")
    df = other_runs("smoke", store=store)
    assert len(df) == 1 and df["differs from the Table 1 cell in"].iloc[0] == "lr=0.004"


def test_the_score_cache_is_reused_and_force_rescores(tmp_data):
    first = score("euclidean", "nav", 7, "smoke")
    path = next(eval_folder().glob("euclidean-nav7-*.json"))
    rec = json.loads(path.read_text())
    rec["metrics"]["action_accuracy"] = -1.0  # what a stale cache would hold
    path.write_text(json.dumps(rec))
    assert score("euclidean", "nav", 7, "smoke")["metrics"]["action_accuracy"] == -1.0
    again = score("euclidean", "nav", 7, "smoke", force=True)
    assert again["metrics"]["action_accuracy"] == first["metrics"]["action_accuracy"]
    assert "ci95" in again["metrics"]


def test_a_forced_retrain_replaces_the_stored_run_only_when_complete(store):
    cfg = make_config("nav", 7, "smoke")
    old = train(cfg, store, progress=False, wandb_mode="disabled")
    new = train(cfg, store, force=True, progress=False, wandb_mode="disabled")
    assert new["status"] == "complete" and new["name"] == old["name"]
    assert not list(store.root.glob(".retrain-*")) and not list(store.root.glob(".old-*"))


def test_sanity_table_scores_any_task(tmp_data):
    from spt.report.tables import sanity_table
    t = sanity_table("maze", 7, "smoke")
    assert list(t["predictor"])[0] == "Oracle (true distances)" and t["action %"].iloc[0] == 100.0
    assert (t["action %"] > 30).all() and t.loc[t.predictor.str.startswith("Euclidean"), "hard-cell %"].iloc[0] == 0.0


def test_recipe_label_names_only_the_fields_a_run_changed_in_its_recipe():
    from types import SimpleNamespace

    from spt.recipes import make_config
    from spt.report.tables import recipe_label
    plain = SimpleNamespace(config=make_config("nav", 15, "cpu", overrides=dict(recipe="local")))
    assert recipe_label(plain) == "local"
    changed = SimpleNamespace(config=make_config("nav", 15, "cpu", overrides=dict(recipe="local", attn_bias="alibi_l1")))
    assert recipe_label(changed) == "local (attn_bias=alibi_l1)"
    # a stored run of a history recipe reads back under its label
    history = make_config("nav", 15, "cpu", overrides=dict(recipe="local", attn_bias="alibi_l1",
                                                            heads=2)).replace(recipe="local2")
    assert recipe_label(SimpleNamespace(config=history)) == "local2"


def test_whole_number_columns_render_without_decimals():
    import pandas as pd

    from spt.report.glue import table_html
    html = table_html(pd.DataFrame({"maps": [1000.0, 500.0], "accuracy": [99.5, 97.25]}))
    assert ">1000<" in html and ">500<" in html and "1000.00" not in html and ">99.50<" in html


def test_column_headers_read_as_words():
    import pandas as pd

    from spt.report.glue import table_html
    html = table_html(pd.DataFrame({"hard_action_accuracy": [90.5], "train_minutes": [3.25], "some_field": [1.5]}))
    import re
    headers = re.findall(r"<th [^>]*>([^<]*)</th>", html)
    assert headers == ["hard-cell %", "training minutes", "some field"]


def test_a_long_name_in_a_table_cell_may_break_but_reads_the_same():
    import re

    import pandas as pd
    from spt.report.glue import table_html
    html = table_html(pd.DataFrame({"CSV": ["data/sweeps/tune_baselines_nav15.csv"], "link": ['<a href="x_y">x</a>']}))
    assert "data/<wbr>sweeps/<wbr>tune_<wbr>baselines_<wbr>nav15.csv" in html
    assert '<a href="x_y">' in html  # a cell that is already HTML is left alone
    cells = [re.sub(r"<[^>]+>", "", c) for c in re.findall(r"<td[^>]*>(.*?)</td>", html)]
    assert cells[0].strip() == "data/sweeps/tune_baselines_nav15.csv"
