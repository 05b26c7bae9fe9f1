"""The result stores beside the run store: evaluations (``data/evals``), benchmarks (``data/bench``) and
sweep tables (``data/sweeps``). Each is small JSON or CSV, committed, and written with the code version."""
from __future__ import annotations

import os
import platform
from pathlib import Path
from typing import Callable

from spt.fileio import ROOT, atomic_write, data_dir, read_json, write_json
from spt.store.runs import code_version
import torch


def eval_folder() -> Path:
    """The evaluation store: scores of predictors and runs on test splits, and the analyses built on them."""
    return data_dir() / "evals"


def sweep_folder() -> Path:
    """Where each sweep's CSV (one row per point) is kept."""
    return data_dir() / "sweeps"


def cached_json(path, compute: Callable[[], dict], current: Callable[[dict], bool] = lambda rec: True,
                force: bool = False) -> dict:
    """The JSON record at ``path`` while ``current(record)`` holds; otherwise ``compute()``'s record, stored
    there with the code version and returned. ``force`` recomputes whatever is stored."""
    path = Path(path)
    if path.is_file() and not force:
        rec = read_json(path)
        if current(rec):
            return rec
    rec = dict(compute(), **code_version())
    write_json(path, rec)
    return rec


def write_if_changed(df, path: Path) -> bool:
    """Write a table's CSV only when its text changes (a re-run of a finished sweep leaves the tree clean)."""
    text = df.to_csv(index=False)
    path = Path(path)
    if path.is_file() and path.read_text() == text:
        return False
    atomic_write(path, lambda f: f.write(text.encode()))
    return True


def save_bench(what: str, out) -> None:
    """Store a benchmark result with the machine and code it ran on (``data/bench/<what>.json``)."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next((ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name")), cpu)
    except OSError:
        pass
    write_json(data_dir() / "bench" / f"{what}.json",
               dict(result=out, cpu=cpu, cores=os.cpu_count(), cuda=torch.cuda.is_available(), **code_version()))


def load_bench(what: str):
    """The stored benchmark (flattened for display), or None."""
    path = data_dir() / "bench" / f"{what}.json"
    if not path.is_file():  # the committed measurement, when $SPT_DATA points elsewhere
        path = ROOT / "data" / "bench" / f"{what}.json"
    if not path.is_file():
        return None
    rec = read_json(path)
    res = rec.pop("result")
    return dict(res, **rec) if isinstance(res, dict) else dict(rows=res, **rec)
