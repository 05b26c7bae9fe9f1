"""The trainer: one config in, one stored run out; resumable at any moment, idempotent when complete."""
from __future__ import annotations

import math
import os
import random
import shutil
import time

import numpy as np
import torch
import torch.nn.functional as F
from tqdm.auto import tqdm

from .config import TrainConfig
from .datasets import load_or_make_splits
from .errors import SPTError
from .inference import default_device, model_inputs, predict
from .metrics import evaluate, optimal_actions
from .models import build_model, model_kwargs
from .runs import RunLock, RunStore, code_version, data_dir, save_torch, write_json

CHECKPOINT_SECONDS = 120  # also save resumable state this often (wall clock; does not change results)


class Interrupted(Exception):
    """Raised by the test hook ``stop_after_steps`` to simulate a kill."""


def set_seed(seed: int) -> None:
    """The one seeding function every entry point uses."""
    random.seed(seed)
    np.random.seed(seed % 2**32)
    torch.manual_seed(seed)


def loss_fn(kind: str, out: torch.Tensor, labels: torch.Tensor, wrap: bool = False) -> torch.Tensor:
    """mse_all / mse_free for distance outputs; ce_action for action scores (B, 4, M, M)."""
    if kind == "mse_all":
        target = torch.where(labels < 0, -1.0, labels.float())
        return F.mse_loss(out.float(), target)
    if kind == "mse_free":
        mask = labels >= 0
        return ((out.float() - labels.float()) ** 2)[mask].mean()
    if kind == "ce_action":  # cross-entropy against a uniform target over the set of optimal actions
        opt = torch.from_numpy(optimal_actions(labels.cpu().numpy(), wrap)).to(out.device)
        counted = opt.any(dim=1)
        logp = F.log_softmax(out.float(), dim=1)
        target = opt.float() / opt.sum(dim=1, keepdim=True).clamp(min=1)
        return -(target * logp).sum(dim=1)[counted].mean()
    raise ValueError(kind)


def make_optimizer(cfg: TrainConfig, model):
    if cfg.optimizer == "sgd":
        return torch.optim.SGD(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    if cfg.optimizer == "adamw":
        return torch.optim.AdamW(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    return torch.optim.RMSprop(model.parameters(), lr=cfg.lr, eps=1e-6, weight_decay=cfg.weight_decay)


def lr_at(cfg: TrainConfig, step: int, steps_per_epoch: int) -> float:
    if cfg.lr_schedule == "step":
        return cfg.lr * cfg.lr_decay ** (step // steps_per_epoch)
    if cfg.lr_schedule == "constant":
        return cfg.lr
    total = cfg.epochs * steps_per_epoch
    warmup = min(cfg.warmup_steps, total // 10)  # short runs (smoke) keep most of their steps
    if step < warmup:
        return cfg.lr * (step + 1) / warmup
    frac = (step - warmup) / max(1, total - warmup)
    return cfg.lr * 0.5 * (1 + math.cos(math.pi * min(1.0, frac)))


def _wandb(cfg, mode):
    if mode == "disabled" or os.environ.get("CI") or os.environ.get("WANDB_MODE") == "disabled":
        return None
    try:
        import wandb
    except ImportError:
        return None
    folder = data_dir() / "wandb"
    folder.mkdir(parents=True, exist_ok=True)
    return wandb.init(project="spt-book", name=cfg.run_name, id=cfg.run_name, resume="allow", dir=str(folder),
                      mode=mode, config=cfg.to_dict(), settings=wandb.Settings(silent=True))


def init_weights(model, store: RunStore, name: str) -> None:
    """Load another run's best weights into ``model`` (fixed positional encodings are rebuilt for its size)."""
    path = store.root / name / "best.pt"
    if not path.is_file():
        raise SPTError(f"init_from run {name} has no best.pt in {store.root}; train that run first")
    ckpt = torch.load(path, map_location="cpu", weights_only=False)
    if ckpt.get("model_name") != type(model).__name__.lower():
        raise SPTError(f"init_from run {name} holds a {ckpt.get('model_name')} model, not a {type(model).__name__}")
    state, own, learned = ckpt["state_dict"], model.state_dict(), dict(model.named_parameters())
    fixed = {k for k, v in state.items() if k.endswith("pos_encoder.pe") and k in own and own[k].shape != v.shape
             and k not in learned}
    state = {k: v for k, v in state.items() if k not in fixed}
    try:
        missing, unexpected = model.load_state_dict(state, strict=False)
    except RuntimeError as e:
        raise SPTError(f"init_from run {name} does not fit this model: {str(e).splitlines()[0]}") from None
    if unexpected or set(missing) - fixed:
        raise SPTError(f"init_from run {name} does not fit this model ({len(set(missing) - fixed)} missing, "
                       f"{len(unexpected)} unexpected tensors)")


def _evaluate_split(model, split, cfg, device):
    pred = predict(model, split, device=device)
    with torch.no_grad():
        loss = float(loss_fn(cfg.loss, torch.from_numpy(pred), torch.from_numpy(split.labels), split.wrap))
    return loss, evaluate(pred, split.labels, split.goals, split.wrap)


def train(cfg: TrainConfig, store: RunStore | None = None, force: bool = False, progress: bool = True,
          wandb_mode: str = "offline", device=None, stop_after_steps: int | None = None) -> dict:
    """Train ``cfg`` (or resume it, or return its stored result) and return its run record."""
    store = store or RunStore()
    record = store.record(cfg)
    if record and record["status"] in ("complete", "diverged") and not force:
        return record
    with RunLock(store.folder(cfg)):
        return _train(cfg, store, force, progress, wandb_mode, device, stop_after_steps)


def _train(cfg, store, force, progress, wandb_mode, device, stop_after_steps) -> dict:
    folder = store.folder(cfg)
    if force and folder.exists():
        for path in folder.iterdir():
            if path.name != "lock":
                shutil.rmtree(path) if path.is_dir() else path.unlink()
    device = torch.device(device) if device else default_device()
    set_seed(cfg.seed)
    splits = load_or_make_splits(cfg.data, root=data_dir() / "datasets", progress=progress)
    train_set, val_set, test_set = splits["train"], splits["val"], splits["test"]
    if cfg.train_maps:
        train_set = train_set.subset(slice(0, cfg.train_maps))
    if cfg.val_maps:
        val_set = val_set.subset(slice(0, cfg.val_maps))
    model = build_model(cfg.model, cfg.map_size, **model_kwargs(cfg)).to(device)
    if cfg.init_from:
        init_weights(model, store, cfg.init_from)
    opt = make_optimizer(cfg, model)
    N, bs = len(train_set), cfg.batch_size
    steps_per_epoch = max(1, math.ceil(N / bs))
    total_steps = cfg.epochs * steps_per_epoch
    eval_steps = {round(steps_per_epoch * (e + (i + 1) / cfg.evals_per_epoch))
                  for e in range(cfg.epochs) for i in range(cfg.evals_per_epoch)}
    state_path = folder / "state.pt"
    base = dict(name=cfg.run_name, config=cfg.to_dict(), **code_version(), device=str(device),
                data={s: d.sha256 for s, d in splits.items()},
                data_sizes={s: len(d) for s, d in splits.items()},
                used_sizes=dict(train=len(train_set), val=len(val_set), test=len(test_set)),
                removed_duplicates={s: d.manifest.get("removed_duplicates", 0) for s, d in splits.items()})
    if state_path.is_file():
        st = torch.load(state_path, map_location="cpu", weights_only=False)
        model.load_state_dict(st["model"])
        opt.load_state_dict(st["optimizer"])
        torch.set_rng_state(st["torch_rng"])
        step, history, best, train_seconds = st["step"], st["history"], st["best"], st["train_seconds"]
        loss_sum, loss_n = st["loss_sum"], st["loss_n"]
    else:
        step, history, best, train_seconds, loss_sum, loss_n = 0, [], None, 0.0, 0.0, 0
        write_json(folder / "run.json", dict(base, status="running", history=[]))

    def save_state():
        save_torch(state_path, dict(model=model.state_dict(), optimizer=opt.state_dict(), step=step,
                                    torch_rng=torch.get_rng_state(), history=history, best=best,
                                    train_seconds=train_seconds, loss_sum=loss_sum, loss_n=loss_n))
        write_json(folder / "run.json", dict(base, status="running", history=history, best=best))

    run = _wandb(cfg, wandb_mode)
    obstacles, goals, labels = train_set.obstacles, train_set.goals, train_set.labels
    bar = tqdm(total=total_steps, initial=step, desc=cfg.run_name, unit="step", disable=not progress)
    model.train()
    last_save = time.time()
    t0 = time.perf_counter()
    order_epoch, order = -1, None
    while step < total_steps:
        epoch, k = divmod(step, steps_per_epoch)
        if epoch != order_epoch:  # the epoch's shuffle depends on (seed, epoch) only, so resuming repeats it
            order_epoch, order = epoch, np.random.default_rng([cfg.seed, epoch]).permutation(N)
        idx = order[k * bs:(k + 1) * bs]
        x = model_inputs(obstacles[idx], goals[idx]).to(device)
        y = torch.from_numpy(labels[idx]).to(device)
        for group in opt.param_groups:
            group["lr"] = lr_at(cfg, step, steps_per_epoch)
        loss = loss_fn(cfg.loss, model(x), y, train_set.wrap)
        if not torch.isfinite(loss):
            rec = dict(base, status="diverged", diverged_at_step=step, history=history, best=best,
                       train_seconds=train_seconds + time.perf_counter() - t0)
            write_json(folder / "run.json", rec)
            state_path.unlink(missing_ok=True)
            bar.close()
            if run:
                run.finish(exit_code=1)
            return rec
        opt.zero_grad(set_to_none=True)
        loss.backward()
        if cfg.grad_clip > 0:
            torch.nn.utils.clip_grad_norm_(model.parameters(), cfg.grad_clip)
        opt.step()
        step += 1
        loss_value = float(loss.detach())
        loss_sum, loss_n = loss_sum + loss_value, loss_n + 1
        bar.update(1)
        bar.set_postfix(loss=f"{loss_value:.3f}",
                        maps_s=f"{step * bs / max(1e-9, train_seconds + time.perf_counter() - t0):.0f}")
        if step in eval_steps or step == total_steps:
            val_loss, val = _evaluate_split(model, val_set, cfg, device)
            train_seconds += time.perf_counter() - t0
            t0 = time.perf_counter()
            point = dict(step=step, epoch=step / steps_per_epoch, samples=min(step * bs, cfg.epochs * N),
                         train_seconds=round(train_seconds, 2), train_loss=loss_sum / max(1, loss_n),
                         val_loss=val_loss, lr=opt.param_groups[0]["lr"],
                         **{f"val_{m}": val[m] for m in ("action_accuracy", "hard_action_accuracy", "pct_opt")})
            history.append(point)
            loss_sum, loss_n = 0.0, 0
            if run:
                run.log(point, step=step)
            if best is None or val_loss < best["val_loss"]:
                best = dict(step=step, epoch=point["epoch"], val_loss=val_loss)
                save_torch(folder / "best.pt", dict(state_dict=model.state_dict(), model_name=cfg.model,
                                                    map_size=cfg.map_size, model_kwargs=model_kwargs(cfg),
                                                    config=cfg.to_dict(), step=step))
            save_state()
            last_save = time.time()
        elif time.time() - last_save > CHECKPOINT_SECONDS:
            train_seconds += time.perf_counter() - t0
            t0 = time.perf_counter()
            save_state()
            last_save = time.time()
        if stop_after_steps is not None and step >= stop_after_steps:
            bar.close()
            raise Interrupted(f"stopped after {step} steps")
    bar.close()
    train_seconds += time.perf_counter() - t0
    best_model = torch.load(folder / "best.pt", map_location="cpu", weights_only=False)
    model.load_state_dict(best_model["state_dict"])
    test_loss, metrics = _evaluate_split(model, test_set, cfg, device)
    rec = dict(base, status="complete", history=history, best=best, train_seconds=round(train_seconds, 2),
               metrics=dict(metrics, test_loss=test_loss))
    write_json(folder / "run.json", rec)
    state_path.unlink(missing_ok=True)
    if run:
        run.summary.update(metrics)
        run.finish()
    return rec
