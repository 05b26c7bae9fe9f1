"""The numbers the book shows, as data: every value a chapter glues (myst-nb's ``glue``), read from the executed
notebooks, saved as a snapshot and compared with a later build. A redesign that keeps every stored result must
leave the snapshot unchanged; a new result changes it on purpose (``save`` again, and the diff is the review).

    python -m spt.book_glue save tests/data/glued-cpu.json     # after `make execute`
    python -m spt.book_glue check tests/data/glued-cpu.json    # exit 1 listing every value that moved
"""
from __future__ import annotations

import json
import re
import sys
from pathlib import Path

from spt.book_args import CHAPTERS
from spt.errors import SPTError
from spt.fileio import ROOT, data_dir, write_json
from spt.store.aliases import current_name, load_aliases

BOOK = ROOT / "book"
RUN_NAME = re.compile(r"\b(?:spt|vin|gppn|mapper|repro_spt)-[a-z]+\d+-(?:smoke|cpu|paper)-[0-9a-f]{12}(?:\.[0-9a-f]{7})?")


def glued_values(notebook: Path) -> dict:
    """``{glue name: its text}`` (Markdown where glued as Markdown, else plain text) of one executed notebook."""
    try:
        nb = json.loads(Path(notebook).read_text())
    except FileNotFoundError:
        raise SPTError(f"{notebook} is not executed yet: run `make execute` first") from None
    out = {}
    for cell in nb.get("cells", []):
        for o in cell.get("outputs", []):
            meta = o.get("metadata", {}).get("scrapbook")
            if not meta:
                continue
            data, prefix = o.get("data", {}), meta.get("mime_prefix", "")
            text = data.get(prefix + "text/markdown", data.get(prefix + "text/plain"))
            if text is not None:
                out[meta["name"]] = "".join(text) if isinstance(text, list) else text
    return out


def snapshot(book: Path = BOOK) -> dict:
    """Every chapter's glued values, run names written as they are called now (old names through the alias
    table, so a rename alone changes nothing)."""

    runs = data_dir() / "runs"
    table = load_aliases(runs)  # read once for every name of every chapter
    rename = lambda m: current_name(runs, m.group(0), table)  # noqa: E731
    return {ch: {k: RUN_NAME.sub(rename, v) for k, v in sorted(glued_values(book / f"{ch}.ipynb").items())}
            for ch in CHAPTERS}


def differences(before: dict, after: dict) -> list[str]:
    """One line per glued value that appeared, vanished or changed."""
    lines = []
    for ch in sorted(set(before) | set(after)):
        a, b = before.get(ch, {}), after.get(ch, {})
        for name in sorted(set(a) | set(b)):
            if a.get(name) != b.get(name):
                lines.append(f"{ch}.{name}: {_short(a.get(name))} -> {_short(b.get(name))}")
    return lines


def _short(text) -> str:
    if text is None:
        return "(absent)"
    text = " ".join(str(text).split())
    return text if len(text) <= 90 else text[:87] + "..."


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if len(argv) != 2 or argv[0] not in ("save", "check"):
        print("usage: python -m spt.book_glue save|check SNAPSHOT.json", file=sys.stderr)
        return 2
    verb, path = argv[0], Path(argv[1])
    try:
        now = snapshot()
        if verb == "save":
            write_json(path, now)
            print(f"saved {sum(map(len, now.values()))} glued values of {len(now)} chapters to {path}")
            return 0
        if not path.is_file():
            raise SPTError(f"no snapshot at {path}: `python -m spt.book_glue save {path}` makes one")
        moved = differences(json.loads(path.read_text()), now)
    except SPTError as err:
        print(f"spt.book_glue: error: {err}", file=sys.stderr)
        return 2
    for line in moved:
        print(line)
    print(f"{len(moved)} of {sum(map(len, now.values()))} glued values differ from {path}")
    return 1 if moved else 0


if __name__ == "__main__":
    sys.exit(main())
