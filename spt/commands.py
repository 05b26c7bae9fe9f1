"""What each ``spt`` command does (``spt.cli`` parses the line and calls ``cmd_<command>``)."""
from __future__ import annotations

import json
import math
import sys

import torch

from spt.errors import SPTError
from spt.data.datasets import check_generation, check_writable, generate, save, splits_stored
from spt.evaluation.scoring import PEER_CHECKPOINTS, evaluate_model, peer_checkpoint, score
from spt.recipes import make_config
from spt.store import FINISHED, RunStore, Status, save_bench
from spt.training.train import train
from spt.fileio import data_dir
from spt.runs.plan import estimate_training_hours, plan_text, table1_configs
from spt import bench
from spt.paper import SETTINGS
from spt.evaluation.predictors import REFERENCE
from spt.runs.sweep import run_sweeps, summary, sweep_plan_rows, sweep_plan_text
from spt.runs.verify import (committed_checkpoints, header_line, headline_runs, row_line, summary_line, sweep_runs,
                             verify_or_say_why)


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


def use_threads(threads: int) -> None:
    """``--threads N``: score on N CPU threads (0 leaves torch's default). Two threads contending with a sweep's
    workers for the same cores run several times slower than one."""
    if threads:
        torch.set_num_threads(threads)


def cmd_evaluate(a):
    result = evaluate_model(a.model, a.data)
    if a.json:
        print(json.dumps(_clean(result)))
    else:
        for k, v in result.items():
            print(f"{k:>22}: {v:.2f}" if isinstance(v, float) else f"{k:>22}: {v}")


def cmd_score(a):
    rec = score(a.model, a.task, a.map_size, a.profile, force=a.force)
    m = rec["metrics"]
    print(json.dumps(_clean(m)) if a.json else
          f"{a.model} on {a.task} M={a.map_size} ({a.profile} test split, {m['num_maps']} maps): "
          f"action_accuracy {m['action_accuracy']:.2f}, hard {m['hard_action_accuracy']:.2f}, "
          f"repro {m['repro_accuracy']:.2f}")


def cmd_train(a):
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
    return train(cfg, force=a.force, progress=not a.quiet, wandb_mode="disabled" if a.no_wandb else "offline")


def check_training_cost(cfg, go_ahead: bool = False) -> None:
    """Before a run: refuse, unless ``go_ahead``, one whose maps would take more than a few minutes to generate or
    that the stored planner benchmark says will take over two hours on this machine; say what it costs."""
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
    out = bench.run(a.what, quick=a.quick)
    if a.save:
        save_bench(a.what, out)
    print(json.dumps(_clean(out), indent=1) if a.json else bench.format_report(a.what, out))


def cmd_table1(a):
    """Train (or resume, or skip when stored) every Table 1 run of a profile, parents first."""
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
    for task, size in SETTINGS:
        for spec in REFERENCE:
            m = score(spec, task, size, a.profile, force=a.force)["metrics"]
            print(f"{spec:>10} {task}{size}: action {m['action_accuracy']:.2f}, hard {m['hard_action_accuracy']:.2f}")
    if a.runs:  # the Table 1 runs whose records predate intervals: re-scored from their checkpoints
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
    if a.plan:
        print(_plan_text(a.file, max(a.workers, 1), a.points))
        return
    from spt.book import sweep_chapter  # papermill and jupytext load only to execute chapters
    results = run_sweeps(a.file, progress=not a.quiet, executor=a.executor, workers=a.workers,
                         scheduler=a.scheduler, scheduler_file=a.scheduler_file, retrain_before=a.retrain_before,
                         out=a.out, run_chapter=sweep_chapter, points=a.points)
    for out, df in results:
        if df is None:
            print(f"{out} is written once every point of its sweep is trained" + (
                f" (the points matching {a.points!r} are)" if a.points else ""))
            continue
        print(summary(df))
        print(f"results: {out}")


def _plan_text(files, workers: int, points=None) -> str:
    """``spt sweep --plan``: one sweep's plan; for several, each one's and their total in one pool."""
    if len(files) == 1:
        return sweep_plan_text(files[0], workers, points)
    rows = [sweep_plan_rows(f, points=points) for f in files]
    together = plan_text([r for sweep in rows for r in sweep], workers).splitlines()[-1]
    return "\n\n".join([f"{f}:\n{plan_text(r, workers)}" for f, r in zip(files, rows)]
                       + [f"together, in one pool: {together}"])


def cmd_book(a):
    from spt.book import run_from_arguments  # papermill and jupytext load only to execute chapters
    run_from_arguments(a)


def cmd_verify(a):
    store = RunStore()
    names = list(a.run or [])
    for path in a.sweep or []:
        done, unfinished = sweep_runs(path, store)
        names += [n for n in done if n not in names]
        if unfinished and not a.quiet:
            print(f"{path}: {unfinished} of its {len(done) + unfinished} runs are not complete: not verified",
                  file=sys.stderr)
    if not names and not a.sweep:
        names = committed_checkpoints(store) if a.all else headline_runs()
    if not names:
        raise SPTError(f"no complete run to verify in {', '.join(a.sweep)}")
    rows, width = [], max(len(n) for n in names)
    if not a.json:
        print(header_line(width), flush=True)
    for i, name in enumerate(names, 1):
        if not (a.quiet or a.json):
            print(f"re-scoring {name} ({i} of {len(names)}) ...", file=sys.stderr, flush=True)
        run_rows = verify_or_say_why(name, store)
        rows += run_rows
        if not a.json:  # each run's rows as soon as it is re-scored: a long --all is readable part-way
            print("\n".join(row_line(r, width) for r in run_rows), flush=True)
    print(json.dumps(_clean(rows), indent=1) if a.json else summary_line(rows))
    bad = sorted({r["run"] for r in rows if not r["agrees"]})
    if bad:
        raise SPTError(f"{len(bad)} of {len({r['run'] for r in rows})} runs do not agree with their stored results: "
                       f"{', '.join(bad)}")
