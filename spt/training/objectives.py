"""What a run minimises and how it steps: the losses, the optimiser and the learning-rate schedule of a config."""
from __future__ import annotations
import math
import torch
import torch.nn.functional as F
from spt.config import TrainConfig, warmup_steps
from spt.evaluation.metrics import optimal_actions


def loss_fn(kind: str, out: torch.Tensor, labels: torch.Tensor, wrap: bool = False,
            weight: torch.Tensor | None = None) -> torch.Tensor:
    """mse_all / mse_free for distance outputs; ce_action for action scores (B, 4, M, M).

    ``weight`` (B, M, M), where given, weighs each cell's squared error (mse_free only)."""
    if kind == "mse_all":
        target = torch.where(labels < 0, -1.0, labels.float())
        return F.mse_loss(out.float(), target)
    if kind == "mse_free":
        mask = labels >= 0
        sq = (out.float() - labels.float()) ** 2
        if weight is None:
            return sq[mask].mean()
        return (sq * weight)[mask].sum() / weight[mask].sum()
    if kind == "ce_action":  # cross-entropy against a uniform target over the set of optimal actions
        opt = torch.from_numpy(optimal_actions(labels.cpu().numpy(), wrap)).to(out.device)
        counted = opt.any(dim=1)
        logp = F.log_softmax(out.float(), dim=1)
        target = opt.float() / opt.sum(dim=1, keepdim=True).clamp(min=1)
        return -(target * logp).sum(dim=1)[counted].mean()
    raise ValueError(kind)


def difference_loss(out: torch.Tensor, labels: torch.Tensor, wrap: bool = False) -> torch.Tensor:
    """Mean squared error of the step from each reachable cell to its reachable neighbours.

    The greedy action depends only on how a cell's neighbours compare, so this loss trains that
    comparison directly instead of the absolute distance (whose smooth errors do not change actions).
    """
    out, lab = out.float(), labels.float()
    ok = labels >= 0
    total, count = out.new_zeros(()), 0
    for dim in (-1, -2):
        if wrap:
            nxt = lambda t: torch.roll(t, -1, dims=dim)  # noqa: E731
            a, b, la, lb, va, vb = out, nxt(out), lab, nxt(lab), ok, nxt(ok)
        else:
            n = out.shape[dim]
            first = lambda t: t.narrow(dim, 0, n - 1)  # noqa: E731
            second = lambda t: t.narrow(dim, 1, n - 1)  # noqa: E731
            a, b, la, lb, va, vb = first(out), second(out), first(lab), second(lab), first(ok), second(ok)
        both = va & vb
        total = total + (((a - b) - (la - lb)) ** 2)[both].sum()
        count += int(both.sum())
    return total / max(1, count)


def make_optimizer(cfg: TrainConfig, model):
    if cfg.optimizer == "sgd":
        return torch.optim.SGD(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    if cfg.optimizer == "adamw":
        return torch.optim.AdamW(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    return torch.optim.RMSprop(model.parameters(), lr=cfg.lr, eps=1e-6, weight_decay=cfg.weight_decay)


def lr_at(cfg: TrainConfig, step: int, steps_per_epoch: int, budget_used: float | None = None) -> float:
    """The learning rate at ``step``; under a compute budget the cosine runs on ``budget_used`` (0..1) instead."""
    if cfg.lr_schedule == "step":
        return cfg.lr * cfg.lr_decay ** (step // steps_per_epoch)
    if cfg.lr_schedule == "constant":
        return cfg.lr
    total = cfg.epochs * steps_per_epoch
    if cfg.warmup_frac:  # the warmup as a share of the run: of its steps, or of its budget's clock
        used = (step + 1) / total if budget_used is None else budget_used
        if used < cfg.warmup_frac:
            return cfg.lr * used / cfg.warmup_frac
        return cfg.lr * 0.5 * (1 + math.cos(math.pi * min(1.0, (used - cfg.warmup_frac) / (1 - cfg.warmup_frac))))
    warmup = warmup_steps(cfg, total)
    if step < warmup:
        return cfg.lr * (step + 1) / warmup
    frac = (step - warmup) / max(1, total - warmup) if budget_used is None else budget_used
    return cfg.lr * 0.5 * (1 + math.cos(math.pi * min(1.0, frac)))
