"""Names that become paths: run names, ``init_from``, sweep names. A name is checked before any path is built, so
nothing a user or a file hands us can reach outside the store (no separators, no ``..``, not absolute)."""
from __future__ import annotations

import re
from pathlib import Path

from spt.errors import SPTError

NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,199}")


def check_name(kind: str, name) -> str:
    """``name`` itself when it is a plain name (letters, digits, ``.``, ``_``, ``-``; no ``..``); else a one-line error."""
    if not isinstance(name, str) or not NAME.fullmatch(name) or ".." in name:
        raise SPTError(f"{kind} {name!r} is not a valid name: letters, digits, '.', '_' and '-' only, starting with a "
                       "letter or digit (no path separators, no '..', not an absolute path)")
    return name


def inside(root, kind: str, name: str, suffix: str = "") -> Path:
    """``root / (name + suffix)`` for a checked ``name``."""
    return Path(root) / (check_name(kind, name) + suffix)
