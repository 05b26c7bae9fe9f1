"""Executing the book: each chapter source (``book/src/*.md``, MyST markdown) is run by papermill with
its parameters into ``book/<chapter>.ipynb``, which Jupyter Book then renders without executing."""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

from .errors import SPTError
from .runs import ROOT

BOOK = ROOT / "book"
CHAPTERS = ["summary", "paper", "data", "models", "results", "metric", "ablations", "mapping", "discussion",
            "reexecute"]
# The summary pastes numbers the other chapters produce (e.g. the models chapter trains its run), so it runs last.
EXECUTION_ORDER = CHAPTERS[1:] + CHAPTERS[:1]


def source(chapter: str) -> Path:
    path = BOOK / "src" / f"{chapter}.md"
    if not path.is_file():
        raise SPTError(f"unknown chapter {chapter!r}; chapters: {', '.join(CHAPTERS)}")
    return path


def execute_chapter(chapter: str, parameters: dict, output: Path | None = None, progress: bool = False) -> Path:
    """Run one chapter with papermill; the output notebook appears only when execution succeeded."""
    import jupytext
    import papermill as pm
    src = source(chapter)
    output = Path(output or BOOK / f"{chapter}.ipynb")
    output.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        nb_in, nb_out = Path(tmp) / f"{chapter}.ipynb", Path(tmp) / "out.ipynb"
        jupytext.write(jupytext.read(src), nb_in)
        try:
            pm.execute_notebook(str(nb_in), str(nb_out), parameters=parameters, cwd=str(BOOK),
                                kernel_name="python3", progress_bar=progress, log_output=False)
        except pm.PapermillExecutionError as e:
            raise SPTError(f"chapter {chapter} failed in cell {e.exec_count}: {e.ename}: {e.evalue}") from None
        tmp_out = output.with_suffix(".ipynb.tmp")
        tmp_out.write_bytes(nb_out.read_bytes())
        os.replace(tmp_out, output)
    return output


def execute(profile: str = "cpu", chapters=None, parameters=None) -> list[Path]:
    params = dict(PROFILE=profile, **(parameters or {}))
    out = []
    for ch in chapters or EXECUTION_ORDER:
        t = time.perf_counter()
        out.append(execute_chapter(ch, params))
        print(f"executed {ch:<11} ({time.perf_counter() - t:5.1f} s)", flush=True)
    return out


def _value(text: str):
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m spt.book", description="execute the book's chapters")
    sub = p.add_subparsers(dest="command", required=True)
    e = sub.add_parser("execute", help="run chapters through papermill into book/*.ipynb")
    e.add_argument("--profile", default="cpu", choices=["smoke", "cpu", "paper"])
    e.add_argument("--chapter", action="append", help="only these chapters (repeatable)")
    e.add_argument("-p", nargs=2, action="append", metavar=("NAME", "VALUE"), help="extra parameter")
    a = p.parse_args(argv)
    try:
        execute(a.profile, a.chapter, {k: _value(v) for k, v in a.p or []})
    except SPTError as err:
        print(f"spt.book: error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
