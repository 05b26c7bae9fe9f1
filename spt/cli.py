"""The ``spt`` command line: its parser and its one error handler (the commands themselves: ``spt.commands``)."""
from __future__ import annotations

import argparse
import os
import signal
import sys
import threading

from spt.errors import SPTError
from spt import __version__
from spt.names_choices import MODELS, PROFILES, TABLE1_MODELS, TASKS
from spt.book_args import add_book_arguments


def _setting(parser, default=None) -> None:
    """--task and --map-size: required, or with ``default`` (task, size)."""
    task, size = default or (None, None)
    parser.add_argument("--task", choices=TASKS, required=default is None, default=task)
    parser.add_argument("--map-size", type=int, required=default is None, default=size, help="M (5 to 128)")


def _positive(kind):
    def parse(text):
        try:
            v = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        if v < 0:
            raise argparse.ArgumentTypeError(f"must be non-negative, got {text}")
        return v
    return parse


def _threads(parser):
    parser.add_argument("--threads", type=_positive(int), default=0,
                        help="CPU threads for scoring (default 0: torch's, one per core); 1 beside a running sweep, "
                             "whose workers hold the cores")


RUN_SORT_KEYS = ("action", "finished", "hard", "minutes", "name")  # spt.commands.RUN_SORTS orders by them

OPTION_HELP = {"task": "nav: navigation grids; manip: the 2-link arm's configuration space (a torus)",
               "map_size": "M: maps of M x M cells", "profile": "smoke (CI), cpu (the committed results), paper (GPU)",
               "seed": "random seed", "json": "print the result as JSON", "quiet": "no progress bars",
               "num": "number of maps", "out": "output file (.npz)", "data": "a dataset file (.npz)",
               "force": "recompute even when stored", "dry_run": "print what would run, run nothing",
               "max_obstacles": "at most this many obstacles per map"}


class _HelpFormatter(argparse.HelpFormatter):
    """Shows an option's default where it has a meaningful one (not on required options, flags or None)."""

    def _get_help_string(self, action):
        text = action.help or ""
        if (action.default is None or action.default is False or action.default == argparse.SUPPRESS or action.required or "%(default)" in text
                or not action.option_strings or "default" in text):
            return text
        return f"{text} (default: %(default)s)"


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="spt", description="Differentiable spatial planning: data, models, runs.")
    p.add_argument("--version", action="version", version=f"spt {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    _add = sub.add_parser

    def add_parser(name, **kw):  # every subcommand's --help shows defaults and choices
        kw.setdefault("formatter_class", _HelpFormatter)
        return _add(name, **kw)
    sub.add_parser = add_parser

    g = sub.add_parser("generate", help="generate maps with goals and shortest-path labels")
    _setting(g)
    g.add_argument("--num", type=_positive(int), required=True, help="number of maps")
    g.add_argument("--seed", type=_positive(int), default=0)
    g.add_argument("--max-obstacles", type=_positive(int), default=5, help="K: each map has 0..K obstacles")
    g.add_argument("--out", required=True, help="output .npz file")
    g.add_argument("--yes", action="store_true", help="go ahead when the estimate says it takes more than a few minutes")
    g.add_argument("--quiet", action="store_true")
    g.set_defaults(func="generate")

    e = sub.add_parser("evaluate", help="score a model or reference predictor on a dataset")
    e.add_argument("--data", required=True, help="dataset .npz from `spt generate`")
    e.add_argument("--model", required=True,
                   help="oracle | euclidean | manhattan | random | constant | repro:CKPT | run:NAME (a stored run) | transfer:NAME (its weights at the data's map size)")
    e.add_argument("--json", action="store_true", help="print one JSON object")
    _threads(e)
    e.set_defaults(func="evaluate")

    s = sub.add_parser("score", help="score a predictor on a profile's test split and store the result (data/evals/)")
    s.add_argument("--model", required=True, help="oracle | euclidean | manhattan | random | constant | repro:CKPT | run:NAME")
    _setting(s)
    s.add_argument("--profile", choices=PROFILES, default="cpu")
    s.add_argument("--force", action="store_true", help="recompute even if stored")
    s.add_argument("--json", action="store_true")
    _threads(s)
    s.set_defaults(func="score")

    t = sub.add_parser("train", help="train a planner (resumes; returns the stored run when complete)")
    _setting(t, default=("nav", 15))
    t.add_argument("--profile", choices=PROFILES, default="cpu")
    t.add_argument("--model", default="spt", choices=MODELS, help="planner (or mapper) to train")
    t.add_argument("--seed", type=_positive(int), default=0)
    t.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a config field (repeatable)")
    t.add_argument("--force", action="store_true", help="retrain even if the run is stored")
    t.add_argument("--no-wandb", action="store_true", help="no Weights & Biases logging (otherwise it logs offline, under data/wandb/)")
    t.add_argument("--json", action="store_true")
    t.add_argument("--quiet", action="store_true")
    t.add_argument("--yes", action="store_true",
                   help="go ahead when its maps take more than a few minutes to make or it trains for hours")
    t.set_defaults(func="train")

    r = sub.add_parser("runs", help="list the run store (filter and sort with the options below)")
    r.add_argument("--model", choices=MODELS, help="only this planner")
    r.add_argument("--task", choices=TASKS, help="only this task")
    r.add_argument("--size", type=int, metavar="M", help="only this map size")
    r.add_argument("--profile", choices=PROFILES, help="only this profile")
    r.add_argument("--recipe", help="only this recipe")
    r.add_argument("--status", choices=["complete", "running", "interrupted", "diverged", "failed"])
    r.add_argument("--sort", choices=RUN_SORT_KEYS, default="name", help="order (scores and times: highest first)")
    r.add_argument("--limit", type=_positive(int), default=0, help="show at most this many (0: all)")
    r.add_argument("--json", action="store_true")
    r.set_defaults(func="runs")

    b = sub.add_parser("bench", help="benchmarks that print figures")
    b.add_argument("what", choices=["data", "train", "planners", "baselines"])
    b.add_argument("--quick", action="store_true", help="fewer maps / steps")
    b.add_argument("--json", action="store_true")
    b.add_argument("--save", action="store_true", help="store the result under data/bench/ for the book")
    b.set_defaults(func="bench")
    t1 = sub.add_parser("table1", help="train the Table 1 runs of a profile (parents before fine-tunes)",
                        formatter_class=_HelpFormatter)
    t1.add_argument("--profile", choices=PROFILES, default="cpu")
    t1.add_argument("--models", nargs="+", choices=TABLE1_MODELS, default=list(TABLE1_MODELS))
    t1.add_argument("--seed", type=_positive(int), default=0)
    t1.add_argument("--dry-run", action="store_true", help="list what would be trained")
    t1.add_argument("--no-wandb", action="store_true")
    t1.add_argument("--quiet", action="store_true")
    t1.set_defaults(func="table1")

    sc = sub.add_parser("scores", help="fill the evaluation store (reference predictors, reproduction checkpoints)",
                        formatter_class=_HelpFormatter)
    sc.add_argument("--profile", choices=PROFILES, default="cpu")
    sc.add_argument("--runs", action="store_true",
                    help="also re-score the Table 1 runs stored without intervals, from their checkpoints")
    sc.add_argument("--force", action="store_true", help="recompute stored scores")
    sc.set_defaults(func="scores")

    bk = sub.add_parser("book", help="execute the book's chapters (papermill) into notebooks, optionally HTML")
    bk_sub = bk.add_subparsers(dest="book_command", required=True)
    bx = bk_sub.add_parser("execute", help="run chapters: the whole book into book/*.ipynb, or chosen chapters "
                                         "into book/_executed/", formatter_class=_HelpFormatter)
    add_book_arguments(bx)
    bx.set_defaults(func="book")

    v = sub.add_parser("verify", help="re-score committed checkpoints on their regenerated test splits and compare "
                                      "with the stored results (default: the headline cells)")
    v.add_argument("--all", action="store_true", help="every run whose checkpoint is committed")
    v.add_argument("--run", action="append", metavar="NAME", help="this run (repeatable)")
    v.add_argument("--sweep", action="append", metavar="FILE",
                   help="the complete runs of this sweep, e.g. sweeps/protocol_table1.yaml: the evidence behind a "
                        "claim (repeatable)")
    v.add_argument("--json", action="store_true")
    v.add_argument("--quiet", action="store_true")
    _threads(v)
    v.set_defaults(func="verify")

    w = sub.add_parser("sweep", help="run a YAML sweep through the trainer or a chapter")
    w.add_argument("file", nargs="+",
                   help="the sweep; several trainer sweeps share one pool, in the order given (an earlier sweep's "
                        "runs first, a later one filling the workers it leaves idle)")
    w.add_argument("--executor", choices=["local", "dask"], default="local",
                   help="local: a process pool on this machine; dask: a Dask cluster sharing the run store")
    w.add_argument("--workers", type=_positive(int), default=0,
                   help="runs at once on this machine (0 or 1: one at a time, using every core; N: N at once, each "
                        "with cores / N threads)")
    w.add_argument("--scheduler", help="Dask scheduler address, tcp://HOST:PORT")
    w.add_argument("--scheduler-file", help="Dask scheduler file (as dask-jobqueue or dask-scheduler write it)")
    w.add_argument("--retrain-before", metavar="DATE",
                   help="retrain the stored runs that finished before DATE (ISO, UTC: 2026-12-16 or 2026-12-16T18:00), "
                        "so every point is trained in one sitting; re-run with the same DATE to resume")
    w.add_argument("--out", help="where the results CSV goes (a file, or a folder for NAME.csv); default: data/sweeps/ "
                                  "for the project's sweeps/*.yaml, beside the sweep file for any other")
    w.add_argument("--points", metavar="PATTERN",
                   help="train only the points whose label matches PATTERN (shell-style: 'planning loss*'), every "
                        "seed of them before the rest; the CSV waits for the whole sweep")
    w.add_argument("--plan", action="store_true",
                   help="train nothing: print what the sweep still has to train, its CPU-hours and the hours it takes "
                        "with --workers")
    w.add_argument("--quiet", action="store_true")
    w.set_defaults(func="sweep")
    for parser in sub.choices.values():  # every option says what it is, its default and its choices
        for action in parser._actions:
            if action.help is None and action.option_strings:
                action.help = OPTION_HELP.get(action.dest, action.dest.replace("_", " "))
    return p


def _terminated(signum, frame):
    raise KeyboardInterrupt  # `kill`, a scheduler's pre-emption: unwind, so run locks and half-made folders go


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, _terminated)
    try:
        from spt import commands  # the handlers load torch: `spt --help` and a mistyped option stay quick
        commands.use_threads(getattr(args, "threads", 0))
        getattr(commands, f"cmd_{args.func}")(args)
        sys.stdout.flush()
    except SPTError as e:
        print(f"spt: error: {e}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # `spt runs | head -1`: the reader left; not an error of ours
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as e:  # a file system refusal that reached us unnamed: one line, not a traceback
        where = f": {e.filename}" if getattr(e, "filename", None) else ""
        print(f"spt: error: {e.strerror or e}{where}", file=sys.stderr)
        return 2
    except MemoryError:
        print("spt: error: out of memory (ask for fewer or smaller maps, or a smaller batch)", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("spt: interrupted (a training resumes from its last checkpoint when run again)", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
