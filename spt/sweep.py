"""Sweeps: a YAML file of parameter points, run through the trainer or a chapter, collected as CSV.

Trainer sweep::

    train: {task: nav, map_size: 15, profile: cpu}     # also model, seed
    points:
      - {recipe: paper, num_train: 20000, epochs: 2}   # TrainConfig overrides
      - {recipe: fast, num_train: 20000, epochs: 2}

Chapter sweep (each point becomes papermill parameters)::

    chapter: models
    profile: smoke
    points: [{MAP_SIZE: 15}, {MAP_SIZE: 30}]
"""
from __future__ import annotations

from pathlib import Path

import pandas as pd
import yaml

from .errors import SPTError

IDENTITY = ("task", "map_size", "profile", "model", "seed")


def load_spec(path) -> dict:
    path = Path(path)
    if not path.is_file():
        raise SPTError(f"sweep file not found: {path}")
    try:
        spec = yaml.safe_load(path.read_text())
    except yaml.YAMLError as e:
        raise SPTError(f"{path}: not valid YAML ({e.__class__.__name__})") from None
    if not isinstance(spec, dict) or not isinstance(spec.get("points"), list) or not spec["points"]:
        raise SPTError(f"{path}: a sweep needs a non-empty list 'points'")
    unknown = set(spec) - {"train", "chapter", "profile", "points", "name"}
    if unknown or ("train" in spec) == ("chapter" in spec):
        raise SPTError(f"{path}: a sweep has exactly one of 'train' or 'chapter' (unknown keys: {sorted(unknown)})")
    if not all(isinstance(p, dict) for p in spec["points"]):
        raise SPTError(f"{path}: every point must be a mapping of parameter names to values")
    spec.setdefault("name", path.stem)
    return spec


def run_sweep(path, progress: bool = True) -> Path:
    """Run every point (stored runs are reused) and write ``data/sweeps/<name>.csv``."""
    from .runs import data_dir
    spec = load_spec(path)
    rows = []
    if "train" in spec:
        from .config import make_config
        from .train import train
        base = dict(spec["train"])
        bad = set(base) - set(IDENTITY)
        if bad:
            raise SPTError(f"'train' takes {', '.join(IDENTITY)}; put {sorted(bad)} in the points")
        configs = [make_config(**{**dict(task="nav", map_size=15, profile="cpu", model="spt", seed=0), **base,
                                  **{k: p[k] for k in IDENTITY if k in p}},
                               overrides={k: v for k, v in p.items() if k not in IDENTITY}) for p in spec["points"]]
        for p, cfg in zip(spec["points"], configs):  # all configs checked before anything trains
            rec = train(cfg, progress=progress)
            rows.append(dict(p, run=rec["name"], status=rec["status"], train_seconds=rec.get("train_seconds"),
                             **(rec.get("metrics") or {})))
    else:
        from .book import BOOK, execute_chapter
        for i, p in enumerate(spec["points"]):
            params = dict(PROFILE=spec.get("profile", "cpu"), **p)
            out = execute_chapter(spec["chapter"], params, BOOK / "_sweeps" / spec["name"] / f"{spec['chapter']}-{i}.ipynb")
            rows.append(dict(params, notebook=str(out)))
    out = data_dir() / "sweeps" / f"{spec['name']}.csv"
    out.parent.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(rows).to_csv(out, index=False)
    return out


def load_results(name: str):
    """The collected CSV of sweep ``name`` (``data/sweeps/<name>.csv``), or None if it has not run."""
    from .runs import data_dir
    path = data_dir() / "sweeps" / f"{name}.csv"
    return pd.read_csv(path) if path.is_file() else None
