"""The training loop: one run in named parts (set-up, resume, step, evaluate, checkpoint, finish), its
losses, optimiser, learning-rate schedule and clock. ``spt.training.train.train`` picks the loop a config needs."""
from __future__ import annotations

import math
import os
import random
import sys
import time
from dataclasses import dataclass, field
from datetime import datetime, timezone

import numpy as np
import torch
from tqdm import tqdm  # plain text bars: no ipywidgets warning in notebooks, streamed by papermill

from spt.config import warmup_steps
from spt.data.datasets import load_or_make_splits
from spt.errors import SPTError
from spt.fileio import file_sha256
from spt.models.inference import default_device, load_weights, model_inputs, predict
from spt.data.augment import augment_batch
from spt.evaluation.metrics import evaluate, hard_cells
from spt.models import build_model, model_kwargs
from spt.store import (RunStore, Status, code_segments, code_version, data_dir, load_torch, read_json,
                       remove_stale_temporaries, save_torch, write_json)
from spt.machine import one_thread_gflops
from spt.training.objectives import difference_loss, loss_fn, lr_at, make_optimizer

CHECKPOINT_SECONDS = 120  # also save resumable state this often (wall clock; does not change results)


class Interrupted(Exception):
    """Raised by the test hook ``stop_after_steps`` to simulate a kill."""


def set_seed(seed: int) -> None:
    """The one seeding function every entry point uses."""
    random.seed(seed)
    np.random.seed(seed % 2**32)
    torch.manual_seed(seed)


class Clock:
    """Training time since the last tick: wall seconds, and CPU seconds over the threads torch uses
    (CPU-minutes: on an idle machine about the wall time; on a busy one, what the run really got)."""

    def __init__(self):
        self.threads = max(1, torch.get_num_threads())
        self.reset()

    def reset(self) -> None:
        self.wall, self.cpu = time.perf_counter(), time.process_time()

    def add_to(self, p) -> None:
        wall, cpu = time.perf_counter(), time.process_time()
        p.train_seconds += wall - self.wall
        p.cpu_seconds += (cpu - self.cpu) / self.threads
        self.wall, self.cpu = wall, cpu

    def cpu_seconds(self, p) -> float:
        """The run's CPU seconds so far, this tick included."""
        return p.cpu_seconds + (time.process_time() - self.cpu) / self.threads


def _wandb(cfg, mode, run_id: str):
    if mode == "disabled" or os.environ.get("CI") or os.environ.get("WANDB_MODE") == "disabled":
        return None
    try:
        import wandb  # W&B loads only for a run that logs to it
    except ImportError:
        return None
    folder = data_dir()  # wandb writes under <dir>/wandb/: data/wandb/offline-run-*
    folder.mkdir(parents=True, exist_ok=True)
    return wandb.init(project=os.environ.get("WANDB_PROJECT", "spt-book"), entity=os.environ.get("WANDB_ENTITY"),
                      name=cfg.run_name, id=run_id, resume="allow", dir=str(folder),
                      mode=mode, config=logged_config(cfg), settings=wandb.Settings(silent=True))


SPT_ONLY = ("d_model", "heads", "layers", "ff", "dropout", "attn_dropout", "encoder_depth", "pos_encoding", "norm",
            "output_scale")
BASELINE_ONLY = ("hidden", "iterations", "kernel", "q_channels", "forget_bias")
MAPPER_ONLY = ("mapper_loss", "planner_run", "views_per_map", "image_size", "mapper_inputs", "depth_noise",
               "label_noise", "sparse_paths", "test_maps", "pose_noise", "heading_noise", "mapper_init", "mapper_pool")


def logged_config(cfg) -> dict:
    """The config fields that mean something for this run's model (what W&B shows)."""
    drop = set(MAPPER_ONLY) if cfg.model != "mapper" else set()
    drop |= set(BASELINE_ONLY) if cfg.model in ("spt", "repro_spt", "mapper") else set(SPT_ONLY)
    return {k: v for k, v in cfg.to_dict().items() if k not in drop}


def init_weights(model, store: RunStore, name: str) -> None:
    """Load another run's best weights into ``model`` (fixed positional encodings are rebuilt for its size)."""
    path = store.checkpoint(name)
    if not path.is_file():
        stored = (path.parent / "run.json").is_file()
        raise SPTError(f"init_from run {name} has no best.pt in {store.root}; " + (
            "its record is stored without its checkpoint (a run trained before checkpoints were committed): retrain it with "
            "`spt train --force` and its config" if stored else "train that run first"))
    load_weights(model, load_torch(path), f"init_from run {name}")


CONSTANT_SPREAD = 1e-6  # outputs whose spread over maps and cells is below this are one constant policy


def output_spread(pred: np.ndarray) -> float:
    """How much a model's outputs vary over maps and cells: the standard deviation of each output channel over
    every map and cell, averaged over channels (0 for a model that answers every input the same)."""
    if pred.ndim == 3:
        pred = pred[:, None]
    return float(pred.reshape(len(pred), pred.shape[1], -1).std(axis=(0, 2)).mean()) if len(pred) else 0.0


def evaluate_split(model, split, cfg, device, intervals=False):
    """(loss, metrics) of ``model`` on ``split`` as the trainer scores it (``spt verify`` re-scores the same way)."""
    pred = predict(model, split, device=device)
    with torch.no_grad():
        loss = float(loss_fn(cfg.loss, torch.from_numpy(pred), torch.from_numpy(split.labels), split.wrap))
    metrics = evaluate(pred, split.labels, split.goals, split.wrap, intervals=intervals)
    return loss, dict(metrics, output_spread=output_spread(pred))


def utc_now() -> str:
    """This moment in UTC, to the second, as ISO text (a run record's ``finished_at``)."""
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


@dataclass
class _Progress:
    """What a checkpoint must hold to resume bit-identically."""
    step: int = 0
    history: list = field(default_factory=list)
    best: dict | None = None
    train_seconds: float = 0.0
    loss_sum: float = 0.0
    loss_n: int = 0
    cpu_seconds: float = 0.0


class Run:
    """One training run in named parts: set-up, resume, step, evaluate, checkpoint, finish."""

    def __init__(self, cfg, store, folder, device, progress, wandb_mode, forced=False):
        self.cfg, self.store, self.folder, self.show = cfg, store, folder, progress
        self.device = torch.device(device) if device else default_device()
        self.wandb_mode = wandb_mode
        self.wandb_id = f"{cfg.run_name}-r{int(time.time())}" if forced else cfg.run_name
        self.state_path = folder / "state.pt"
        self.base = None

    # -- set-up -------------------------------------------------------------------------------
    def setup(self):
        cfg = self.cfg
        folder = self.folder
        folder.mkdir(parents=True, exist_ok=True)
        remove_stale_temporaries(folder)  # we hold the lock: any temporary file is a killed writer's
        set_seed(cfg.seed)
        splits = load_or_make_splits(cfg.data, root=data_dir() / "datasets", progress=self.show)
        self.train_set, self.val_set, self.test_set = splits["train"], splits["val"], splits["test"]
        if cfg.train_maps:
            self.train_set = self.train_set.subset(slice(0, cfg.train_maps))
        if cfg.val_maps:
            self.val_set = self.val_set.subset(slice(0, cfg.val_maps))
        self.model = build_model(cfg.model, cfg.map_size, **model_kwargs(cfg)).to(self.device)
        if cfg.init_from:
            init_weights(self.model, self.store, cfg.init_from)
        self.opt = make_optimizer(cfg, self.model)
        self.N = len(self.train_set)
        self.steps_per_epoch = max(1, math.ceil(self.N / (cfg.batch_size * cfg.grad_accumulation)))
        self.total_steps = cfg.epochs * self.steps_per_epoch
        self.eval_steps = {round(self.steps_per_epoch * (e + (i + 1) / cfg.evals_per_epoch))
                           for e in range(cfg.epochs) for i in range(cfg.evals_per_epoch)}
        self.base = dict(name=cfg.run_name, config=cfg.to_dict(), **code_version(), device=str(self.device),
                         data={s: d.sha256 for s, d in splits.items()},
                         data_sizes={s: len(d) for s, d in splits.items()},
                         used_sizes=dict(train=len(self.train_set), val=len(self.val_set), test=len(self.test_set)),
                         removed_duplicates={s: d.manifest.get("removed_duplicates", 0) for s, d in splits.items()})
        if self.device.type == "cpu":  # how fast one core was when this run (last) started; the median of this
            start = self.core_speed()    # and of every validation's measurement replaces it as the record is written
            self.base["machine"] = dict(one_thread_matmul_gflops=start, one_thread_matmul_gflops_at_start=start,
                                        clock="thread_cpu")
        if cfg.init_from:  # which version of the parent this run started from (it may be retrained later)
            self.base["parent"] = dict(run=cfg.init_from, checkpoint_sha256=file_sha256(
                self.store.checkpoint(cfg.init_from)))

    # -- resume ---------------------------------------------------------------------------------
    def resume(self) -> _Progress:
        if self.state_path.is_file():
            try:
                st = load_torch(self.state_path)
                self.model.load_state_dict(st["model"])
                self.opt.load_state_dict(st["optimizer"])
                torch.set_rng_state(st["torch_rng"])
                segments = code_segments(self.folder / "run.json", self.base, st["step"])
                if segments:
                    self.base["code_segments"] = segments
                return _Progress(st["step"], st["history"], st["best"], st["train_seconds"], st["loss_sum"],
                                 st["loss_n"], st.get("cpu_seconds", st["train_seconds"]))
            except (SPTError, KeyError, RuntimeError, ValueError) as e:
                print(f"spt: warning: {self.state_path} is damaged ({str(e).splitlines()[0][:120]}); "
                      f"training {self.cfg.run_name} again from the start", file=sys.stderr)
                self.state_path.unlink(missing_ok=True)
                self.setup()  # fresh model, optimiser and seed, exactly as an uninterrupted run starts
        self.write_record(Status.RUNNING, _Progress())
        return _Progress()

    # -- one step -------------------------------------------------------------------------------
    def batch(self, step: int, order: np.ndarray, part: int = 0):
        """Micro-batch ``part`` of step ``step`` (``grad_accumulation`` parts a step, ``batch_size`` maps each)."""
        cfg, data = self.cfg, self.train_set
        k = (step % self.steps_per_epoch) * cfg.grad_accumulation + part
        idx = order[k * cfg.batch_size:(k + 1) * cfg.batch_size]
        obs, goals, lab = data.obstacles[idx], data.goals[idx], data.labels[idx]
        if cfg.augment == "d8":  # the draw depends on (seed, step) only, so resuming repeats it
            obs, goals, lab = augment_batch(obs, goals, lab, np.random.default_rng([cfg.seed, 8, step]), data.wrap)
        weight = None
        if cfg.hard_weight > 0:
            weight = torch.from_numpy(1.0 + cfg.hard_weight * hard_cells(lab, goals, data.wrap)).float()
            weight = weight.to(self.device)
        x = model_inputs(obs, goals).to(self.device)
        return x, torch.from_numpy(np.ascontiguousarray(lab)).to(self.device), weight

    def step(self, step: int, order: np.ndarray, budget_used: float | None = None) -> torch.Tensor:
        """One optimiser step: the mean loss of ``grad_accumulation`` micro-batches (as the reproduction's Lightning
        code accumulated 10 batches of 20), clipped, applied."""
        for group in self.opt.param_groups:
            group["lr"] = lr_at(self.cfg, step, self.steps_per_epoch, budget_used)
        self.opt.zero_grad(set_to_none=True)
        parts, total = self.cfg.grad_accumulation, 0.0
        for part in range(parts):
            x, y, weight = self.batch(step, order, part)
            if not len(x):
                break  # the epoch's last step may hold fewer micro-batches
            with torch.autocast(self.device.type, dtype=torch.bfloat16, enabled=self.cfg.precision == "bf16"):
                out = self.model(x)
            out = out.float()
            loss = loss_fn(self.cfg.loss, out, y, self.train_set.wrap, weight)
            if self.cfg.diff_weight > 0:
                loss = loss + self.cfg.diff_weight * difference_loss(out, y, self.train_set.wrap)
            if not torch.isfinite(loss):
                return loss
            (loss / parts).backward()
            total += float(loss.detach()) / parts
        loss = torch.tensor(total)
        if self.cfg.grad_clip > 0:
            torch.nn.utils.clip_grad_norm_(self.model.parameters(), self.cfg.grad_clip)
        self.opt.step()
        return loss

    # -- evaluate and checkpoint ------------------------------------------------------------------
    def evaluate_point(self, p: _Progress, clock: Clock) -> dict:
        val_loss, val = self.evaluate(self.val_set)
        core = self.core_speed()
        clock.add_to(p)  # validation time counts as training time (it is spent to choose the checkpoint)
        point = dict(step=p.step, epoch=p.step / self.steps_per_epoch,
                     samples=min(p.step * self.cfg.batch_size * self.cfg.grad_accumulation, self.cfg.epochs * self.N),
                     train_seconds=round(p.train_seconds, 2), cpu_seconds=round(p.cpu_seconds, 2),
                     train_loss=p.loss_sum / max(1, p.loss_n),
                     val_loss=val_loss, lr=self.opt.param_groups[0]["lr"],
                     **{f"val_{m}": val[m] for m in self.VAL_METRICS if m in val},
                     **({} if core is None else dict(core_gflops=core)))
        if "output_spread" in val:  # the mapper's loop scores its own way
            point["output_spread"] = val["output_spread"]
        if val.get("output_spread", 1.0) < CONSTANT_SPREAD:
            point["constant_output"] = True
            print(f"spt: warning: {self.cfg.run_name} gives the same output for every map and cell at step {p.step} "
                  f"(spread {val['output_spread']:.2g}): a constant policy, not a planner", file=sys.stderr)
        p.history.append(point)
        p.loss_sum, p.loss_n = 0.0, 0
        if p.best is None or val_loss < p.best["val_loss"]:
            p.best = dict(step=p.step, epoch=point["epoch"], val_loss=val_loss)
            save_torch(self.folder / "best.pt", dict(state_dict=self.model.state_dict(), model_name=self.cfg.model,
                                                     map_size=self.cfg.map_size, model_kwargs=model_kwargs(self.cfg),
                                                     config=self.cfg.to_dict(), step=p.step))
        return point

    VAL_METRICS = ("action_accuracy", "hard_action_accuracy", "pct_opt")

    def evaluate(self, split, intervals: bool = False):
        """(loss, metrics) of the current model on a split."""
        return evaluate_split(self.model, split, self.cfg, self.device, intervals=intervals)

    def checkpoint(self, p: _Progress) -> None:
        save_torch(self.state_path, dict(model=self.model.state_dict(), optimizer=self.opt.state_dict(), step=p.step,
                                         torch_rng=torch.get_rng_state(), history=p.history, best=p.best,
                                         train_seconds=p.train_seconds, loss_sum=p.loss_sum, loss_n=p.loss_n,
                                         cpu_seconds=p.cpu_seconds))
        self.write_record(Status.RUNNING, p)

    def core_speed(self) -> float | None:
        """One core's matmul GFLOP/s now (``spt.machine.one_thread_gflops``), on a CPU run; None on an accelerator."""
        if self.device.type != "cpu":
            return None
        return round(one_thread_gflops(), 1)

    def write_record(self, status: Status, p: _Progress, **extra) -> dict:
        rec = dict(self.base, status=status.value, history=p.history, best=p.best, **extra)
        speeds = [h["core_gflops"] for h in p.history if "core_gflops" in h]
        if speeds and "machine" in rec:  # the run's figure: the median over its start and every validation
            start = self.base["machine"]["one_thread_matmul_gflops_at_start"]
            rec["machine"] = dict(self.base["machine"], one_thread_matmul_gflops=round(float(np.median([start, *speeds])), 1))
        write_json(self.folder / "run.json", rec)
        return rec

    def mark_failed(self, error: Exception) -> None:
        """An unexpected error after the record was written: say so instead of "running" forever."""
        if self.base and (self.folder / "run.json").is_file():
            try:
                rec = read_json(self.folder / "run.json")
                rec.update(status=Status.FAILED.value, error=f"{type(error).__name__}: {error}"[:300])
                write_json(self.folder / "run.json", rec)
            except SPTError:
                pass

    # -- the loop ---------------------------------------------------------------------------------
    def fit(self, stop_after_steps=None) -> dict:
        threads = torch.get_num_threads()
        if self.cfg.threads:
            torch.set_num_threads(self.cfg.threads)
        try:
            return self._fit(stop_after_steps)
        finally:
            torch.set_num_threads(threads)

    def _fit(self, stop_after_steps=None) -> dict:
        self.setup()
        p = self.resume()
        cfg = self.cfg
        budget = cfg.budget_minutes * 60  # CPU seconds; 0 = train the configured epochs
        run = _wandb(cfg, self.wandb_mode, self.wandb_id)
        bar = tqdm(total=self.total_steps, initial=p.step, desc=cfg.run_name, unit="step", disable=not self.show)
        self.model.train()
        last_save, clock = time.time(), Clock()
        order_epoch, order = -1, None
        try:
            while p.step < self.total_steps:
                epoch = p.step // self.steps_per_epoch
                if epoch != order_epoch:  # the epoch's shuffle depends on (seed, epoch) only, so resuming repeats it
                    order_epoch, order = epoch, np.random.default_rng([cfg.seed, epoch]).permutation(self.N)
                used = clock.cpu_seconds(p) / budget if budget else None
                loss = self.step(p.step, order, used)
                if not torch.isfinite(loss):
                    clock.add_to(p)
                    self.state_path.unlink(missing_ok=True)
                    cause = f"training loss became {float(loss.detach())} at step {p.step} (lr {self.opt.param_groups[0]['lr']:.3g})"
                    if run:
                        run.finish(exit_code=1)
                    return self.write_record(Status.DIVERGED, p, diverged_at_step=p.step, divergence=cause,
                                             train_seconds=p.train_seconds, cpu_seconds=p.cpu_seconds)
                p.step += 1
                loss_value = float(loss.detach())
                p.loss_sum, p.loss_n = p.loss_sum + loss_value, p.loss_n + 1
                bar.update(1)
                bar.set_postfix(loss=f"{loss_value:.3f}", maps_s=f"{p.step * cfg.batch_size / max(1e-9, p.train_seconds + time.perf_counter() - clock.wall):.0f}")
                if run:
                    run.log({"train/loss": loss_value, "train/lr": self.opt.param_groups[0]["lr"]}, step=p.step)
                spent = clock.cpu_seconds(p)
                out_of_budget = budget and spent >= budget
                if budget:  # validate at even fractions of the budget, and where it runs out
                    due = out_of_budget or spent >= budget * (len(p.history) + 1) / cfg.budget_evals
                else:
                    due = p.step in self.eval_steps
                if due or p.step == self.total_steps:
                    point = self.evaluate_point(p, clock)
                    if run:
                        run.log({f"val/{k[4:]}" if k.startswith("val_") else k: v for k, v in point.items()},
                                step=p.step)
                    self.checkpoint(p)
                    last_save = time.time()
                    if out_of_budget:
                        break
                elif time.time() - last_save > CHECKPOINT_SECONDS:
                    clock.add_to(p)
                    self.checkpoint(p)
                    last_save = time.time()
                if stop_after_steps is not None and p.step >= stop_after_steps:
                    raise Interrupted(f"stopped after {p.step} steps")
        finally:
            bar.close()
        clock.add_to(p)
        return self.finish(p, run)

    def finish(self, p: _Progress, run) -> dict:
        cfg = self.cfg
        warmup = warmup_steps(cfg, self.total_steps)
        if cfg.budget_minutes and cfg.lr_schedule == "cosine" and not cfg.warmup_frac and p.step < warmup:
            print(f"spt: warning: {cfg.run_name} spent its budget inside its warmup ({p.step} of {warmup} steps); "
                  "set warmup_frac to size the warmup by the budget", file=sys.stderr)
        self.model.load_state_dict(load_torch(self.folder / "best.pt")["state_dict"])
        test_loss, metrics = self.evaluate(self.test_set, intervals=True)
        rec = self.write_record(Status.COMPLETE, p, train_seconds=round(p.train_seconds, 2),
                                cpu_seconds=round(p.cpu_seconds, 2), finished_at=utc_now(),
                                metrics=dict(metrics, test_loss=test_loss))
        self.state_path.unlink(missing_ok=True)
        if run:
            run.summary.update({f"test/{k}": v for k, v in metrics.items()})
            run.finish()
        return rec
