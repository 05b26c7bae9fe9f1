"""One name per configuration: what a run is called, and old names that still resolve after a rename."""
import json

import pytest

from spt.config import TrainConfig, field_defaults
from spt.data.datasets import DataConfig
from spt.recipes import make_config
from spt.errors import SPTError
from spt.store import ROOT, RunStore, read_json, write_json
from spt.store.aliases import current_name, load_aliases, rename_store


def test_equal_configurations_hash_alike_however_written():
    assert make_config(overrides={"budget_minutes": 19}).run_name == make_config(overrides={"budget_minutes": 19.0}).run_name
    assert make_config(overrides=["budget_minutes=19"]).run_name == make_config(overrides={"budget_minutes": 19.0}).run_name
    # the recipe label is provenance: local_l1 with the detour output and two heads is detour_2head
    assert make_config(overrides={"recipe": "local_l1", "output_scale": "goal_l1", "heads": 2}).run_name == \
        make_config(overrides={"recipe": "detour_2head"}).run_name
    assert make_config(overrides={"lr": 0.1}).run_name != make_config().run_name


def test_a_field_at_its_default_does_not_name_the_run():
    base = make_config()
    assert set(base.identity()) == {k for k, v in base.to_dict().items()
                                    if k != "recipe" and v != field_defaults()[k]}
    assert "recipe" not in base.identity()


def test_the_data_is_nested_once_and_reads_flat():
    cfg = make_config("nav", 30, "smoke", overrides={"data_seed": 3})
    assert isinstance(cfg.data, DataConfig) and (cfg.data.map_size, cfg.data.seed) == (30, 3)
    assert (cfg.map_size, cfg.data_seed) == (30, 3)  # the flat vocabulary of overrides and stored configs
    flat = cfg.to_dict()
    assert "data" not in flat and flat["data_seed"] == 3 and TrainConfig.from_dict(flat) == cfg
    assert cfg.replace(map_size=15).data.map_size == 15 and cfg.replace(map_size=15).run_name != cfg.run_name
    with pytest.raises(SPTError, match="unknown config key 'mapsize'"):
        TrainConfig.from_dict({**flat, "mapsize": 15})
    with pytest.raises(SPTError, match="'map_size' expects int"):
        cfg.replace(map_size="big")
    with pytest.raises(AttributeError):
        cfg.no_such_field


def test_every_committed_run_is_stored_under_its_configuration_name():
    # a changed default, or a changed naming rule, would orphan these; replicates of one configuration carry the
    # commit of their code after a dot
    for path in (ROOT / "data" / "runs").glob("*/run.json"):
        if path.parent.name.startswith("."):
            continue  # a retrain in progress (.retrain-NAME), not a stored run
        rec = read_json(path)
        name = TrainConfig.from_dict(rec["config"]).run_name
        assert path.parent.name in (name, f"{name}.{(rec.get('git_commit') or 'nocommit')[:7]}"), path
        assert rec["name"] == path.parent.name


def test_old_names_of_committed_runs_still_resolve():
    store = RunStore()
    aliases = load_aliases(store.root)
    assert aliases, "the store has an alias table"
    old, new = "spt-nav15-cpu-" "ce1010e6f3ae", make_config("nav", 15, "cpu").run_name
    assert aliases[old] == new
    assert store.resolve(old).name == new
    assert store.record_by_name(old)["name"] == new
    assert store.checkpoint(old) == store.root / new / "best.pt"


def _store_run(root, cfg, commit="abc1234def", name=None):
    folder = root / (name or cfg.run_name)
    folder.mkdir(parents=True)
    write_json(folder / "run.json", dict(name=folder.name, status="complete", config=cfg.to_dict(), git_commit=commit))
    return folder.name


def test_rename_store_renames_children_aliases_and_text(tmp_path):
    root = tmp_path / "runs"
    parent = make_config("nav", 15, "cpu")
    child = make_config("nav", 30, "cpu", overrides={"init_from": "spt-nav15-cpu-000000000000"})
    _store_run(root, parent, name="spt-nav15-cpu-000000000000")
    _store_run(root, child, name="spt-nav30-cpu-111111111111")
    notes = tmp_path / "sweeps"
    notes.mkdir()
    (notes / "s.csv").write_text("label,run\na,spt-nav30-cpu-111111111111\n")
    plan = rename_store(root, text_folders=(notes,))
    assert plan["spt-nav15-cpu-000000000000"] == parent.run_name
    renamed_child = read_json(root / plan["spt-nav30-cpu-111111111111"] / "run.json")
    assert renamed_child["config"]["init_from"] == parent.run_name
    assert TrainConfig.from_dict(renamed_child["config"]).run_name == renamed_child["name"]
    assert plan["spt-nav30-cpu-111111111111"] in (notes / "s.csv").read_text()
    assert current_name(root, "spt-nav30-cpu-111111111111") == renamed_child["name"]
    assert rename_store(root) == {}  # once only


def test_replicates_of_one_configuration_keep_both(tmp_path):
    root = tmp_path / "runs"
    _store_run(root, make_config(overrides={"recipe": "local_l1", "output_scale": "goal_l1", "heads": 2}), name="spt-nav15-cpu-aaaaaaaaaaaa",
               commit="0000000")
    _store_run(root, make_config(overrides={"recipe": "detour_2head"}), name="spt-nav15-cpu-bbbbbbbbbbbb",
               commit="1111111")
    plan = rename_store(root)
    assert sorted(plan.values()) == sorted([make_config().run_name, make_config().run_name + ".0000000"]) or \
        sorted(plan.values()) == sorted([make_config().run_name, make_config().run_name + ".1111111"])
    assert len({p.name for p in root.iterdir() if p.is_dir()}) == 2


def test_a_damaged_alias_table_is_a_clear_error(tmp_path):
    (tmp_path / "aliases.json").write_text(json.dumps({"spt-nav15-cpu-000000000000": 1}))
    with pytest.raises(SPTError, match="not an alias table"):
        load_aliases(tmp_path)
