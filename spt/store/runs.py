"""The run store: one folder per run under ``data/runs/``, named by a hash of its configuration.

Each folder holds ``run.json`` (configuration, dataset hashes, versions, status, per-evaluation
history, test metrics), ``best.pt`` (the best checkpoint by validation loss) and, while a run is
unfinished, ``state.pt`` (everything needed to resume). Every file is written atomically.
"""
from __future__ import annotations

import os
import socket
import subprocess
from pathlib import Path

from spt.errors import SPTError
from spt.fileio import FILE_MODE, ROOT, data_dir, read_json
from spt.names import check_name
from spt.store.aliases import current_name
from spt.store.records import RunRecord, Status
from spt import __version__
import torch
import shutil


def code_version() -> dict:
    """What made a result: package version, git commit, whether ``spt/`` had uncommitted changes, torch."""

    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True,
                                timeout=5).stdout.strip()
        dirty = bool(subprocess.run(["git", "status", "--porcelain", "--", "spt"], cwd=ROOT, capture_output=True,
                                    text=True, timeout=5).stdout.strip())
    except (OSError, subprocess.SubprocessError):
        commit, dirty = "", False
    return dict(spt_version=__version__, git_commit=commit or None, git_dirty=dirty, torch_version=torch.__version__)


CODE_KEYS = ("spt_version", "git_commit", "git_dirty", "torch_version")


def code_segments(record_path: Path, now: dict, step: int) -> list | None:
    """The code versions a resumed run trained under, oldest first, each with the step it took over from; None while
    it is one. A run resumed in a later sitting under a later commit keeps the record of both (its record's own code
    fields are the last segment's)."""
    try:
        before = read_json(record_path)
    except SPTError:
        return None
    segments = before.get("code_segments") or [dict({k: before.get(k) for k in CODE_KEYS}, from_step=0)]
    if {k: segments[-1].get(k) for k in CODE_KEYS} != {k: now.get(k) for k in CODE_KEYS}:
        segments = [*segments, dict({k: now.get(k) for k in CODE_KEYS}, from_step=step)]
    return segments if len(segments) > 1 else None


def _process_start(pid: int):
    """The start time of process ``pid`` (clock ticks since boot), or None where it cannot be read."""
    try:
        return int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[19])
    except (OSError, IndexError, ValueError):
        return None


class RunLock:
    """``folder/lock`` names the host, PID and process start time of the run's trainer; a second
    trainer is refused. A lock whose process is gone, or whose PID now belongs to another process
    (same PID, other start time), is stale and taken over."""

    def __init__(self, folder: Path):
        self.path = Path(folder) / "lock"
        self.created_folder = False

    def holder(self):
        """``(host, pid, start)`` of the lock's holder, or None when unlocked or stale."""
        try:
            parts = self.path.read_text().split()
        except FileNotFoundError:
            return None
        try:
            host, pid, start = (parts + ["", "0", ""])[:3] if len(parts) != 1 else ("", parts[0], "")
            pid = int(pid)
        except ValueError:
            return None
        if host and host != socket.gethostname():
            return host, pid, start  # another machine's process: trust the lock
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return None
        except PermissionError:
            pass
        if start and str(_process_start(pid)) != start:
            return None  # the PID was reused by another process
        return host, pid, start

    def __enter__(self):
        folder = self.path.parent
        self.created_folder = not folder.exists()
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise SPTError(f"cannot create run folder {folder}: {e.strerror or e}") from None
        me = f"{socket.gethostname()} {os.getpid()} {_process_start(os.getpid())}"
        for _ in range(3):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, FILE_MODE)
            except FileExistsError:
                held = self.holder()
                if held is None:
                    self.path.unlink(missing_ok=True)  # stale: its process is gone
                    continue
                host, pid, _ = held
                raise SPTError(f"run {folder.name} is being trained by process {pid}"
                               f"{' on ' + host if host else ''}; if it is not, delete {self.path}") from None
            except OSError as e:
                raise SPTError(f"cannot lock {self.path}: {e.strerror or e}") from None
            os.write(fd, me.encode())
            os.close(fd)
            return self
        raise SPTError(f"could not lock {self.path}")

    def __exit__(self, *exc):
        self.path.unlink(missing_ok=True)
        folder = self.path.parent
        if folder.is_dir() and not any(folder.iterdir()):
            folder.rmdir()  # a start that failed before writing anything leaves no empty folder


class RunStore:
    """The run store: one folder per run under ``data/runs/`` (or ``$SPT_DATA/runs``), named by the
    config's hash, holding ``run.json`` (config, data hashes, code version, history, test metrics) and
    the checkpoints ``best.pt`` / ``state.pt``."""

    def __init__(self, root=None):
        self.root = Path(root) if root else data_dir() / "runs"

    def folder(self, cfg) -> Path:
        """Where ``cfg``'s run lives (whether or not it exists yet)."""
        return self.root / cfg.run_name

    def checkpoint(self, name: str) -> Path:
        """Where the run called ``name`` keeps its best weights, ``best.pt`` (whether or not it exists)."""
        folder = self.root / check_name("run name", name)
        return (folder if folder.exists() else self.root / current_name(self.root, name)) / "best.pt"

    def record(self, cfg):
        """The stored record of ``cfg``'s run, or None; a ``run.json`` that is not a run record is a one-line error."""
        return self.record_by_name(cfg.run_name)

    def record_by_name(self, name: str):
        """The stored record of the run called ``name`` exactly (or once, before a rename: ``aliases``), or None."""
        folder = self.root / check_name("run name", name)
        if not folder.exists():
            folder = self.root / check_name("run name", current_name(self.root, name))
        recover_swap(folder)
        path = folder / "run.json"
        return check_record(read_json(path), path) if path.is_file() else None

    def list(self) -> list[dict]:
        """Every stored run, with ``folder`` added and an unfinished run nobody trains shown as interrupted."""
        out = []
        for old in self.root.glob(".old-*") if self.root.is_dir() else ():  # swaps a kill interrupted
            recover_swap(self.root / old.name[len(".old-"):])
        for path in sorted(self.root.glob("*/run.json")):
            if path.parent.name.startswith("."):
                continue  # a retrain in progress (``.retrain-NAME``)
            rec = _parsed_record(path)
            rec["folder"] = str(path.parent)
            if rec.get("status") == Status.RUNNING and RunLock(path.parent).holder() is None:
                rec["status"] = Status.INTERRUPTED.value
            out.append(rec)
        return out

    def find(self, **match) -> list[dict]:
        """Runs whose config has all the given key/values (e.g. ``model="spt", map_size=15``)."""
        return [r for r in self.list() if all(r["config"].get(k) == v for k, v in match.items())]

    def run(self, cfg_or_name):
        """The typed record (``spt.records.RunRecord``) of a config's run or of a run named exactly; None if absent."""
        rec = self.record_by_name(cfg_or_name) if isinstance(cfg_or_name, str) else self.record(cfg_or_name)
        return RunRecord.from_dict(rec) if rec else None

    def runs(self, **match) -> list:
        """Typed records of every run whose config has all the given key/values (``find``, typed)."""
        return [RunRecord.from_dict(r) for r in self.find(**match)]

    def get(self, name: str) -> dict:
        """The record of a run by name (or unique prefix)."""
        path = self.resolve(name) / "run.json"
        return check_record(read_json(path), path)

    def resolve(self, name: str) -> Path:
        """A run folder of this store from its name or a unique name prefix. Never a path: a folder from elsewhere
        could hold anything (the store is what this project trusts; see SECURITY.md)."""
        check_name("run name", name)
        recover_swap(self.root / name)
        renamed = self.root / current_name(self.root, name) if not (self.root / name / "run.json").is_file() else None
        if renamed is not None and renamed.is_dir():
            return renamed  # a name from before a rename (``aliases``)
        hits = [d for d in self.root.glob(name + "*") if (d / "run.json").is_file()] if self.root.is_dir() else []
        exact = [d for d in hits if d.name == name]
        hits = exact or hits
        if len(hits) == 1:
            return hits[0]
        if not hits:
            raise SPTError(f"no run named {name!r} in {self.root}")
        raise SPTError(f"run name {name!r} is ambiguous: {', '.join(h.name for h in hits)}")


RECORD_KEYS = ("name", "status", "config")
_PARSED: dict = {}  # run.json path -> (its stat signature, the checked record): a listing re-reads only changed files


def _parsed_record(path: Path) -> dict:
    """``path``'s checked record, parsed again only when the file changed since this process last read it (its
    inode, size, modification and change times: a write replaces the file). A copy: callers may add to it."""
    st = path.stat()
    signature = (st.st_ino, st.st_size, st.st_mtime_ns, st.st_ctime_ns)
    cached = _PARSED.get(path)
    if cached is None or cached[0] != signature:
        cached = _PARSED[path] = (signature, check_record(read_json(path), path))
    rec = dict(cached[1], config=dict(cached[1]["config"]))
    if "history" in rec:
        rec["history"] = list(rec["history"])
    return rec


def check_record(rec: dict, path) -> dict:
    """``rec`` when it reads as a run record (a name, a known status, a config; numeric metrics); else a one-line
    error. An empty or foreign ``run.json`` never reads as "no run" (that would train over the folder)."""
    missing = [k for k in RECORD_KEYS if k not in rec]
    if missing:
        raise SPTError(f"{path}: not a run record (lacks {', '.join(missing)}); restore it (git checkout -- {path}) "
                       "or delete its folder")
    if rec["status"] not in {s.value for s in Status} or not isinstance(rec["config"], dict):
        raise SPTError(f"{path}: not a run record (status {rec['status']!r}, config of type "
                       f"{type(rec['config']).__name__}); restore it or delete its folder")
    metrics = rec.get("metrics") or {}
    bad = [k for k, v in metrics.items() if not isinstance(v, (int, float, dict, list, type(None))) or isinstance(v, bool)]
    if not isinstance(metrics, dict) or bad:
        raise SPTError(f"{path}: run record has non-numeric metrics ({', '.join(map(str, bad)) or 'metrics'}); "
                       "restore it or delete its folder")
    return rec


def recover_swap(folder: Path) -> None:
    """Finish or undo a retrain's swap that a kill interrupted (``spt.training.train.replace_run``): with the stored run moved
    aside to ``.old-NAME`` and nothing at ``NAME``, the complete retrain ``.retrain-NAME`` takes its place if it is
    there, otherwise the old run moves back. Runs with the run's lock only when nobody holds it."""
    old = folder.with_name(f".old-{folder.name}")
    if folder.exists() or not old.is_dir():
        return
    new = folder.with_name(f".retrain-{folder.name}")
    try:
        done = (new / "run.json").is_file() and read_json(new / "run.json").get("status") == Status.COMPLETE.value
    except SPTError:
        done = False
    try:
        os.replace(new if done else old, folder)
    except OSError:
        return  # another process got there first, or a read-only store: readers see what is there
    if done:
        shutil.rmtree(old, ignore_errors=True)
