"""The trainer: one config in, one stored run out; resumable at any moment, idempotent when complete."""
from __future__ import annotations

import os
import shutil

from .config import TrainConfig
from .loop import Interrupted, Run
from .store import RunLock, RunStore, Status


def retrain_folder(store: RunStore, cfg: TrainConfig):
    """Where ``--force`` trains a stored run, aside, so the stored result survives until the new one is complete."""
    return store.root / f".retrain-{cfg.run_name}"


def train(cfg: TrainConfig, store: RunStore | None = None, force: bool = False, progress: bool = True,
          wandb_mode: str = "offline", device=None, stop_after_steps: int | None = None) -> dict:
    """Train ``cfg`` (or resume it, or return its stored result) and return its run record.

    ``force`` retrains a stored run in a folder aside and replaces the stored run only when the
    new one is complete; an interrupted forced retrain resumes when forced again.
    """
    store = store or RunStore()
    record = store.record(cfg)
    finished = record and record["status"] in (Status.COMPLETE, Status.DIVERGED)
    if finished and not force:
        return record
    with RunLock(store.folder(cfg)):
        if force and not finished:  # nothing stored to protect: start over in place
            (store.folder(cfg) / "state.pt").unlink(missing_ok=True)
        folder = retrain_folder(store, cfg) if finished else store.folder(cfg)
        run = run_class(cfg)(cfg, store, folder, device, progress, wandb_mode, forced=force)
        try:
            rec = run.fit(stop_after_steps)
        except (Interrupted, KeyboardInterrupt):
            raise
        except Exception as e:
            run.mark_failed(e)
            raise
        if folder != store.folder(cfg) and rec["status"] == Status.COMPLETE:
            _replace(folder, store.folder(cfg))
        elif folder != store.folder(cfg):  # a forced retrain that diverged: keep the stored run
            shutil.rmtree(folder, ignore_errors=True)
        return rec


def run_class(cfg):
    """The training loop a config's model needs: planners share ``Run``; the mapper has its own."""
    if cfg.model == "mapper":
        from .mapper_train import MapperRun
        return MapperRun
    return Run


def _replace(new, old) -> None:
    """Swap a completed retrain into the stored run's place (the old run is deleted last)."""
    trash = old.with_name(f".old-{old.name}")
    shutil.rmtree(trash, ignore_errors=True)
    os.replace(old, trash)
    os.replace(new, old)
    shutil.rmtree(trash, ignore_errors=True)
