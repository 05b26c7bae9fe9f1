"""Files that are never half-written: atomic, fsynced writes, JSON records, torch files, stale temporaries."""
from __future__ import annotations

import hashlib
import json
import os
import tempfile
import time
from pathlib import Path

from spt.errors import SPTError
import pickle

ROOT = Path(__file__).resolve().parent.parent
FILE_MODE = 0o644  # run stores are shared: files readable by everyone (mkstemp alone gives 0600)


def data_dir() -> Path:
    """``$SPT_DATA`` if set, else the ``data/`` folder beside the package."""
    return Path(os.environ.get("SPT_DATA", ROOT / "data"))


def atomic_write(path, write) -> None:
    """Write ``path`` through ``write(file)`` into a temporary file, fsync it, then rename it into place.

    A reader sees the old file or the new one, never half of one, even after a power cut. An
    unwritable location is a one-line ``SPTError``.
    """
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name + ".", suffix=".tmp")
    except OSError as e:
        raise SPTError(f"cannot write {path}: {_blocked_by(path.parent) or e.strerror or e}") from None
    try:
        os.fchmod(fd, FILE_MODE)
        with os.fdopen(fd, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
        _fsync_dir(path.parent)
    except BaseException as e:
        if os.path.exists(tmp):
            os.unlink(tmp)
        if isinstance(e, OSError):
            raise SPTError(f"cannot write {path}: {e.strerror or e}") from None
        if isinstance(e, RuntimeError) and "write" in str(e).lower():  # torch.save's own report of a failed write
            raise SPTError(f"cannot write {path}: {str(e).splitlines()[0][:100]} (disk full?)") from None
        raise


def _blocked_by(folder: Path) -> str | None:
    """Why ``folder`` cannot be made, where one of its ancestors is in the way: a link to nothing, or a file."""
    for part in reversed((folder, *folder.parents)):
        if part.is_symlink() and not part.exists():
            return f"{part} is a link to {os.readlink(part)}, which does not exist"
        if part.exists() and not part.is_dir():
            return f"{part} is a file, not a folder"
    return None


def _fsync_dir(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def remove_stale_temporaries(folder, older_than: float = 0.0) -> int:
    """Delete ``*.tmp`` files left in ``folder`` by killed writers; returns how many."""
    n = 0
    for tmp in Path(folder).glob("*.tmp") if Path(folder).is_dir() else ():
        try:
            if time.time() - tmp.stat().st_mtime >= older_than:
                tmp.unlink()
                n += 1
        except OSError:
            pass
    return n


def file_sha256(path) -> str:
    """The SHA-256 of a file's bytes (hex)."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def write_json(path, obj) -> None:
    atomic_write(path, lambda f: f.write((json.dumps(obj, indent=1, sort_keys=True, default=str) + "\n").encode()))


def read_json(path) -> dict:
    try:
        obj = json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise SPTError(f"file not found: {path}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise SPTError(f"{path}: corrupt JSON ({e}); restore it (git checkout -- {path}) or delete its folder") from None
    except OSError as e:
        raise SPTError(f"cannot read {path}: {e.strerror or e}") from None
    if not isinstance(obj, dict):
        raise SPTError(f"{path}: expected a JSON object; restore it (git checkout -- {path}) or delete its folder")
    return obj


def save_torch(path, obj) -> None:
    import torch  # the data floor writes through fileio and stays torch-free
    atomic_write(path, lambda f: torch.save(obj, f))


def load_torch(path):
    """A torch file read as data only (``weights_only=True``: tensors, numbers, strings, lists and dicts; no code
    runs, whoever made the file), or ``SPTError`` naming it when it is missing, damaged or asks for more."""

    import torch  # the data floor writes through fileio and stays torch-free
    try:
        obj = torch.load(path, map_location="cpu", weights_only=True)
    except FileNotFoundError:
        raise SPTError(f"file not found: {path}") from None
    except IsADirectoryError:
        raise SPTError(f"{path} is a folder, not a checkpoint file") from None
    except pickle.UnpicklingError as e:
        if "Unsupported global" in str(e) or "GLOBAL" in str(e) or "REDUCE" in str(e):
            raise SPTError(f"{path}: refused: the file asks to run code or build objects beyond tensors and plain "
                           "data (a crafted or foreign checkpoint; only weights are read)") from None
        raise SPTError(f"{path}: damaged checkpoint (UnpicklingError: {str(e).splitlines()[0][:80]})") from None
    except Exception as e:  # truncated zip, unpickling errors
        raise SPTError(f"{path}: damaged checkpoint ({type(e).__name__}: {str(e).splitlines()[0][:80]})") from None
    if not isinstance(obj, dict):
        raise SPTError(f"{path}: not an spt checkpoint (holds a {type(obj).__name__}, not a dict)")
    return obj
