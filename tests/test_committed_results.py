"""The committed run store holds every Table 1 cell of the cpu profile, trained with the config the code gives it.

If this fails after a change to the cpu profile's sizing, re-train the changed cells (`make table1`)
and commit their runs: the book must not render results of a config the code no longer produces.
"""
import json

import pytest

from spt.config import TrainConfig
from spt.recipes import make_config
from spt.paper import SETTINGS
from spt.store import ROOT

CELLS = [(m, t, M) for m in ("spt", "vin", "gppn") for t, M in SETTINGS]


def tracked(pattern: str) -> list:
    """The committed files matching ``pattern`` (git's pathspec), as paths under ROOT; none outside a git checkout."""
    import subprocess
    out = subprocess.run(["git", "ls-files", pattern], cwd=ROOT, capture_output=True, text=True)
    return [ROOT / p for p in out.stdout.split()] if out.returncode == 0 else []


@pytest.mark.parametrize("model,task,size", CELLS)
def test_table1_cell_is_committed_and_matches_its_config(model, task, size):
    cfg = make_config(task, size, "cpu", model)
    path = ROOT / "data" / "runs" / cfg.run_name / "run.json"
    assert path.is_file(), f"{cfg.run_name} is not in the committed run store"
    rec = json.loads(path.read_text())
    assert rec["status"] == "complete"
    assert TrainConfig.from_dict(rec["config"]) == cfg
    assert set(rec["data"]) == {"train", "val", "test"} and all(len(h) == 64 for h in rec["data"].values())
    assert rec["metrics"]["num_maps"] == rec["data_sizes"]["test"]
    if cfg.init_from:  # a fine-tuned cell's parent is committed with its weights
        assert (ROOT / "data" / "runs" / cfg.init_from / "best.pt").is_file()


def test_committed_peer_scores_are_used_without_the_checkpoints(tmp_path):
    from spt.evaluation.scoring import peer_score
    rec = peer_score("nav", 15, "cpu", peer_dir=tmp_path)  # an empty folder: no checkpoint files
    assert rec is not None and 90 < rec["metrics"]["action_accuracy"] <= 100
    assert peer_score("nav", 50, "cpu", peer_dir=tmp_path) is None  # no checkpoint was released for M=50


def test_every_committed_run_was_made_from_a_clean_tree():
    """Committed results come from a committed, clean tree: no run record in the store says otherwise."""
    dirty = [p.parent.name for p in tracked("data/runs/*/run.json") if json.loads(p.read_text()).get("git_dirty")]
    assert not dirty, f"runs made from a modified tree: {', '.join(dirty)} (retrain them from a clean checkout)"


def test_every_committed_sweep_csv_names_stored_runs():
    """A sweep's CSV is its manifest: every run it names resolves in the store (a name from before a rename through
    the alias table), so a change to a profile or a recipe never orphans a stored result."""
    import pandas as pd

    from spt.store import RunStore
    store, missing = RunStore(), []
    for csv in sorted((ROOT / "data" / "sweeps").glob("*.csv")):
        frame = pd.read_csv(csv)
        if "run" not in frame or "status" not in frame:
            continue
        for name, status in zip(frame["run"], frame["status"]):
            if isinstance(name, str) and status in ("complete", "diverged") and store.record_by_name(name) is None:
                missing.append(f"{csv.name}: {name}")
    assert not missing, "sweep CSVs naming runs the store lacks: " + "; ".join(missing[:5])


def test_no_committed_fine_tune_started_from_an_older_version_of_its_parent():
    """A parent retrained after its fine-tune leaves the fine-tune's result about weights the store no longer
    holds: every committed fine-tune whose record names its parent's checkpoint started from the committed one."""
    from spt.store import RunStore
    store = RunStore(ROOT / "data" / "runs")
    names = [p.parent.name for p in tracked("data/runs/*/run.json")]
    changed = [n for n in names if (rec := store.run(n)) is not None and rec.parent_changed(store)]
    assert not changed, f"fine-tunes whose parent was retrained since: {', '.join(changed)} (retrain them)"


def test_the_lab_notebook_indexes_every_sweep_and_every_run(tmp_path):
    from spt.report.manifests import sweep_index, write_runs_csv
    from spt.runs.sweep import SWEEPS
    import pandas as pd
    index = sweep_index()
    files = sorted(p.stem for p in SWEEPS.glob("*.yaml")) + sorted(p.stem for p in (SWEEPS / "archive").glob("*.yaml"))
    assert list(index["sweep"]) == files and index["question"].str.len().gt(10).all()
    stored = index[index["runs stored"] > 0]
    assert all((ROOT / csv).is_file() for csv in stored["CSV"] if csv.startswith("data/"))  # links its manifest
    assert set(index["CSV"][~index["CSV"].str.startswith("data/")]) <= {"written when the sweep ends", "not run"}
    assert (index["runs stored"] <= index["points"]).all()
    n = write_runs_csv(tmp_path / "runs.csv")
    runs = pd.read_csv(tmp_path / "runs.csv")
    assert n == len(runs) == len(list((ROOT / "data" / "runs").glob("*-cpu-*/run.json"))) and runs["name"].is_unique


def test_each_claims_cost_counts_a_run_shared_by_two_sweeps_once():
    from spt.report.effort import CLAIM_SWEEPS, claim_costs
    from spt.runs.sweep import SWEEPS, sweep_point_records
    costs = claim_costs().set_index("claim")
    assert list(costs.index) == list(CLAIM_SWEEPS) and (costs["CPU-hours"] > 0).all()
    assert all((SWEEPS / f"{n}.yaml").is_file() for names in CLAIM_SWEEPS.values() for n in names)
    # protocol_nav15's baseline runs are the tuning sweeps' own: the claim counts fewer runs than its sweeps list
    per_sweep = sum(sum(1 for *_, rec in sweep_point_records(SWEEPS / f"{n}.yaml") if rec and rec.get("status") ==
                        "complete") for n in CLAIM_SWEEPS[costs.index[0]])
    assert 0 < costs.iloc[0]["runs stored"] < per_sweep


def test_a_skipped_sweep_keeps_its_stored_runs_in_the_cost_and_plans_none():
    from spt.report.effort import CLAIM_SWEEPS, claim_costs
    from spt.runs.sweep import SWEEPS, sweep_point_records
    claim, names = next((c, n) for c, n in CLAIM_SWEEPS.items() if "mapper_regimes" in n)
    unrun = {run for *_, run, rec in sweep_point_records(SWEEPS / "mapper_regimes.yaml")
             if not (rec and rec.get("status") in ("complete", "diverged"))}
    full, skipped = (claim_costs(skip=s).set_index("claim").loc[claim] for s in ((), ["mapper_regimes"]))
    assert skipped["runs stored"] == full["runs stored"] and skipped["CPU-hours"] == full["CPU-hours"]
    others = set()
    for name in (n for n in names if n != "mapper_regimes"):
        others |= {run for *_, run, rec in sweep_point_records(SWEEPS / f"{name}.yaml")
                   if not (rec and rec.get("status") in ("complete", "diverged"))}
    assert full["runs still planned"] - skipped["runs still planned"] == len(unrun - others)


def test_every_committed_unfinished_run_can_resume_from_its_state():
    """An unfinished run's ``state.pt`` reads back as plain data (``weights_only``), with what resuming needs: a state
    the loader refuses would make the next sitting train that run again from the start."""
    from spt.fileio import load_torch
    for path in tracked("data/runs/*/state.pt"):
        state = load_torch(path)  # SPTError naming the file if it asks for more than data
        assert {"model", "optimizer", "step", "history", "torch_rng"} <= set(state), path.parent.name
        record = json.loads((path.parent / "run.json").read_text())
        assert record["status"] != "complete", f"{path.parent.name}: a complete run keeps no state.pt"


def test_what_remains_names_each_unfinished_sweep_once_with_its_counts_and_leaves_out_the_skipped():
    from spt.report.effort import CLAIM_SWEEPS, remaining_md, unfinished_sweeps
    from spt.runs.sweep import SWEEPS, sweep_point_records
    todo = unfinished_sweeps()
    assert todo["sweep"].is_unique and set(todo["sweep"]) <= {n for names in CLAIM_SWEEPS.values() for n in names}
    for _, row in todo.iterrows():
        records = [rec for *_, rec in sweep_point_records(SWEEPS / f"{row['sweep']}.yaml")]
        done = sum(1 for rec in records if rec and rec.get("status") in ("complete", "diverged"))  # finished
        assert row["runs stored"] == done < row["runs planned"]
        budgets = [cfg.budget_minutes for _, cfg, _, rec in sweep_point_records(SWEEPS / f"{row['sweep']}.yaml")
                   if not (rec and rec.get("status") in ("complete", "diverged"))]
        if all(budgets):  # a budgeted sweep: what is left is at most its unfinished runs' budgets, in CPU-hours
            assert 0 < row["CPU-hours left"] <= sum(budgets) / 60 + 0.05
            assert row["CPU-hours left"] / 2 - 0.05 <= row["hours with 2 workers"] <= row["CPU-hours left"]
            assert f"about {row['CPU-hours left']:g} CPU-hours left" in remaining_md()
    assert "`protocol_nav15`" not in remaining_md()  # complete: not named
    if len(todo):
        first = todo.iloc[0]["sweep"]
        assert f"`{first}`" in remaining_md() and f"`{first}`" not in remaining_md(skip=[first])


CHECKPOINTS_SINCE = "2026-12-21"  # README, "Re-scoring the evidence": from then on every run's best.pt is committed


def test_every_run_finished_since_the_checkpoint_policy_has_its_checkpoint_committed():
    committed = {p.parent.name for p in tracked("data/runs/*/best.pt")}
    if not committed:
        pytest.skip("not a git checkout")
    late = []
    for path in tracked("data/runs/*/run.json"):
        rec = json.loads(path.read_text())
        if rec.get("status") == "complete" and (rec.get("finished_at") or "") >= CHECKPOINTS_SINCE:
            late.append(rec["name"])
    missing = sorted(n for n in late if n not in committed)
    assert late and not missing, f"{len(missing)} runs finished since {CHECKPOINTS_SINCE} without a committed best.pt: {missing[:5]}"


def test_the_protocol_status_names_every_protocol_sweep_as_finished_or_with_its_counts():
    import re
    from spt.report.effort import PROTOCOL_SWEEPS, protocol_status_md, unfinished_sweeps
    make = (ROOT / "Makefile").read_text()
    assert tuple(re.search(r"^PROTOCOL_SWEEPS := (.*)$", make, re.M).group(1).split()) == PROTOCOL_SWEEPS
    text, todo = protocol_status_md(), unfinished_sweeps().set_index("sweep")
    for name in PROTOCOL_SWEEPS:
        if name in todo.index:
            row = todo.loc[name]
            assert f"`{name}` ({row['runs stored']} of {row['runs planned']} runs stored)" in text
        else:
            assert f"`{name}`" in text.split("finished")[0] and f"`{name}` (" not in text
