"""What to run: the five Table 1 settings, the order their runs must train in, and what a run will cost."""
from __future__ import annotations

from spt.paper import SETTINGS

from spt.names_choices import TABLE1_MODELS  # noqa: F401
from spt.recipes import make_config
from spt.store import FINISHED, RunStore, load_bench
from spt.config import effective_train_maps
import torch


def table1_configs(profile: str = "cpu", models=TABLE1_MODELS, seed: int = 0) -> list:
    """The Table 1 configurations of ``profile``, each after the run it is fine-tuned from."""
    pending = [make_config(task, size, profile, model, seed) for model in models for task, size in SETTINGS]
    by_name = {c.run_name: c for c in pending}
    ordered, placed = [], set()

    def place(cfg, chain=()):
        if cfg.run_name in placed:
            return
        if cfg.init_from in chain:
            raise ValueError(f"init_from cycle through {cfg.init_from}")
        if cfg.init_from in by_name:
            place(by_name[cfg.init_from], chain + (cfg.run_name,))
        ordered.append(cfg)
        placed.add(cfg.run_name)

    for cfg in pending:
        place(cfg)
    return ordered


def _bench_rate(model: str, task: str, map_size: int, cfg) -> float | None:
    """Training maps/s of the closest stored planner benchmark row (same model, setting, width)."""
    bench = load_bench("planners")
    if not bench:
        return None
    rows = [r for r in bench["rows"] if r["model"] == model and r["task"] == task and r["map_size"] == map_size]
    width = {"vin": ("q_channels", cfg.q_channels), "gppn": ("hidden", cfg.hidden)}.get(model)
    exact = [r for r in rows if width and r["variant"].get(width[0]) == width[1]]
    pick = exact or [r for r in rows if not r["variant"]] or rows
    return pick[0]["train_maps_per_s"] if pick else None


def estimate_training_hours(cfg) -> float | None:
    """Hours ``cfg`` needs on this machine without a GPU, from the stored benchmark (at most its CPU-minute budget,
    which ends a run first); None when unknown (or when CUDA is present: the benchmark was measured on a CPU)."""
    if torch.cuda.is_available():
        return None
    rate = _bench_rate(cfg.model, cfg.task, cfg.map_size, cfg)
    if not rate:
        return None
    hours = effective_train_maps(cfg) * cfg.epochs / rate / 3600
    return min(hours, cfg.budget_minutes / 60) if cfg.budget_minutes else hours


def missing_table1_note(profile: str, store=None) -> str:
    """One sentence on the Table 1 cells of ``profile`` not in the store, and what filling them costs."""
    store = store or RunStore()
    missing = [c for c in table1_configs(profile) if store.record(c) is None]
    if not missing:
        return f"Every Table 1 cell of the {profile} profile is in the run store."
    hours = [estimate_training_hours(c) for c in missing]
    cost = (f"about {sum(hours) * 60:.0f} minutes of training on this machine, from the stored throughput benchmark"
            if all(h is not None for h in hours) else "a cost the stored benchmark cannot estimate here")
    return (f"{len(missing)} of {len(table1_configs(profile))} Table 1 cells of the {profile} profile are not in "
            f"the run store and read \"not run\" (building the book trains only the models chapter's run); "
            f"`make table1 PROFILE={profile}` trains them: {cost}.")


def _cpu_minutes_done(rec) -> float:
    """CPU-minutes a stored run has trained: its total when finished, else its last validation's (a lower bound:
    the state saved since then is not counted)."""
    if rec is None:
        return 0.0
    if rec.cpu_seconds == rec.cpu_seconds:  # not NaN: a finished run
        return rec.cpu_seconds / 60
    return next((h["cpu_seconds"] / 60 for h in reversed(rec.history) if "cpu_seconds" in h), 0.0)


def sweep_plan(spec: dict, configs: list, names: list, store: RunStore | None = None) -> list[dict]:
    """One row per point of a sweep (its spec, configs and run names): status, CPU-minutes trained and CPU-minutes
    still to train (a budgeted run: its budget less what it has trained; an epoch-bound one: the stored benchmark's
    estimate, None where it has none; a finished run: none)."""
    store = store or RunStore()
    rows = []
    for point, cfg, name in zip(spec["points"], configs, names):
        rec = store.run(name)
        status = rec.status.value if rec is not None else "not run"
        done = _cpu_minutes_done(rec)
        if rec is not None and rec.status in FINISHED:
            left = 0.0
        elif cfg.budget_minutes:
            left = max(cfg.budget_minutes - done, 0.0)
        else:
            hours = estimate_training_hours(cfg)
            left = None if hours is None else max(hours * 60 - done, 0.0)
        rows.append(dict(label=str(point.get("label", "")), seed=cfg.seed, run=name, status=status,
                         finished=rec is not None and rec.status in FINISHED,
                         cpu_minutes_done=round(done, 1), cpu_minutes_left=None if left is None else round(left, 1)))
    return rows


def makespan_minutes(minutes_left, workers: int) -> float:
    """Wall-clock minutes ``workers`` one-core workers need for these runs, each taking the next run in order as it
    frees up (what ``spt sweep --workers N`` does with one thread per run); unknown costs count as zero."""
    free = [0.0] * max(int(workers), 1)
    for m in minutes_left:
        i = free.index(min(free))
        free[i] += m or 0.0
    return max(free)


def plan_text(rows: list[dict], workers: int) -> str:
    """The plan as ``spt sweep --plan`` prints it: a line per unfinished run, then the totals."""
    todo = [r for r in rows if not r["finished"]]
    lines = [f"{'label':40s} {'seed':>4s} {'status':12s} {'CPU-min done':>12s} {'left':>8s}  run"]
    for r in todo:
        left = "?" if r["cpu_minutes_left"] is None else f"{r['cpu_minutes_left']:.1f}"
        lines.append(f"{r['label'][:40]:40s} {r['seed']:>4d} {r['status']:12s} {r['cpu_minutes_done']:>12.1f} "
                     f"{left:>8s}  {r['run']}")
    known = [r["cpu_minutes_left"] for r in todo if r["cpu_minutes_left"] is not None]
    unknown = len(todo) - len(known)
    total = (f"{len(rows) - len(todo)} of {len(rows)} runs finished; {len(todo)} to train: about "
             f"{sum(known) / 60:.1f} CPU-hours of one core"
             + (f" and {unknown} whose cost the stored benchmark cannot estimate" if unknown else "")
             + f", about {makespan_minutes([r['cpu_minutes_left'] for r in todo], workers) / 60:.1f} hours with "
             f"--workers {workers}")
    return "\n".join((lines if todo else []) + [total])
