"""Old run names that still resolve: ``data/runs/aliases.json`` maps each name a run was stored under to its
name now.

A run's name is its configuration's (``TrainConfig.run_name``). When the naming rule changes, every stored run is
renamed once by ``python -m spt.store.aliases`` (``rename_store``), which records the old names here, so a
command, a chapter or a sweep CSV that names a run the old way still finds it. Two stored runs of one
configuration (trained twice, under two recipe labels) keep the bare name for the later code version; the earlier
one is ``NAME.COMMIT`` (its code version's first seven hex digits).
"""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from spt.errors import SPTError
from spt.fileio import ROOT, data_dir, read_json, write_json
from spt.names import check_name
from spt.config import TrainConfig
import re

ALIASES_FILE = "aliases.json"


def load_aliases(root) -> dict:
    """``{old name: name now}`` of the store at ``root`` (empty when it has none); a damaged file is an error."""
    path = Path(root) / ALIASES_FILE
    if not path.is_file():
        return {}
    table = read_json(path)
    if not isinstance(table, dict) or not all(isinstance(k, str) and isinstance(v, str) for k, v in table.items()):
        raise SPTError(f"{path}: not an alias table (a JSON object of run names); restore it (git checkout -- {path})")
    return table


def current_name(root, name: str, table: dict | None = None) -> str:
    """The name now of a run once called ``name`` (``name`` itself when it was never renamed); ``table``: the alias
    table already read, for a caller that resolves many names."""
    table = load_aliases(root) if table is None else table
    seen = set()
    while name in table and name not in seen:
        seen.add(name)
        name = table[name]
    return name


def planned_names(root) -> dict:
    """``{folder name: its configuration's name now}`` for every stored run. A child's name hashes its parent's
    (``init_from``, ``planner_run``), so names are recomputed with the parents' new names until none changes."""

    root = Path(root)
    records = {p.parent.name: read_json(p) for p in sorted(root.glob("*/run.json")) if not p.parent.name.startswith(".")}
    plan: dict = {}
    for _ in range(len(records) + 1):
        new = {}
        for old, rec in records.items():
            cfg = dict(rec["config"])
            for key in ("init_from", "planner_run"):
                if cfg.get(key) in records:
                    cfg[key] = plan.get(cfg[key], cfg[key])
            new[old] = TrainConfig.from_dict(cfg).run_name
        new = _split_replicates(new, records)
        if new == plan:
            return plan
        plan = new
    raise SPTError(f"run names in {root} do not settle: a run's init_from chain loops")


def _commit_time(commit: str) -> int:
    try:
        out = subprocess.run(["git", "log", "-1", "--format=%ct", commit], cwd=ROOT, capture_output=True, text=True,
                             timeout=10).stdout.strip()
        return int(out or 0)
    except (OSError, subprocess.SubprocessError, ValueError):
        return 0


def _split_replicates(new: dict, records: dict) -> dict:
    """Runs of one configuration: the later code version keeps the name, the others get ``.COMMIT``."""
    by_name: dict = {}
    for old, name in new.items():
        by_name.setdefault(name, []).append(old)
    for name, olds in by_name.items():
        if len(olds) < 2:
            continue
        olds.sort(key=lambda o: (_commit_time(records[o].get("git_commit") or ""), o == name))
        for old in olds[:-1]:
            new[old] = f"{name}.{(records[old].get('git_commit') or 'nocommit')[:7]}"
    return new


def rename_store(root, text_folders=()) -> dict:
    """Rename every run whose folder is not its configuration's name now, rewrite the names it is referred by
    (its own record, its children's ``init_from`` / ``planner_run``, and every ``.json`` / ``.csv`` / ``.yaml`` file
    under ``text_folders``), and add the old names to the alias table. Returns ``{old: new}`` of this call."""
    root = Path(root)
    plan = {old: new for old, new in planned_names(root).items() if old != new}
    for new in plan.values():
        check_name("run name", new)
        if (root / new).exists() and new not in plan:
            raise SPTError(f"cannot rename into {root / new}: a run is stored there already")
    if not plan:
        return {}
    staged = {old: root / f".rename-{old}" for old in plan}
    for old, tmp in staged.items():
        (root / old).rename(tmp)
    for old, tmp in staged.items():
        tmp.rename(root / plan[old])
    for new in plan.values():
        path = root / new / "run.json"
        rec = read_json(path)
        rec["name"] = new
        for key in ("init_from", "planner_run"):
            if rec["config"].get(key) in plan:
                rec["config"][key] = plan[rec["config"][key]]
        write_json(path, rec)
    table = {k: plan.get(v, v) for k, v in load_aliases(root).items()}
    table.update(plan)
    write_json(root / ALIASES_FILE, dict(sorted(table.items())))
    for folder in text_folders:
        rewrite_names(Path(folder), plan)
    return plan


def rewrite_names(folder: Path, plan: dict) -> int:
    """Replace every old run name of ``plan`` in the text files under ``folder`` (names and contents); returns how
    many files changed."""

    if not plan:
        return 0
    pattern = re.compile("|".join(sorted(map(re.escape, plan), key=len, reverse=True)) + r"(?![0-9a-f])")
    changed = 0
    for path in sorted(folder.rglob("*")):
        if not path.is_file() or path.suffix not in (".json", ".csv", ".yaml", ".yml", ".md", ".py", ".ipynb"):
            continue
        text = path.read_text()
        out = pattern.sub(lambda m: plan[m.group(0)], text)
        target = path.with_name(pattern.sub(lambda m: plan[m.group(0)], path.name))
        if out != text or target != path:
            target.write_text(out)
            if target != path:
                path.unlink()
            changed += 1
    return changed


def main(argv=None) -> int:
    data = data_dir()  # the run store (data/runs), its evaluations and its sweep CSVs
    plan = rename_store(data / "runs", text_folders=(data / "evals", data / "sweeps"))
    print(json.dumps(plan, indent=1) if plan else "every stored run already has its configuration's name")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
