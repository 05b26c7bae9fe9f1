"""The lab notebook's indexes, generated from the experiment manifests: one row per sweep (what it asked, how many
points, what it cost, what it answered on validation, its CSV) and every stored run as one downloadable CSV."""
from __future__ import annotations

import re
from pathlib import Path

import pandas as pd

from spt.report.tables import runs_frame
from spt.runs.sweep import SWEEPS, sweep_point_records
from spt.store import RunRecord, RunStore, sweep_folder

ARCHIVE_LINE = re.compile(r"^\| `(\w+)` \| (.+) \|$")


def question(path: Path) -> str:
    """What a sweep asked: its archive line where it is archived, else the first sentence of its header comment."""
    if path.parent.name == "archive":
        for line in (path.parent / "README.md").read_text().splitlines():
            m = ARCHIVE_LINE.match(line)
            if m and m.group(1) == path.stem:
                return m.group(2)
    words = []
    for line in path.read_text().splitlines():
        if not line.startswith("#"):
            break
        words.append(line.lstrip("# ").strip())
    return _short(" ".join(words).split(". ")[0].rstrip(".") + ".") if words else ""


def _short(text: str, limit: int = 110) -> str:
    """``text`` cut at a word before ``limit`` characters, with an ellipsis where it was cut."""
    return text if len(text) <= limit else text[:limit].rsplit(" ", 1)[0].rstrip(",;:(") + " …"


def _csv(name: str, done) -> str:
    """Where the sweep's CSV is, or why there is none yet (a sweep writes it when its last point ends)."""
    if (sweep_folder() / f"{name}.csv").is_file():
        return f"data/sweeps/{name}.csv"
    return "written when the sweep ends" if done else "not run"


def _point_name(point: dict, run) -> str:
    return str(point.get("label") or (f"recipe {point['recipe']}" if "recipe" in point else run.name))


def sweep_index(store: RunStore | None = None) -> pd.DataFrame:
    """One row per sweep file (those feeding a claim first, then the archive): its question, points, stored runs,
    their CPU-minutes, the point best on validation hard-cell accuracy, and its CSV."""
    store = store or RunStore()
    rows = []
    for folder, part in ((SWEEPS, "claim"), (SWEEPS / "archive", "recipe search")):
        for path in sorted(folder.glob("*.yaml")):
            points = sweep_point_records(path, store)
            done = [(p, r) for p, _, _, rec in points if rec and (r := RunRecord.from_dict(rec)).complete]
            best = max(done, key=lambda pr: pr[1].history[-1].get("val_hard_action_accuracy", float("nan"))
                       if pr[1].history else float("nan"), default=None)
            rows.append({"sweep": path.stem, "part": part, "question": question(path), "points": len(points),
                         "runs stored": len(done),
                         "CPU-minutes": _cpu_minutes(r for _, r in done),
                         "best on validation": _point_name(*best) if best else "—",
                         "CSV": _csv(path.stem, done)})
    return pd.DataFrame(rows)


def _cpu_minutes(records) -> float:
    """The CPU-minutes the runs recorded (runs older than the CPU clock recorded none: left out); NaN if none did."""
    seconds = [r.cpu_seconds for r in records if r.cpu_seconds == r.cpu_seconds and r.cpu_seconds]
    return round(sum(seconds) / 60, 0) if seconds else float("nan")


RUN_COLUMNS = ("name", "model", "task", "map_size", "profile", "recipe", "seed", "status", "train_minutes",
               "action_accuracy", "hard_action_accuracy", "pct_opt")


def write_runs_csv(path: Path, profile: str = "cpu", store: RunStore | None = None) -> int:
    """Every stored run of ``profile``, one row each (name, setting, recipe, seed, status, minutes, test metrics),
    to ``path``; returns the number of rows."""
    df = runs_frame(store)
    df = df[df["profile"] == profile]
    df = df[[c for c in RUN_COLUMNS if c in df.columns]].sort_values("name")
    path.parent.mkdir(parents=True, exist_ok=True)
    df.round(2).to_csv(path, index=False)
    return len(df)
