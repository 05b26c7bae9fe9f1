"""The ``spt`` command line: generate, evaluate, train, runs, bench."""
from __future__ import annotations

import argparse
import json
import math
import os
import signal
import sys
import threading

from spt.errors import SPTError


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


def _clean(obj):
    """JSON-safe: NaN becomes null."""
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_clean(v) for v in obj]
    return obj


def cmd_generate(a):
    from spt.data.datasets import check_generation, check_writable, generate, save
    if a.num < 1:
        raise SPTError(f"--num must be >= 1, got {a.num}")
    check_generation(a.task, a.map_size, a.num, a.max_obstacles, go_ahead=a.yes)
    check_writable(a.out)  # before the work, not after it
    warn_dataset_size(a.num, a.map_size)
    data = generate(a.task, a.map_size, a.num, a.seed, a.max_obstacles, progress=not a.quiet)
    save(data, a.out)
    print(f"wrote {len(data)} {a.task} maps of {a.map_size}x{a.map_size} to {a.out} (sha256 {data.sha256[:12]})")


def warn_dataset_size(num: int, map_size: int) -> None:
    """Say what a large dataset will cost before making it (3 bytes a cell while generating)."""
    gb = 3 * num * map_size * map_size / 1e9
    if gb > 1:
        print(f"spt: warning: {num} maps of {map_size}x{map_size} need about {gb:.1f} GB of memory and disk",
              file=sys.stderr)


def cmd_evaluate(a):
    from spt.evaluation.scoring import evaluate_model
    result = evaluate_model(a.model, a.data)
    if a.json:
        print(json.dumps(_clean(result)))
    else:
        for k, v in result.items():
            print(f"{k:>22}: {v:.2f}" if isinstance(v, float) else f"{k:>22}: {v}")


def cmd_score(a):
    from spt.evaluation.scoring import score
    rec = score(a.model, a.task, a.map_size, a.profile, force=a.force)
    m = rec["metrics"]
    print(json.dumps(_clean(m)) if a.json else
          f"{a.model} on {a.task} M={a.map_size} ({a.profile} test split, {m['num_maps']} maps): "
          f"action_accuracy {m['action_accuracy']:.2f}, hard {m['hard_action_accuracy']:.2f}, "
          f"repro {m['repro_accuracy']:.2f}")


def cmd_train(a):
    from spt.recipes import make_config
    from spt.store import FINISHED, RunStore, Status
    cfg = make_config(a.task, a.map_size, a.profile, a.model, a.seed, a.set)
    stored = RunStore().record(cfg)
    if stored and stored["status"] in FINISHED and not a.force:
        print(f"{cfg.run_name} is stored ({stored['status']}); showing it. Retrain with --force.", file=sys.stderr)
    else:
        check_training_cost(cfg, a.yes)
    rec = _start_training(cfg, a)
    if a.json:
        print(json.dumps(_clean({k: rec.get(k) for k in ("name", "status", "metrics", "train_seconds")})))
    else:
        m = rec.get("metrics") or {}
        print(f"{rec['name']}: {rec['status']}" + (f", action_accuracy {m['action_accuracy']:.2f}, "
              f"hard {m['hard_action_accuracy']:.2f}, %opt {m['pct_opt']:.2f}" if m else ""))
    if rec["status"] == Status.DIVERGED:
        raise SPTError(f"run {rec['name']} diverged: {rec.get('divergence') or 'at step ' + str(rec.get('diverged_at_step'))}"
                       f"; lower lr or raise grad_clip (--set lr=...), then retrain with --force")


def _start_training(cfg, a) -> dict:
    from spt.training.train import train
    return train(cfg, force=a.force, progress=not a.quiet, wandb_mode="disabled" if a.no_wandb else "offline")


def check_training_cost(cfg, go_ahead: bool = False) -> None:
    """Before a run: refuse, unless ``go_ahead``, one whose maps would take more than a few minutes to generate or
    that the stored planner benchmark says will take over two hours on this machine; say what it costs."""
    from spt.data.datasets import check_generation, splits_stored
    from spt.fileio import data_dir
    from spt.runs.plan import estimate_training_hours
    d = cfg.data
    if not splits_stored(d, data_dir() / "datasets"):
        check_generation(d.task, d.map_size, d.num_train + d.num_val + d.num_test, d.max_obstacles, go_ahead)
    hours = estimate_training_hours(cfg)
    if hours is not None and hours > 2:
        if not go_ahead:
            raise SPTError(f"{cfg.run_name} would train for about {hours:.0f} hours here ({cfg.profile} profile; "
                           "estimate from the stored planner benchmark); pass --yes to go ahead (Ctrl-C stops it, "
                           "the same command resumes it)")
        print(f"spt: {cfg.run_name} will take about {hours:.0f} hours here; Ctrl-C stops it, the same command "
              "resumes it.", file=sys.stderr)


RUN_SORTS = {"name": lambda r: r["name"], "action": lambda r: _metric(r, "action_accuracy"),
             "hard": lambda r: _metric(r, "hard_action_accuracy"), "minutes": lambda r: r.get("train_seconds") or 0.0,
             "finished": lambda r: r.get("finished_at") or ""}


def _metric(r, key):
    v = (r.get("metrics") or {}).get(key)
    return v if isinstance(v, (int, float)) else float("-inf")


def cmd_runs(a):
    from spt.store import RunStore
    runs = RunStore().list()
    match = dict(model=a.model, task=a.task, map_size=a.size, profile=a.profile, recipe=a.recipe)
    runs = [r for r in runs if all(v is None or r["config"].get(k) == v for k, v in match.items())
            and (a.status is None or r["status"] == a.status)]
    runs.sort(key=RUN_SORTS[a.sort], reverse=a.sort in ("action", "hard", "minutes", "finished"))
    if a.limit:
        runs = runs[:a.limit]
    if a.json:
        print(json.dumps(_clean([{k: r.get(k) for k in ("name", "status", "config", "metrics", "train_seconds", "data",
                                                         "git_commit", "finished_at", "folder")} for r in runs])))
        return
    if not runs:
        print("no runs match" if any(v is not None for v in match.values()) or a.status else "no runs yet")
        return
    print(f"{'status':>11}  {'action':>6}  {'hard':>6}  {'minutes':>7}  name")
    for r in runs:
        m = r.get("metrics") or {}
        acc = f"{m['action_accuracy']:.2f}" if m.get("action_accuracy") is not None else "-"
        hard = f"{m['hard_action_accuracy']:.2f}" if m.get("hard_action_accuracy") is not None else "-"
        mins = f"{r['train_seconds'] / 60:.1f}" if r.get("train_seconds") is not None else "-"
        print(f"{r['status']:>11}  {acc:>6}  {hard:>6}  {mins:>7}  {r['name']}")
    print(f"{len(runs)} runs", file=sys.stderr)


def cmd_bench(a):
    from spt import bench
    from spt.store import save_bench
    out = bench.run(a.what, quick=a.quick)
    if a.save:
        save_bench(a.what, out)
    print(json.dumps(_clean(out), indent=1) if a.json else bench.format_report(a.what, out))


def cmd_table1(a):
    """Train (or resume, or skip when stored) every Table 1 run of a profile, parents first."""
    from spt.runs.plan import table1_configs
    from spt.store import RunStore, Status
    from spt.training.train import train
    configs = table1_configs(a.profile, models=a.models, seed=a.seed)
    store = RunStore()
    for i, cfg in enumerate(configs, 1):
        rec = store.record(cfg)
        if rec and rec["status"] == Status.COMPLETE:
            print(f"[{i}/{len(configs)}] {cfg.run_name}: stored", flush=True)
            continue
        if a.dry_run:
            print(f"[{i}/{len(configs)}] {cfg.run_name}: to train", flush=True)
            continue
        print(f"[{i}/{len(configs)}] {cfg.run_name}: training", flush=True)
        rec = train(cfg, progress=not a.quiet, wandb_mode="disabled" if a.no_wandb else "offline")
        if rec["status"] != Status.COMPLETE:
            raise SPTError(f"{cfg.run_name} {rec['status']}: {rec.get('divergence', '')}; later runs may start from it, "
                           f"so stopping here")


def cmd_scores(a):
    """Fill the evaluation store: the reference predictors on every setting, and the reproduction's checkpoints."""
    from spt.evaluation.scoring import PEER_CHECKPOINTS, peer_checkpoint, score
    from spt.paper import SETTINGS
    from spt.evaluation.predictors import REFERENCE
    for task, size in SETTINGS:
        for spec in REFERENCE:
            m = score(spec, task, size, a.profile, force=a.force)["metrics"]
            print(f"{spec:>10} {task}{size}: action {m['action_accuracy']:.2f}, hard {m['hard_action_accuracy']:.2f}")
    if a.runs:  # the Table 1 runs whose records predate intervals: re-scored from their checkpoints
        from spt.runs.plan import table1_configs
        from spt.store import RunStore
        for cfg in table1_configs(a.profile):
            rec = RunStore().record(cfg)
            if rec and rec["status"] == "complete" and "ci95" not in rec.get("metrics", {}):
                m = score(f"run:{cfg.run_name}", cfg.task, cfg.map_size, a.profile, force=a.force)["metrics"]
                print(f"{cfg.run_name}: action {m['action_accuracy']:.2f} {m['ci95']['action_accuracy']}")
    for (task, size), name in PEER_CHECKPOINTS.items():
        ckpt = peer_checkpoint(task, size)
        if ckpt is None:
            print(f"skipping {name}: not present in ../shared/peer/ (the committed scores stay)")
            continue
        m = score(f"repro:{ckpt}", task, size, a.profile, force=a.force)["metrics"]
        print(f"{name:>10} {task}{size}: action {m['action_accuracy']:.2f}, hard {m['hard_action_accuracy']:.2f}")


def cmd_sweep(a):
    from spt.runs.sweep import run_sweep, summary
    out, df = run_sweep(a.file, progress=not a.quiet, executor=a.executor, workers=a.workers,
                        scheduler=a.scheduler, scheduler_file=a.scheduler_file, retrain_before=a.retrain_before,
                        out=a.out)
    print(summary(df))
    print(f"results: {out}")


def cmd_book(a):
    from spt.book import run_from_arguments
    run_from_arguments(a)


def cmd_verify(a):
    from spt.store import RunStore
    from spt.runs.verify import committed_checkpoints, format_rows, headline_runs, verify
    store = RunStore()
    names = a.run or (committed_checkpoints(store) if a.all else headline_runs())
    progress = None if a.quiet or a.json else (lambda n: print(f"re-scoring {n} ...", file=sys.stderr, flush=True))
    rows = verify(names, store, progress)
    print(json.dumps(_clean(rows), indent=1) if a.json else format_rows(rows))
    bad = sorted({r["run"] for r in rows if not r["agrees"]})
    if bad:
        raise SPTError(f"{len(bad)} of {len({r['run'] for r in rows})} runs do not agree with their stored results: "
                       f"{', '.join(bad)}")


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
    from spt import __version__
    from spt.names_choices import MODELS, PROFILES, TABLE1_MODELS, TASKS
    p = argparse.ArgumentParser(prog="spt", description="Differentiable spatial planning: data, models, runs.")
    p.add_argument("--version", action="version", version=f"spt {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    _add = sub.add_parser

    def add_parser(name, **kw):  # every subcommand's --help shows defaults and choices
        kw.setdefault("formatter_class", _HelpFormatter)
        return _add(name, **kw)
    sub.add_parser = add_parser

    g = sub.add_parser("generate", help="generate maps with goals and shortest-path labels")
    g.add_argument("--task", choices=TASKS, required=True)
    g.add_argument("--map-size", type=int, required=True, help="M (5 to 128)")
    g.add_argument("--num", type=_positive(int), required=True, help="number of maps")
    g.add_argument("--seed", type=_positive(int), default=0)
    g.add_argument("--max-obstacles", type=_positive(int), default=5, help="K: each map has 0..K obstacles")
    g.add_argument("--out", required=True, help="output .npz file")
    g.add_argument("--yes", action="store_true", help="go ahead when the estimate says it takes more than a few minutes")
    g.add_argument("--quiet", action="store_true")
    g.set_defaults(func=cmd_generate)

    e = sub.add_parser("evaluate", help="score a model or reference predictor on a dataset")
    e.add_argument("--data", required=True, help="dataset .npz from `spt generate`")
    e.add_argument("--model", required=True,
                   help="oracle | euclidean | manhattan | random | constant | repro:CKPT | run:NAME (a stored run) | transfer:NAME (its weights at the data's map size)")
    e.add_argument("--json", action="store_true", help="print one JSON object")
    e.set_defaults(func=cmd_evaluate)

    s = sub.add_parser("score", help="score a predictor on a profile's test split and store the result (data/evals/)")
    s.add_argument("--model", required=True, help="oracle | euclidean | manhattan | random | constant | repro:CKPT | run:NAME")
    s.add_argument("--task", choices=TASKS, required=True)
    s.add_argument("--map-size", type=int, required=True)
    s.add_argument("--profile", choices=PROFILES, default="cpu")
    s.add_argument("--force", action="store_true", help="recompute even if stored")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=cmd_score)

    t = sub.add_parser("train", help="train a planner (resumes; returns the stored run when complete)")
    t.add_argument("--task", choices=TASKS, default="nav")
    t.add_argument("--map-size", type=int, default=15)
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
    t.set_defaults(func=cmd_train)

    r = sub.add_parser("runs", help="list the run store (filter and sort with the options below)")
    r.add_argument("--model", choices=MODELS, help="only this planner")
    r.add_argument("--task", choices=TASKS, help="only this task")
    r.add_argument("--size", type=int, metavar="M", help="only this map size")
    r.add_argument("--profile", choices=PROFILES, help="only this profile")
    r.add_argument("--recipe", help="only this recipe")
    r.add_argument("--status", choices=["complete", "running", "interrupted", "diverged", "failed"])
    r.add_argument("--sort", choices=sorted(RUN_SORTS), default="name", help="order (scores and times: highest first)")
    r.add_argument("--limit", type=_positive(int), default=0, help="show at most this many (0: all)")
    r.add_argument("--json", action="store_true")
    r.set_defaults(func=cmd_runs)

    b = sub.add_parser("bench", help="benchmarks that print figures")
    b.add_argument("what", choices=["data", "train", "planners"])
    b.add_argument("--quick", action="store_true", help="fewer maps / steps")
    b.add_argument("--json", action="store_true")
    b.add_argument("--save", action="store_true", help="store the result under data/bench/ for the book")
    b.set_defaults(func=cmd_bench)
    t1 = sub.add_parser("table1", help="train the Table 1 runs of a profile (parents before fine-tunes)",
                        formatter_class=_HelpFormatter)
    t1.add_argument("--profile", choices=PROFILES, default="cpu")
    t1.add_argument("--models", nargs="+", choices=TABLE1_MODELS, default=list(TABLE1_MODELS))
    t1.add_argument("--seed", type=_positive(int), default=0)
    t1.add_argument("--dry-run", action="store_true", help="list what would be trained")
    t1.add_argument("--no-wandb", action="store_true")
    t1.add_argument("--quiet", action="store_true")
    t1.set_defaults(func=cmd_table1)

    sc = sub.add_parser("scores", help="fill the evaluation store (reference predictors, reproduction checkpoints)",
                        formatter_class=_HelpFormatter)
    sc.add_argument("--profile", choices=PROFILES, default="cpu")
    sc.add_argument("--runs", action="store_true",
                    help="also re-score the Table 1 runs stored without intervals, from their checkpoints")
    sc.add_argument("--force", action="store_true", help="recompute stored scores")
    sc.set_defaults(func=cmd_scores)

    bk = sub.add_parser("book", help="execute the book's chapters (papermill) into notebooks, optionally HTML")
    bk_sub = bk.add_subparsers(dest="book_command", required=True)
    bx = bk_sub.add_parser("execute", help="run chapters: the whole book into book/*.ipynb, or chosen chapters "
                                         "into book/_executed/", formatter_class=_HelpFormatter)
    from spt.book_args import add_book_arguments
    add_book_arguments(bx)
    bx.set_defaults(func=cmd_book)

    v = sub.add_parser("verify", help="re-score committed checkpoints on their regenerated test splits and compare "
                                      "with the stored results (default: the headline cells)")
    v.add_argument("--all", action="store_true", help="every run whose checkpoint is committed")
    v.add_argument("--run", action="append", metavar="NAME", help="this run (repeatable)")
    v.add_argument("--json", action="store_true")
    v.add_argument("--quiet", action="store_true")
    v.set_defaults(func=cmd_verify)

    w = sub.add_parser("sweep", help="run a YAML sweep through the trainer or a chapter")
    w.add_argument("file")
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
    w.add_argument("--quiet", action="store_true")
    w.set_defaults(func=cmd_sweep)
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
        args.func(args)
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
