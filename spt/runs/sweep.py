"""Sweeps: a YAML file of parameter points, run through the trainer or a chapter, collected as CSV.

Trainer sweep::

    train: {task: nav, map_size: 15, profile: cpu}     # also model, seed
    points:
      - {recipe: paper, num_train: 20000, epochs: 2}   # TrainConfig overrides
      - {recipe: fast, num_train: 20000, epochs: 2, label: "our recipe"}   # label: kept in the CSV only

Chapter sweep (each point becomes papermill parameters)::

    chapter: models
    profile: smoke
    points: [{MAP_SIZE: 15}, {MAP_SIZE: 30}]

A point may start from another point of the same sweep (a curriculum)::

      - {label: small first, map_size: 8, budget_minutes: 6}
      - {label: then M=15, init_from: {point: small first}, budget_minutes: 14}

``init_from: {point: LABEL}`` names the run of the point labelled LABEL with the same seed; the executor trains it
first.
"""
from __future__ import annotations

from fnmatch import fnmatchcase
from pathlib import Path

import pandas as pd
import yaml

from spt.errors import SPTError
from spt.fileio import ROOT
from spt.names import check_name
from spt.config import TrainConfig, coerce
from spt.recipes import make_config
from spt.store import FINISHED, RunStore, sweep_folder, write_if_changed
from spt.evaluation.metrics import t_half_width
import subprocess
from spt.runs.executor import run_configs
from spt.runs.plan import plan_text, sweep_plan

SWEEPS = ROOT / "sweeps"  # the project's sweep files; sweeps/archive/ holds the recipe search

IDENTITY = ("task", "map_size", "profile", "model", "seed")
LABEL = "label"  # a point's optional description: kept in the CSV, not passed to the trainer
SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml's safe loader where PyYAML has it: ~10x faster


def load_spec(path) -> dict:
    path = Path(path)
    if not path.is_file():
        raise SPTError(f"sweep file not found: {path}")
    try:
        spec = yaml.load(path.read_text(), Loader=SAFE_LOADER)
    except yaml.YAMLError as e:
        raise SPTError(f"{path}: not valid YAML ({e.__class__.__name__})") from None
    if not isinstance(spec, dict) or not isinstance(spec.get("points"), list) or not spec["points"]:
        raise SPTError(f"{path}: a sweep needs a non-empty list 'points'")
    unknown = set(spec) - {"train", "chapter", "profile", "points", "name", "seeds"}
    if unknown or ("train" in spec) == ("chapter" in spec):
        raise SPTError(f"{path}: a sweep has exactly one of 'train' or 'chapter' (unknown keys: {sorted(unknown)})")
    if not all(isinstance(p, dict) for p in spec["points"]):
        raise SPTError(f"{path}: every point must be a mapping of parameter names to values")
    spec.setdefault("name", path.stem)
    check_name(f"{path}: sweep name", spec["name"])
    labels = [p[LABEL] for p in spec["points"] if LABEL in p]
    if not all(isinstance(x, (str, int, float)) and not isinstance(x, bool) for x in labels):
        raise SPTError(f"{path}: a point's label must be text, got {next(x for x in labels if not isinstance(x, (str, int, float)) or isinstance(x, bool))!r}")
    seeds = spec.pop("seeds", None)
    if seeds is not None:  # every point once per seed
        if not isinstance(seeds, list) or not seeds or not all(isinstance(x, int) for x in seeds):
            raise SPTError(f"{path}: 'seeds' must be a non-empty list of integers")
        if any("seed" in p for p in spec["points"]):
            raise SPTError(f"{path}: give seeds either in 'seeds' or in the points, not both")
        spec["points"] = [dict(p, seed=x) for p in spec["points"] for x in seeds]
    seen = set()
    for p in spec["points"]:
        key = (p.get(LABEL), p.get("seed"))
        if LABEL in p and key in seen:
            raise SPTError(f"{path}: the label {p[LABEL]!r} is given to two points"
                           + (f" with seed {p['seed']}" if "seed" in p else "") + " (labels name points: make each unique)")
        seen.add(key)
    return spec


RESULT_COLUMNS = ("run", "status", "train_seconds", "cpu_seconds", "action_accuracy", "hard_action_accuracy", "pct_opt", "pct_suc",
                  "mse", "test_loss", "val_action_accuracy", "val_hard_action_accuracy", "val_pct_opt", "val_loss")


def sweep_configs(spec: dict) -> list:
    """The TrainConfig of every point of a trainer sweep, all checked before anything trains."""
    if not isinstance(spec["train"], dict):
        raise SPTError(f"'train' must be a mapping of {', '.join(IDENTITY)}, got {spec['train']!r}")
    base = dict(spec["train"])
    bad = set(base) - set(IDENTITY)
    if bad:
        raise SPTError(f"'train' takes {', '.join(IDENTITY)}; put {sorted(bad)} in the points")
    made = {}  # (label, seed) -> run name, for points that start from another point
    configs = []
    for p in spec["points"]:
        overrides = {k: v for k, v in p.items() if k not in IDENTITY and k != LABEL}
        identity = {**dict(task="nav", map_size=15, profile="cpu", model="spt", seed=0), **base,
                    **{k: p[k] for k in IDENTITY if k in p}}
        identity = {k: coerce(k, v) for k, v in identity.items()}
        if isinstance(overrides.get("init_from"), dict):
            ref = overrides["init_from"]
            if not isinstance(ref.get("point"), (str, int, float)):
                raise SPTError(f"init_from {ref}: name an earlier point of this sweep as {{point: LABEL}}")
            key = (ref.get("point"), identity["seed"])
            if set(ref) != {"point"} or key not in made:
                raise SPTError(f"init_from {ref}: name an earlier point of this sweep as {{point: LABEL}} "
                               f"(labels so far: {sorted({k[0] for k in made})})")
            overrides["init_from"] = made[key]
        cfg = make_config(**identity, overrides=overrides)
        if LABEL in p:
            made[(p[LABEL], cfg.seed)] = cfg.run_name
        configs.append(cfg)
    return configs


def selected(spec: dict, configs: list, pattern: str) -> list:
    """The configs of the points whose label matches the shell pattern ``pattern``; an error naming the labels when
    none does."""
    chosen = [c for p, c in zip(spec["points"], configs) if fnmatchcase(str(p.get(LABEL, "")), pattern)]
    if not chosen:
        labels = sorted({str(p.get(LABEL, "")) for p in spec["points"]})
        raise SPTError(f"--points {pattern!r} matches no point's label (labels: {', '.join(labels[:6])}"
                       f"{', ...' if len(labels) > 6 else ''})")
    return chosen


def point_row(point: dict, rec: dict) -> dict:
    """One CSV row: the point's parameters, then its run's test metrics and best validation point."""
    m = rec.get("metrics") or {}
    best = (rec.get("best") or {}).get("step")
    val = next((h for h in rec.get("history") or [] if h["step"] == best), {})
    row = dict(point, run=rec["name"], status=rec["status"], train_seconds=rec.get("train_seconds"),
               cpu_seconds=rec.get("cpu_seconds"))
    if isinstance(point.get("init_from"), dict):  # a reference to another point: the CSV names the run it resolved to
        row["init_from"] = (rec.get("config") or {}).get("init_from", "")
    row.update({k: m.get(k) for k in RESULT_COLUMNS if k in m or k in ("action_accuracy",)})
    row.update({k: val.get(k) for k in ("val_action_accuracy", "val_hard_action_accuracy", "val_pct_opt", "val_loss")})
    return row


def results_frame(rows: list[dict], points: list[dict]) -> pd.DataFrame:
    """Rows in point order, columns in a fixed order: point keys as first written, then RESULT_COLUMNS."""
    keys = []
    for p in points:
        keys += [k for k in p if k not in keys]
    cols = keys + [c for c in RESULT_COLUMNS if any(c in r for r in rows)]
    cols += [k for k in dict.fromkeys(k for r in rows for k in r) if k not in cols]  # e.g. a chapter sweep's notebook
    return pd.DataFrame(rows).reindex(columns=cols)


def results_path(path, spec: dict, out=None) -> Path:
    """Where a sweep's CSV goes: ``out`` (a file, or a folder for ``<name>.csv``) when given; for the project's own
    sweep files (``sweeps/*.yaml``) the committed sweep store ``data/sweeps/<name>.csv``; for any other sweep file
    beside it (``<file>.csv``), so that a user's sweep never writes into the repository's records."""
    if out is not None:
        folder = Path(out).is_dir() or str(out).endswith("/")
        return Path(out) / f"{spec['name']}.csv" if folder else Path(out)
    path = Path(path).resolve()
    if path.parent in (SWEEPS.resolve(), (SWEEPS / "archive").resolve()):
        return sweep_folder() / f"{spec['name']}.csv"
    return path.with_suffix(".csv")


def run_sweep(path, progress: bool = True, executor: str = "local", workers: int = 0, scheduler=None,
              scheduler_file=None, retrain_before: str | None = None, out=None,
              run_chapter=None, points: str | None = None) -> tuple[Path, pd.DataFrame | None]:
    """Run every point (stored runs are reused, except those finished before ``retrain_before``, an ISO date or
    time) and write the CSV (``results_path``); returns its path and its rows. ``points`` (a shell pattern over the
    labels, e.g. ``"planning loss*"``) trains only the matching points, all their seeds first; the CSV is then written
    only once every point of the sweep is finished (rows None until then). A chapter sweep executes its chapter
    once per point through ``run_chapter(chapter, parameters, index, sweep name) -> notebook path`` (the book tool
    passes ``spt.book.sweep_chapter``: the runs floor does not import the book)."""
    return run_sweeps([path], progress, executor, workers, scheduler, scheduler_file, retrain_before, out,
                      run_chapter, points)[0]


def run_sweeps(paths, progress: bool = True, executor: str = "local", workers: int = 0, scheduler=None,
               scheduler_file=None, retrain_before: str | None = None, out=None,
               run_chapter=None, points: str | None = None) -> list[tuple[Path, pd.DataFrame | None]]:
    """``run_sweep`` for several trainer sweeps through one pool: the first sweep's runs in its seed-by-seed order,
    then the next sweep's, each worker taking the first run that is ready, so a later sweep fills the workers an
    earlier one leaves idle while its fine-tuned points wait on their parents. Each sweep's CSV is written once all
    of its runs are finished."""
    specs = [load_spec(p) for p in paths]
    if len(specs) == 1 and "train" not in specs[0]:
        return [_run_chapter_sweep(paths[0], specs[0], out, run_chapter, points)]
    for path, spec in zip(paths, specs):
        if "train" not in spec:
            raise SPTError(f"{path} is a chapter sweep: give it to `spt sweep` on its own")
    if len(specs) > 1 and points is not None:
        raise SPTError("--points selects points of one sweep: give that sweep on its own")
    if len(specs) > 1 and out is not None and not (Path(out).is_dir() or str(out).endswith("/")):
        raise SPTError(f"--out {out} is a file: with several sweeps give a folder, one CSV a sweep goes there")
    outs = [results_path(p, spec, out) for p, spec in zip(paths, specs)]
    if len(set(outs)) < len(outs):
        twice = sorted({str(o) for o in outs if outs.count(o) > 1})
        raise SPTError(f"two of the sweeps would write the same CSV ({', '.join(twice)}): give each sweep once")
    queue = []
    for spec in specs:
        configs = sweep_configs(spec)
        queue += sorted(configs if points is None else selected(spec, configs, points), key=lambda c: c.seed)
    run_configs(queue, executor, workers, scheduler, scheduler_file, progress, retrain_before, in_order=True)
    store, results = RunStore(), []
    for spec, out in zip(specs, outs):
        records = [store.record(c) for c in sweep_configs(spec)]
        if not all(r and r["status"] in FINISHED for r in records):
            results.append((out, None))
            continue
        df = results_frame([point_row(p, rec) for p, rec in zip(spec["points"], records)], spec["points"])
        write_if_changed(df, out)
        results.append((out, df))
    return results


def _run_chapter_sweep(path, spec: dict, out, run_chapter, points) -> tuple[Path, pd.DataFrame]:
    if run_chapter is None:
        raise SPTError(f"{path} is a chapter sweep: run it with `spt sweep`, which executes its chapter per point")
    if points is not None:
        raise SPTError(f"{path} is a chapter sweep: --points selects points of a trainer sweep")
    rows = []
    for i, p in enumerate(spec["points"]):
        params = dict(PROFILE=spec.get("profile", "cpu"), **p)
        rows.append(dict(params, notebook=str(run_chapter(spec["chapter"], params, i, spec["name"]))))
    df = results_frame(rows, spec["points"])
    out = results_path(path, spec, out)
    write_if_changed(df, out)
    return out, df


def summary(df: pd.DataFrame) -> str:
    """The sweep's results as a short text table (what ``spt sweep`` prints)."""
    shown = [c for c in df.columns if c not in ("run", "test_loss", "val_loss", "pct_suc", "mse")]
    return df[shown].to_string(index=False, float_format=lambda v: f"{v:.2f}" if abs(v) >= 0.1 or v == 0 else f"{v:.2g}")


def seed_summary(df: pd.DataFrame, by: str = "label",
                 metrics=("action_accuracy", "hard_action_accuracy", "pct_opt", "val_loss")) -> pd.DataFrame:
    """Per point (grouped by ``by``): the number of seeds, and each metric's mean and 95 % t-interval half-width."""
    rows = []
    for key, g in df.groupby(by, sort=False):
        row = {by: key, "seeds": len(g)}
        for m in metrics:
            v = g[m].astype(float).dropna()
            row[m] = v.mean()
            row[f"{m} ±"] = t_half_width(v)
        rows.append(row)
    return pd.DataFrame(rows)


def list_sweeps(committed_only: bool = True) -> list[str]:
    """Names of the stored sweeps (``data/sweeps/*.csv``): those git tracks, where this is a git checkout and
    ``committed_only`` (what the book lists), else every one."""

    names = sorted(p.stem for p in sweep_folder().glob("*.csv"))
    if not committed_only:
        return names
    try:
        tracked = subprocess.run(["git", "ls-files", "--", str(sweep_folder() / "*.csv")], cwd=ROOT, capture_output=True,
                                 text=True, timeout=30, check=True).stdout.split()
    except (OSError, subprocess.SubprocessError):
        return names
    return [n for n in names if any(t.endswith(f"/{n}.csv") for t in tracked)]


def load_results(name: str):
    """The results of sweep ``name``: for a trainer sweep whose file is in ``sweeps/``, one row per point from the
    run store as it is now (a point whose run is not stored yet has status ``not stored`` and no metrics, so a
    half-run sweep shows what it has); otherwise its collected CSV (``data/sweeps/<name>.csv``). None if nothing
    of it has run."""
    frame = stored_results(sweep_file(name))
    if frame is not None:
        return frame
    path = sweep_folder() / f"{name}.csv"
    return pd.read_csv(path) if path.is_file() else None


def frozen_names(spec: dict) -> list:
    """Per point, the run the sweep's committed CSV (``data/sweeps/<name>.csv``) recorded for it (same position,
    same label and seed), or None where the CSV lacks it. A sweep's CSV is its manifest: changing a profile or a
    recipe never renames or orphans a stored result."""
    names = [None] * len(spec["points"])
    path = sweep_folder() / f"{spec['name']}.csv" if spec.get("name") else None
    if path is None or not path.is_file():
        return names  # a sweep built in code, or not run yet
    try:
        df = pd.read_csv(path)
    except (OSError, ValueError, pd.errors.ParserError):
        return names
    if "run" not in df.columns:
        return names
    runs = [r if isinstance(r, str) and r else None for r in df["run"]]
    if LABEL in df.columns:  # by label and seed: a chapter may read a subset of the points
        seeds = df["seed"] if "seed" in df.columns else [0] * len(df)
        by_label = {(str(label), int(seed)): run for label, seed, run in zip(df[LABEL], seeds, runs)}
        return [by_label.get((str(p[LABEL]), int(p.get("seed", 0)))) if LABEL in p else None for p in spec["points"]]
    for i, point in enumerate(spec["points"][:len(df)]):
        if all(str(df.iloc[i].get(k)) == str(point[k]) for k in ("seed",) if k in point and k in df.columns):
            names[i] = runs[i]
    return names


def frozen_runs(spec: dict, configs: list) -> list[str]:
    """The run that answers each point: the CSV's (``frozen_names``), else the name today's code gives its config."""
    return [name or cfg.run_name for name, cfg in zip(frozen_names(spec), configs)]


def sweep_file(name: str) -> Path:
    """The project's sweep file called ``name``: ``sweeps/<name>.yaml``, or ``sweeps/archive/<name>.yaml`` for a
    recipe-search sweep that feeds no claim (``sweeps/archive/README.md`` says what each answered)."""
    check_name("sweep name", name)
    for folder in (SWEEPS, SWEEPS / "archive"):
        if (folder / f"{name}.yaml").is_file():
            return folder / f"{name}.yaml"
    return SWEEPS / f"{name}.yaml"


def sweep_points(path, store=None) -> list:
    """``(point, config, run name)`` for every point of the sweep file at ``path``: the run its committed CSV names
    (``frozen_names``) with that run's stored config (what trained), else today's config and name. Today's configs
    are made only when some point is not frozen, so a sweep under a history recipe still reads back."""
    return [(point, cfg, name) for point, cfg, name, _ in sweep_point_records(path, store)]


def sweep_point_records(path, store=None) -> list:
    """``sweep_points`` with each point's stored record (a dict, or None where its run is not stored), each
    ``run.json`` read once."""
    spec = load_spec(Path(path))
    store = store or RunStore()
    frozen = frozen_names(spec)
    records = [store.record_by_name(n) if n else None for n in frozen]
    try:
        configs = sweep_configs(spec) if not all(records) else [None] * len(records)
    except SPTError:
        if Path(path).resolve().parent != (SWEEPS / "archive").resolve():
            raise
        # an archived sweep stopped under a history recipe: its unrun points will not run, only its runs read back
        return [(point, TrainConfig.from_dict(rec["config"]), rec["name"], rec)
                for point, rec in zip(spec["points"], records) if rec]
    records = [rec or store.record_by_name(name or cfg.run_name) for rec, cfg, name in zip(records, configs, frozen)]
    return [(point, TrainConfig.from_dict(rec["config"]) if rec else cfg, rec["name"] if rec else (name or cfg.run_name), rec)
            for point, cfg, name, rec in zip(spec["points"], configs, frozen, records)]


def stored_results(path, store=None):
    """The rows of the trainer sweep in file ``path`` built from the run store, without training anything (None if
    the file is absent, it is a chapter sweep, or none of its runs is stored)."""
    path = Path(path)
    if not path.is_file():
        return None
    spec = load_spec(path)
    if "train" not in spec:
        return None
    store = store or RunStore()
    rows = []
    for point, cfg, name, rec in sweep_point_records(path, store):
        if rec and rec["status"] in FINISHED:
            rows.append(point_row(point, rec))
        else:
            missing = dict(point, run=name, status="not stored")
            if isinstance(point.get("init_from"), dict):
                missing["init_from"] = cfg.init_from
            rows.append(missing)
    if all(r["status"] == "not stored" for r in rows):
        return None
    return results_frame(rows, spec["points"])


def sweep_plan_rows(path, store: RunStore | None = None, points: str | None = None) -> list[dict]:
    """``spt.runs.plan.sweep_plan`` of a trainer sweep (the points matching ``points`` only, where given), in the
    order the sweep trains them (seed by seed), a run two points share once."""
    spec = load_spec(path)
    if "train" not in spec:
        raise SPTError(f"{path} is a chapter sweep: it has no runs to plan")
    configs = sweep_configs(spec)
    rows = sweep_plan(spec, configs, frozen_runs(spec, configs), store)
    if points is not None:
        chosen = {c.run_name for c in selected(spec, configs, points)}
        rows = [r for r, c in zip(rows, configs) if c.run_name in chosen]
    return list({r["run"]: r for r in sorted(rows, key=lambda r: r["seed"])}.values())


def sweep_plan_text(path, workers: int = 1, points: str | None = None) -> str:
    """What ``spt sweep --plan`` prints for a trainer sweep: each run still to train, its CPU-minutes so far and left,
    and the totals; nothing is trained."""
    return plan_text(sweep_plan_rows(path, points=points), workers)
