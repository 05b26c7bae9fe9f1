"""Re-scoring the evidence: every committed checkpoint against its stored result.

For a run, ``verify_run`` regenerates its test split from the data configuration stored in ``run.json``, checks
the split's SHA-256 against the one stored there, scores the run's ``best.pt`` on it and compares every stored
test metric with the new score (a mapper through its frozen planner, on the test views and fixed view positions it
was scored with: ``spt.training.mapper_train.rescore_mapper``). ``spt verify`` prints one row per run and metric,
each run's rows as soon as it is re-scored, and exits non-zero on any disagreement; ``--sweep`` takes the complete
runs of a sweep, the evidence behind a claim.
"""
from __future__ import annotations

import math
import subprocess

from spt.config import TrainConfig
from spt.data.datasets import load_or_make_splits
from spt.errors import SPTError
from spt.fileio import ROOT, data_dir
from spt.models.inference import load_run_model
from spt.training.loop import evaluate_split
from spt.training.mapper_train import rescore_mapper
from spt.store import RunStore
from spt.runs.plan import table1_configs
from spt.runs.sweep import sweep_point_records

COMPARED = ("action_accuracy", "hard_action_accuracy", "pct_opt", "pct_suc", "mse", "repro_accuracy",
            "hard_cell_share", "num_maps", "num_cells", "test_loss", "map_accuracy", "obstacle_iou")
TOLERANCE = 1e-6  # the same checkpoint on the same maps gives the same score to float rounding


def committed_checkpoints(store: RunStore) -> list[str]:
    """Names of the runs whose ``best.pt`` is tracked by git in this checkout (every stored one outside git)."""
    try:
        out = subprocess.run(["git", "ls-files", "--", str(store.root / "*" / "best.pt")], cwd=ROOT,
                             capture_output=True, text=True, timeout=30, check=True).stdout.split()
    except (OSError, subprocess.SubprocessError):
        return sorted(p.parent.name for p in store.root.glob("*/best.pt"))
    return sorted({p.split("/")[-2] for p in out})


def headline_runs() -> list[str]:
    """The runs behind the book's headline cells: the cpu profile's Table 1 SPT cells."""
    return [c.run_name for c in table1_configs("cpu", models=("spt",))]


def verify_run(name: str, store: RunStore | None = None) -> list[dict]:
    """One row per compared metric of run ``name``: stored, re-scored, agrees. The split's hash is a row too."""
    store = store or RunStore()
    rec = store.record_by_name(name)
    if rec is None:
        raise SPTError(f"no run named {name!r} in {store.root}")
    if rec["status"] != "complete":
        raise SPTError(f"run {name} is {rec['status']}, not complete: nothing to verify")
    cfg = TrainConfig.from_dict(rec["config"])
    folder = store.checkpoint(name).parent
    if not (folder / "best.pt").is_file():
        raise SPTError(f"run {name} has no best.pt checkpoint in this repository: not re-scorable")
    test = load_or_make_splits(cfg.data, root=data_dir() / "datasets", progress=False)["test"]
    stored_sha = (rec.get("data") or {}).get("test")
    rows = [dict(run=name, metric="test split sha256", stored=(stored_sha or "")[:12], rescored=test.sha256[:12],
                 agrees=stored_sha == test.sha256)]
    if cfg.model == "mapper":  # its test views (rendered once, then cached), the frozen planner, fixed positions
        test_loss, metrics = rescore_mapper(cfg, folder, test)
    else:
        test_loss, metrics = evaluate_split(load_run_model(folder), test, cfg, "cpu")
    now = dict(metrics, test_loss=test_loss)
    stored = rec.get("metrics") or {}
    for key in COMPARED:
        if key not in stored or key not in now:
            continue
        a, b = stored[key], now[key]
        same = (a is None and b is None) or (a is not None and b is not None and (
            (math.isnan(a) and math.isnan(b)) or abs(a - b) <= TOLERANCE * max(1.0, abs(a))))
        rows.append(dict(run=name, metric=key, stored=a, rescored=b, agrees=bool(same)))
    return rows


def verify_or_say_why(name: str, store: RunStore | None = None) -> list[dict]:
    """``verify_run``'s rows; a run that cannot be re-scored is one row that does not agree, saying why."""
    try:
        return verify_run(name, store)
    except SPTError as e:
        return [dict(run=name, metric="re-scorable", stored="yes", rescored=str(e), agrees=False)]


def sweep_runs(path, store: RunStore | None = None) -> tuple[list[str], int]:
    """The complete runs of the sweep at ``path`` (in its seed-by-seed order, each once) and how many of its runs
    are not complete yet."""
    store = store or RunStore()
    records = {run: rec for _, _, run, rec in sweep_point_records(path, store)}
    done = [run for run, rec in records.items() if rec and rec.get("status") == "complete"]
    return done, len(records) - len(done)


def _show(v) -> str:
    return f"{v:.6g}" if isinstance(v, float) else str(v)


def header_line(width: int) -> str:
    return f"{'run':<{width}}  {'metric':<22}{'stored':>16}{'re-scored':>16}  agrees"


def row_line(r: dict, width: int) -> str:
    return (f"{r['run']:<{width}}  {r['metric']:<22}{_show(r['stored']):>16}{_show(r['rescored']):>16}  "
            f"{'yes' if r['agrees'] else 'NO'}")


def summary_line(rows: list[dict]) -> str:
    bad = sorted({r["run"] for r in rows if not r["agrees"]})
    runs = len({r["run"] for r in rows})
    return f"{runs - len(bad)} of {runs} runs agree" + (f"; disagreeing: {', '.join(bad)}" if bad else "")
