"""What to run: the five Table 1 settings, the order their runs must train in, and what a run will cost."""
from __future__ import annotations

from spt.paper import SETTINGS

from spt.names_choices import TABLE1_MODELS  # noqa: F401
from spt.recipes import make_config
from spt.store import RunStore, load_bench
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
