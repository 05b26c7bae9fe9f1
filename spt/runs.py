"""The run store: one folder per run under ``data/runs/``, named by a hash of its configuration.

Each folder holds ``run.json`` (configuration, dataset hashes, versions, status, per-evaluation
history, test metrics), ``best.pt`` (the best checkpoint by validation loss) and, while a run is
unfinished, ``state.pt`` (everything needed to resume). Every file is written atomically.
"""
from __future__ import annotations

import json
import os
import subprocess
import tempfile
from pathlib import Path

import torch

from .errors import SPTError

ROOT = Path(__file__).resolve().parent.parent
STATUSES = ("complete", "running", "diverged")


def data_dir() -> Path:
    """``$SPT_DATA`` if set, else the ``data/`` folder beside the package."""
    return Path(os.environ.get("SPT_DATA", ROOT / "data"))


def _atomic(path: Path, write) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name + ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_json(path, obj) -> None:
    _atomic(Path(path), lambda f: f.write((json.dumps(obj, indent=1, sort_keys=True, default=str) + "\n").encode()))


def save_torch(path, obj) -> None:
    _atomic(Path(path), lambda f: torch.save(obj, f))


def read_json(path) -> dict:
    try:
        return json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise SPTError(f"file not found: {path}") from None
    except json.JSONDecodeError as e:
        raise SPTError(f"{path}: corrupt JSON ({e})") from None


def code_version() -> dict:
    from . import __version__
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True,
                                timeout=5).stdout.strip()
        dirty = bool(subprocess.run(["git", "status", "--porcelain", "--", "spt"], cwd=ROOT, capture_output=True,
                                    text=True, timeout=5).stdout.strip())
    except (OSError, subprocess.SubprocessError):
        commit, dirty = "", False
    return dict(spt_version=__version__, git_commit=commit or None, git_dirty=dirty, torch_version=torch.__version__)


class RunLock:
    """``folder/lock`` holds the PID of the process training the run; a second trainer is refused."""

    def __init__(self, folder: Path):
        self.path = Path(folder) / "lock"

    def __enter__(self):
        self.path.parent.mkdir(parents=True, exist_ok=True)
        for _ in range(2):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
                os.write(fd, str(os.getpid()).encode())
                os.close(fd)
                return self
            except FileExistsError:
                try:
                    pid = int(self.path.read_text() or 0)
                    os.kill(pid, 0)
                except (ValueError, ProcessLookupError, FileNotFoundError):
                    self.path.unlink(missing_ok=True)  # stale: its process is gone
                    continue
                except PermissionError:
                    pass
                raise SPTError(f"run {self.path.parent.name} is being trained by process {pid}") from None
        raise SPTError(f"could not lock {self.path}")

    def __exit__(self, *exc):
        self.path.unlink(missing_ok=True)


class RunStore:
    def __init__(self, root=None):
        self.root = Path(root) if root else data_dir() / "runs"

    def folder(self, cfg) -> Path:
        return self.root / cfg.run_name

    def record(self, cfg):
        """The stored record of ``cfg``'s run, or None."""
        path = self.folder(cfg) / "run.json"
        return read_json(path) if path.is_file() else None

    def record_by_name(self, name: str):
        """The stored record of the run called ``name`` exactly, or None."""
        path = self.root / name / "run.json"
        return read_json(path) if path.is_file() else None

    def list(self) -> list[dict]:
        out = []
        for path in sorted(self.root.glob("*/run.json")):
            rec = read_json(path)
            rec["folder"] = str(path.parent)
            out.append(rec)
        return out

    def find(self, **match) -> list[dict]:
        """Runs whose config has all the given key/values (e.g. ``model="spt", map_size=15``)."""
        return [r for r in self.list() if all(r["config"].get(k) == v for k, v in match.items())]

    def get(self, name: str) -> dict:
        """The record of a run by name (or unique prefix, or folder)."""
        return read_json(self.resolve(name) / "run.json")

    def resolve(self, name: str) -> Path:
        """A run folder from its name, a unique name prefix, or a path."""
        p = Path(name)
        if (p / "run.json").is_file():
            return p
        hits = [d for d in self.root.glob(name + "*") if (d / "run.json").is_file()] if self.root.is_dir() else []
        if len(hits) == 1:
            return hits[0]
        if not hits:
            raise SPTError(f"no run named {name!r} in {self.root}")
        raise SPTError(f"run name {name!r} is ambiguous: {', '.join(h.name for h in hits)}")
