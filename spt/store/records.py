"""Typed run records: what ``run.json`` holds, as a frozen object with its config rebuilt as a ``TrainConfig``.

``RunStore.run(cfg_or_name)`` and ``RunStore.runs(**match)`` return these; the dict API (``record``,
``list``, ``find``) stays for code that writes records. Metrics read through ``metric`` are NaN for a run
that did not complete, so tables never mix numbers with status strings by accident.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum

from spt.config import TrainConfig, effective_train_maps, warmup_steps
from spt.errors import SPTError
from spt.fileio import file_sha256
import pandas as pd


class Status(str, Enum):
    """A run's state in ``run.json``; ``INTERRUPTED`` is shown for a "running" run nobody is training."""
    COMPLETE = "complete"
    RUNNING = "running"
    DIVERGED = "diverged"
    FAILED = "failed"
    INTERRUPTED = "interrupted"


FINISHED = (Status.COMPLETE, Status.DIVERGED)  # a run in either state is done: training it again needs --force


@dataclass(frozen=True)
class RunRecord:
    name: str
    status: Status
    config: TrainConfig
    history: tuple = ()
    metrics: dict = field(default_factory=dict)
    best: dict | None = None
    train_seconds: float = math.nan
    cpu_seconds: float = math.nan
    git_commit: str = ""
    git_dirty: bool = False
    data: dict = field(default_factory=dict)
    parent: dict = field(default_factory=dict)
    machine: dict = field(default_factory=dict)  # one_thread_matmul_gflops: median over the run's start and validations
    finished_at: str = ""  # UTC ISO time the run completed ("" in records older than the field)

    @classmethod
    def from_dict(cls, rec: dict) -> "RunRecord":
        """A record from ``run.json``'s dict; a missing key or an unknown status is a one-line error."""
        try:
            status = Status(rec["status"])
            config = TrainConfig.from_dict(rec["config"])
            name = rec["name"]
        except KeyError as e:
            raise SPTError(f"run record {rec.get('name', '?')} lacks {e.args[0]!r}") from None
        except ValueError:
            raise SPTError(f"run record {rec.get('name', '?')} has an unknown status {rec.get('status')!r}") from None
        except (TypeError, SPTError) as e:
            raise SPTError(f"run record {rec.get('name', '?')} has a config this code cannot read ({e})") from None
        return cls(name=name, status=status, config=config, history=tuple(rec.get("history") or ()),
                   metrics=dict(rec.get("metrics") or {}), best=rec.get("best"),
                   train_seconds=_number(rec.get("train_seconds")), cpu_seconds=_number(rec.get("cpu_seconds")),
                   git_commit=rec.get("git_commit", ""), git_dirty=bool(rec.get("git_dirty", False)),
                   data=dict(rec.get("data") or {}), parent=dict(rec.get("parent") or {}),
                   machine=dict(rec.get("machine") or {}), finished_at=rec.get("finished_at") or "")

    @property
    def complete(self) -> bool:
        return self.status is Status.COMPLETE

    @property
    def core_gflops(self) -> float:
        """One core's matmul GFLOP/s as the run recorded it (NaN in records older than the figure)."""
        return _number(self.machine.get("one_thread_matmul_gflops"))

    @property
    def core_clock(self) -> str:
        """How that figure was timed: "thread_cpu" (the median over the run's validations), "wall" (once, at the
        start, in records older than the clock field), "" where there is no figure."""
        return self.machine.get("clock", "wall") if "one_thread_matmul_gflops" in self.machine else ""

    def metric(self, name: str) -> float:
        """A test metric of a completed run; NaN otherwise (or where the run has no such metric)."""
        return _number(self.metrics.get(name)) if self.complete else math.nan

    @property
    def minutes(self) -> float:
        return self.train_seconds / 60

    @property
    def maps_seen(self) -> float:
        """Training maps the run processed, counting repeats (from its last history point; NaN without one)."""
        samples = self.history[-1].get("samples") if self.history else None
        return float(samples) if samples else math.nan

    @property
    def warmup_share(self) -> float:
        """The share of the run's training spent in its learning-rate warm-up: ``warmup_frac`` where it is set,
        else the warm-up's steps over the steps taken (1.0: the run never left it); NaN without a warm-up."""
        cfg = self.config
        if cfg.lr_schedule != "cosine" or not self.history:
            return math.nan
        if cfg.warmup_frac:
            return cfg.warmup_frac
        return min(1.0, self.warmup_steps / max(1, self.history[-1]["step"]))

    @property
    def warmup_steps(self) -> int:
        """The steps of a warm-up sized in steps: ``warmup_steps``, at most a tenth of the configured steps."""
        cfg = self.config
        return warmup_steps(cfg, cfg.epochs * max(1, math.ceil(effective_train_maps(cfg) / cfg.batch_size)))

    @property
    def signature(self) -> str:
        """Name, code commit and training clock: changes when a run is retrained under the same name (``--force``),
        so a result cached from the run can tell that it is stale."""
        return f"{self.name}@{self.git_commit[:12]}:{self.train_seconds:.2f}"

    def ancestors(self, store) -> list:
        """The records this run was fine-tuned from, parent first (a None entry where a parent is not stored)."""
        out, rec = [], self
        while rec is not None and rec.config.init_from:
            rec = store.run(rec.config.init_from)
            out.append(rec)
        return out

    def parent_changed(self, store) -> bool | None:
        """For a fine-tuned run: True when its parent's checkpoint is no longer the one this run started from
        (the parent was retrained), False when it is, None when that cannot be told (no parent, parent
        checkpoint not here, or a record older than this field)."""
        started = self.parent.get("checkpoint_sha256")
        if not self.config.init_from or not started:
            return None
        path = store.checkpoint(self.config.init_from)
        return file_sha256(path) != started if path.is_file() else None

    @property
    def history_frame(self):
        """The validation history as a DataFrame, one row per evaluation, with ``train_minutes`` and ``cpu_minutes``."""
        df = pd.DataFrame(list(self.history))
        if len(df):
            df["train_minutes"] = df["train_seconds"] / 60
            if "cpu_seconds" in df:
                df["cpu_minutes"] = df["cpu_seconds"] / 60
        return df

    @property
    def best_point(self) -> dict:
        """The history point of the chosen checkpoint ({} when there is none)."""
        step = (self.best or {}).get("step")
        return next((h for h in self.history if h.get("step") == step), {})


def _number(v) -> float:
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else math.nan
