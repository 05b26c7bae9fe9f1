"""The trainer: one config in, one stored run out; resumable at any moment, idempotent when complete."""
from __future__ import annotations

import os
import shutil
from datetime import datetime, timezone

from spt.config import TrainConfig
from spt.errors import SPTError
from spt.training.loop import Interrupted, Run
from spt.store import FINISHED, RunLock, RunStore, Status
from spt.training.mapper_train import MapperRun


def retrain_folder(store: RunStore, cfg: TrainConfig):
    """Where ``--force`` trains a stored run, aside, so the stored result survives until the new one is complete."""
    return store.root / f".retrain-{cfg.run_name}"


def train(cfg: TrainConfig, store: RunStore | None = None, force: bool = False, progress: bool = True,
          wandb_mode: str = "offline", device=None, stop_after_steps: int | None = None,
          retrain_before: str | None = None) -> dict:
    """Train ``cfg`` (or resume it, or return its stored result) and return its run record.

    ``force`` retrains a stored run in a folder aside and replaces the stored run only when the
    new one is complete; an interrupted forced retrain resumes when forced again. ``retrain_before``
    (an ISO date or time, UTC) forces only a stored run that finished before it, so a sweep re-run with
    the same value retrains each run once, in one sitting, and resumes where it stopped.
    """
    store = store or RunStore()
    record = store.record(cfg)
    finished = bool(record) and record["status"] in FINISHED
    force = force or (finished and retrains(record, retrain_before))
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


def retrains(record: dict | None, retrain_before: str | None = None) -> bool:
    """Whether ``train`` would train (or resume) the run stored as ``record`` (None: not stored) without ``force``."""
    if not record or record["status"] not in FINISHED:
        return True
    return bool(retrain_before) and finished_before(record, parse_utc(retrain_before))


def run_class(cfg):
    """The training loop a config's model needs: planners share ``Run``; the mapper has its own."""
    if cfg.model == "mapper":
        return MapperRun
    return Run


def _replace(new, old) -> None:
    """Swap a completed retrain into the stored run's place (the old run is deleted last)."""
    trash = old.with_name(f".old-{old.name}")
    shutil.rmtree(trash, ignore_errors=True)
    os.replace(old, trash)
    os.replace(new, old)
    shutil.rmtree(trash, ignore_errors=True)


def parse_utc(when: str) -> datetime:
    """An ISO date or date-time (``2026-12-16`` or ``2026-12-16T18:00``), read as UTC when it names no zone."""
    try:
        t = datetime.fromisoformat(str(when))
    except ValueError:
        raise SPTError(f"retrain-before {when!r}: not an ISO date or time (e.g. 2026-12-16 or 2026-12-16T18:00)") from None
    return t if t.tzinfo else t.replace(tzinfo=timezone.utc)


def finished_before(record: dict, cutoff: datetime) -> bool:
    """Whether a stored run finished before ``cutoff``; a record older than the ``finished_at`` field counts as before."""
    stamp = record.get("finished_at")
    return stamp is None or parse_utc(stamp) < cutoff
