"""Executing the book: each chapter source (``book/src/*.md``, MyST markdown) is run by papermill with
its parameters into ``book/<chapter>.ipynb``, which Jupyter Book then renders without executing."""
from __future__ import annotations

import argparse
import contextlib
import os
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from spt.errors import SPTError
from spt.store import FINISHED, ROOT, RunStore

BOOK = ROOT / "book"
from spt.book_args import CHAPTERS, add_book_arguments  # noqa: E402  (the chapters, and the options of `spt book execute`)
import ast
from spt.recipes import make_config
from spt.runs.plan import estimate_training_hours
import jupytext
import papermill as pm
from jupyter_client import KernelManager
import nbformat
from nbconvert import HTMLExporter
from nbconvert.preprocessors import TagRemovePreprocessor
# The summary pastes numbers the other chapters produce (e.g. the models chapter trains its run), so it runs last.
EXECUTION_ORDER = CHAPTERS[1:] + CHAPTERS[:1]


def source(chapter: str) -> Path:
    path = BOOK / "src" / f"{chapter}.md"
    if not path.is_file():
        raise SPTError(f"unknown chapter {chapter!r}; chapters: {', '.join(CHAPTERS)}")
    return path


def chapter_parameters(chapter: str) -> dict:
    """The chapter's parameters and their defaults: the names its ``parameters`` cell assigns."""
    nb = jupytext.read(source(chapter))
    cell = next((c for c in nb.cells if "parameters" in c.get("metadata", {}).get("tags", [])), None)
    if cell is None:
        return {}
    out = {}
    for node in ast.parse(cell.source).body:
        if isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(node.targets[0], ast.Name):
            out[node.targets[0].id] = ast.literal_eval(node.value)
    return out


def check_parameters(chapter: str, parameters: dict) -> None:
    """A mistyped parameter is an error that lists the chapter's parameters, not a silent default."""
    known = chapter_parameters(chapter)
    unknown = [k for k in parameters if k not in known]
    if unknown:
        raise SPTError(f"chapter {chapter} has no parameter {', '.join(unknown)}; its parameters: "
                       + ", ".join(f"{k} (default {v!r})" for k, v in known.items()))


def planned_training(chapter: str, parameters: dict) -> list:
    """The configs a chapter will train because the store lacks them (only the models chapter trains)."""
    if chapter != "models":
        return []
    p = {**chapter_parameters(chapter), **parameters}
    if not p.get("TRAIN_MISSING", True):
        return []
    cfg = make_config(p["TASK"], p["MAP_SIZE"], p["PROFILE"], p["MODEL"], p["SEED"])
    rec = RunStore().record(cfg)
    return [] if rec and rec["status"] in FINISHED else [cfg]


@contextlib.contextmanager
def shared_kernel():
    """One python3 kernel, started in ``book/``, for several ``execute_chapter(..., kernel=)`` calls: each chapter
    runs from a reset namespace (its variables and figures gone; imported modules stay, which is what it saves: a
    kernel's start and torch's import, seconds a chapter). The chapter tests use it; ``spt book`` starts a fresh
    kernel per chapter."""
    km = KernelManager(kernel_name="python3")
    km.start_kernel(cwd=str(BOOK), env=dict(os.environ, SPT_PROGRESS="0"))
    try:
        yield km
    finally:
        km.shutdown_kernel(now=True)


def _reset(km) -> None:
    """Empty a shared kernel's namespace and close its figures before the next chapter."""
    kc = km.client()
    kc.start_channels()
    try:
        kc.wait_for_ready(timeout=60)
        reply = kc.execute_interactive("get_ipython().run_line_magic('reset', '-f')\n"
                                       "import matplotlib.pyplot as _plt; _plt.close('all'); del _plt",
                                       timeout=60, output_hook=lambda msg: None)
        if reply["content"]["status"] != "ok":
            raise SPTError(f"the shared kernel could not be reset: {reply['content'].get('evalue')}")
    finally:
        kc.stop_channels()


def execute_chapter(chapter: str, parameters: dict, output: Path | None = None, progress: bool = False,
                    kernel=None) -> Path:
    """Run one chapter with papermill; the output notebook appears only when execution succeeded.

    ``progress`` shows papermill's cell bar and streams the cells' output (a training run's progress
    included) to this terminal. ``kernel``: a ``shared_kernel()`` to run in (default: a fresh one)."""
    src = source(chapter)
    check_parameters(chapter, parameters)
    output = Path(output or BOOK / f"{chapter}.ipynb")
    output.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        nb_in, nb_out = Path(tmp) / f"{chapter}.ipynb", Path(tmp) / "out.ipynb"
        jupytext.write(jupytext.read(src), nb_in)
        os.environ["SPT_PROGRESS"] = "1" if progress else "0"  # the kernel inherits it: chapters show training bars
        if kernel is not None:
            _reset(kernel)
        try:
            # request_save_on_cell_execute=False: papermill otherwise validates and rewrites the whole notebook
            # before and after every cell (seconds a long chapter; this one is a temporary file anyway)
            pm.execute_notebook(str(nb_in), str(nb_out), parameters=parameters, cwd=str(BOOK),
                                kernel_name="python3", progress_bar=progress, log_output=progress,
                                request_save_on_cell_execute=False,
                                **({"km": kernel} if kernel is not None else {}))
        except pm.PapermillExecutionError as e:
            raise SPTError(f"chapter {chapter} failed in cell {e.exec_count}: {e.ename}: {e.evalue}") from None
        tmp_out = output.with_suffix(".ipynb.tmp")
        tmp_out.write_text(hide_injected_parameters(nb_out.read_text()))
        os.replace(tmp_out, output)
    return output


def sweep_chapter(chapter: str, parameters: dict, index: int, sweep: str) -> Path:
    """One point of a chapter sweep: the chapter executed with ``parameters`` into ``book/_sweeps/<sweep>/``."""
    return execute_chapter(chapter, parameters, BOOK / "_sweeps" / sweep / f"{chapter}-{index}.ipynb")


def hide_injected_parameters(notebook_json: str) -> str:
    """Tag papermill's injected parameters cell ``remove-cell`` (kept in the executed notebook, not rendered) and
    drop progress-bar noise from the saved outputs (tqdm's stderr lines, simulator banners)."""
    nb = nbformat.reads(notebook_json, as_version=4)
    for cell in nb.cells:
        tags = cell.get("metadata", {}).get("tags", [])
        if "injected-parameters" in tags and "remove-cell" not in tags:
            cell.metadata["tags"] = tags + ["remove-cell"]
        if cell.get("outputs"):
            cell.outputs = [o for o in cell.outputs if not is_progress_noise(o)]
    return nbformat.writes(nb)


def is_progress_noise(output) -> bool:
    """A stderr stream that holds only progress bars (``\r``-redrawn lines, ``it/s``) or the simulator's banner."""
    if output.get("output_type") != "stream" or output.get("name") != "stderr":
        return False
    lines = [ln for ln in output.get("text", "").replace("\r", "\n").splitlines() if ln.strip()]
    return all(("%|" in ln or "it/s]" in ln or "step/s]" in ln or "s/it]" in ln or "map/s]" in ln
                or ln.startswith("pybullet build time")) for ln in lines)


EXECUTED = BOOK / "_executed"  # re-executed chapters land here unless an output is named


def default_output(chapter: str, parameters: dict, profile: str = "cpu") -> Path:
    """Where a re-executed chapter goes: ``book/_executed/<chapter>-<profile>-<param>-<value>….ipynb``, never the
    book's own."""
    profile = parameters.get("PROFILE", profile)
    tag = "-".join([profile] + [f"{k.lower()}-{v}" for k, v in sorted(parameters.items()) if k != "PROFILE"])
    return EXECUTED / f"{chapter}-{tag}.ipynb"


def to_html(notebook: Path) -> Path:
    """The executed notebook rendered as a standalone HTML page beside it (nbconvert), the cells the book hides
    hidden the same way (``remove-cell``, ``remove-input``, ``hide-input`` tags)."""
    tags = TagRemovePreprocessor(remove_cell_tags={"remove-cell", "injected-parameters", "parameters"},
                                 remove_input_tags={"remove-input", "hide-input"}, enabled=True)
    exporter = HTMLExporter()
    exporter.register_preprocessor(tags, enabled=True)
    body, _ = exporter.from_notebook_node(nbformat.read(notebook, as_version=4))
    out = Path(notebook).with_suffix(".html")
    out.write_text(body)
    return out


def execute(profile: str = "cpu", chapters=None, parameters=None, output: Path | None = None,
            progress: bool = False, train: bool = False, html: bool = False, jobs: int = 1) -> list[Path]:
    """Execute chapters. The whole book (no ``chapters``) writes ``book/<chapter>.ipynb`` for the build, training
    what its chapters need; chosen chapters go to ``output`` (one chapter) or ``book/_executed/``, so the built
    book is untouched, and train nothing unless ``train`` (a chapter that would is refused first, with its cost).
    ``html`` also renders each executed chapter as an HTML page beside its notebook; ``jobs`` chapters execute at
    once (each in its own kernel), the summary after the rest."""
    parameters = dict(parameters or {})
    params = dict(PROFILE=profile, **parameters)
    whole_book = not chapters
    chapters = chapters or EXECUTION_ORDER
    if output and len(chapters) != 1:
        raise SPTError("--out names one notebook; give exactly one --chapter with it")
    if output and Path(output).is_dir():
        raise SPTError(f"--out {output} is a folder; name the notebook to write (e.g. {Path(output) / chapters[0]}.ipynb)")
    for ch in chapters:
        check_parameters(ch, params)
    for ch in chapters:
        for cfg in planned_training(ch, params):
            hours = estimate_training_hours(cfg)
            cost = ("an unknown time (no benchmark)" if hours is None else "under a minute here" if hours * 60 < 1
                    else f"about {hours * 60:.0f} minutes here")
            if not (whole_book or train):
                raise SPTError(f"chapter {ch} would first train {cfg.run_name} ({cost}): pass --train to train it "
                               f"(it is stored for next time), or -p TRAIN_MISSING False to execute it without")
            print(f"{ch}: trains {cfg.run_name} first ({cost}); it is stored for next time", flush=True)
            # before any chapter starts: chapters run at once, and another (the mapping chapter's frozen planner)
            # may read this run
            from spt.training.train import train as train_run  # torch loads only where a chapter trains
            train_run(cfg, wandb_mode=os.environ.get("WANDB_MODE", "offline"), progress=progress)
    def one(ch):
        target = (BOOK / f"{ch}.ipynb" if whole_book else Path(output) if output
                  else default_output(ch, parameters, profile))
        t = time.perf_counter()
        done = execute_chapter(ch, params, target, progress=progress)
        print(f"executed {ch:<11} ({time.perf_counter() - t:5.1f} s) -> {target}", flush=True)
        if html:
            print(f"rendered {ch:<11} -> {to_html(target)}", flush=True)
        return done
    # the summary reads what the other chapters' evaluations leave in the stores: it runs after them
    first, last = ([c for c in chapters if c != "summary"], [c for c in chapters if c == "summary"])
    jobs = max(1, min(jobs or 1, len(first)))
    if jobs == 1 or progress:  # one kernel's output at a time on the terminal
        return [one(ch) for ch in first + last]
    longest_first = sorted(first, key=lambda ch: -source(ch).stat().st_size)  # the lab notebook: kernels end together
    with ThreadPoolExecutor(jobs) as pool:  # each chapter is its own kernel process: threads only wait on them
        futures = {ch: pool.submit(one, ch) for ch in longest_first}
        try:
            out = [futures[ch].result() for ch in first]  # in the book's order
        except BaseException:
            for f in futures.values():
                f.cancel()
            raise
    return out + [one(ch) for ch in last]


def _value(text: str):
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def run_from_arguments(a) -> None:
    execute(a.profile, a.chapter, {k: _value(v) for k, v in a.p or []}, a.out,
            progress=bool(a.chapter) and not a.quiet, train=a.train, html=a.html, jobs=a.jobs)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m spt.book", description="execute the book's chapters")
    sub = p.add_subparsers(dest="command", required=True)
    add_book_arguments(sub.add_parser("execute", help="run chapters through papermill into book/*.ipynb"))
    a = p.parse_args(argv)
    try:
        run_from_arguments(a)
    except SPTError as err:
        print(f"spt.book: error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
