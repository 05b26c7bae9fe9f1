"""The ``spt`` command line: generate, evaluate, train, runs, bench."""
from __future__ import annotations

import argparse
import json
import math
import sys

from .errors import SPTError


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
    from .datasets import generate, save
    if a.map_size < 5:
        raise SPTError(f"--map-size must be >= 5, got {a.map_size}")
    data = generate(a.task, a.map_size, a.num, a.seed, a.max_obstacles, progress=not a.quiet)
    save(data, a.out)
    print(f"wrote {len(data)} {a.task} maps of {a.map_size}x{a.map_size} to {a.out} (sha256 {data.sha256[:12]})")


def cmd_evaluate(a):
    from .evaluation import evaluate_model
    result = evaluate_model(a.model, a.data)
    if a.json:
        print(json.dumps(_clean(result)))
    else:
        for k, v in result.items():
            print(f"{k:>22}: {v:.2f}" if isinstance(v, float) else f"{k:>22}: {v}")


def cmd_score(a):
    from .evaluation import score
    rec = score(a.model, a.task, a.map_size, a.profile, force=a.force)
    m = rec["metrics"]
    print(json.dumps(_clean(m)) if a.json else
          f"{a.model} on {a.task} M={a.map_size} ({a.profile} test split, {m['num_maps']} maps): "
          f"action_accuracy {m['action_accuracy']:.2f}, hard {m['hard_action_accuracy']:.2f}, "
          f"repro {m['repro_accuracy']:.2f}")


def cmd_train(a):
    from .config import make_config
    from .train import train
    cfg = make_config(a.task, a.map_size, a.profile, a.model, a.seed, a.set)
    rec = train(cfg, force=a.force, progress=not a.quiet, wandb_mode="disabled" if a.no_wandb else "offline")
    if a.json:
        print(json.dumps(_clean({k: rec.get(k) for k in ("name", "status", "metrics", "train_seconds")})))
    else:
        m = rec.get("metrics") or {}
        print(f"{rec['name']}: {rec['status']}" + (f", action_accuracy {m['action_accuracy']:.2f}, "
              f"hard {m['hard_action_accuracy']:.2f}, %opt {m['pct_opt']:.2f}" if m else ""))


def cmd_runs(a):
    from .runs import RunStore
    runs = RunStore().list()
    if a.json:
        print(json.dumps(_clean([{k: r.get(k) for k in ("name", "status", "config", "metrics", "train_seconds", "data",
                                                         "git_commit", "folder")} for r in runs])))
        return
    if not runs:
        print("no runs yet")
    for r in runs:
        m = r.get("metrics") or {}
        acc = f"{m['action_accuracy']:.2f}" if m.get("action_accuracy") is not None else "-"
        print(f"{r['status']:>9}  {acc:>6}  {r['name']}")


def cmd_bench(a):
    from . import bench
    out = bench.run(a.what, quick=a.quick)
    if a.save:
        bench.save_bench(a.what, out)
    print(json.dumps(_clean(out), indent=1) if a.json else bench.format_report(a.what, out))


def cmd_sweep(a):
    from .sweep import run_sweep
    print(f"wrote {run_sweep(a.file, progress=not a.quiet)}")


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="spt", description="Differentiable spatial planning: data, models, runs.")
    sub = p.add_subparsers(dest="command", required=True)

    g = sub.add_parser("generate", help="generate maps with goals and shortest-path labels")
    g.add_argument("--task", choices=["nav", "manip"], required=True)
    g.add_argument("--map-size", type=int, required=True, help="M (>= 5)")
    g.add_argument("--num", type=_positive(int), required=True, help="number of maps")
    g.add_argument("--seed", type=_positive(int), default=0)
    g.add_argument("--max-obstacles", type=_positive(int), default=5, help="K: each map has 0..K obstacles")
    g.add_argument("--out", required=True, help="output .npz file")
    g.add_argument("--quiet", action="store_true")
    g.set_defaults(func=cmd_generate)

    e = sub.add_parser("evaluate", help="score a model or reference predictor on a dataset")
    e.add_argument("--data", required=True, help="dataset .npz from `spt generate`")
    e.add_argument("--model", required=True,
                   help="oracle | euclidean | manhattan | repro:CKPT | run:NAME (a stored run)")
    e.add_argument("--json", action="store_true", help="print one JSON object")
    e.set_defaults(func=cmd_evaluate)

    s = sub.add_parser("score", help="score a predictor on a profile's test split and store the result (data/evals/)")
    s.add_argument("--model", required=True, help="oracle | euclidean | manhattan | repro:CKPT | run:NAME")
    s.add_argument("--task", choices=["nav", "manip"], required=True)
    s.add_argument("--map-size", type=int, required=True)
    s.add_argument("--profile", choices=["smoke", "cpu", "paper"], default="cpu")
    s.add_argument("--force", action="store_true", help="recompute even if stored")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=cmd_score)

    t = sub.add_parser("train", help="train a planner (resumes; returns the stored run when complete)")
    t.add_argument("--task", choices=["nav", "manip"], default="nav")
    t.add_argument("--map-size", type=int, default=15)
    t.add_argument("--profile", choices=["smoke", "cpu", "paper"], default="cpu")
    t.add_argument("--model", default="spt")
    t.add_argument("--seed", type=_positive(int), default=0)
    t.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a config field (repeatable)")
    t.add_argument("--force", action="store_true", help="retrain even if the run is stored")
    t.add_argument("--no-wandb", action="store_true", help="no Weights & Biases logging (default: offline)")
    t.add_argument("--json", action="store_true")
    t.add_argument("--quiet", action="store_true")
    t.set_defaults(func=cmd_train)

    r = sub.add_parser("runs", help="list the run store")
    r.add_argument("--json", action="store_true")
    r.set_defaults(func=cmd_runs)

    b = sub.add_parser("bench", help="benchmarks that print figures")
    b.add_argument("what", choices=["data", "train", "planners"])
    b.add_argument("--quick", action="store_true", help="fewer maps / steps")
    b.add_argument("--json", action="store_true")
    b.add_argument("--save", action="store_true", help="store the result under data/bench/ for the book")
    b.set_defaults(func=cmd_bench)
    w = sub.add_parser("sweep", help="run a YAML sweep through the trainer or a chapter")
    w.add_argument("file")
    w.add_argument("--quiet", action="store_true")
    w.set_defaults(func=cmd_sweep)
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        args.func(args)
    except SPTError as e:
        print(f"spt: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("spt: interrupted (a resumable state was saved at the last checkpoint)", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
