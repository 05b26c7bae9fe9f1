"""The planning loss a mapper meets through a frozen SPT: the loss, and its gradient at obstacle and at free cells,
for soft maps between empty and true (the true map scaled by ``a``) and for uniform maps (every cell ``p``).

A mapper trained by the planning loss alone only learns where this gradient tells obstacles from free cells (negative
at obstacles: more obstacle there lowers the loss; positive at free cells). Kept in the evaluation store per planner
and map sample."""
from __future__ import annotations

import hashlib
import json

import numpy as np
import pandas as pd
import torch

from spt.data.datasets import PlanningData, array_hash
from spt.models.inference import load_run_model
from spt.models.mapper import planner_input
from spt.store import RunStore, cached_json, eval_folder

SCALES = (0.0, 0.05, 0.12, 0.25, 0.5, 0.75, 1.0)
UNIFORM = (0.1, 0.2, 0.25, 0.3, 0.35, 0.4, 0.5)


def loss_and_gradient(planner, soft: torch.Tensor, maps: PlanningData) -> dict:
    """The planning loss (MSE on reachable cells, as ``mapper_loss=planning`` trains) of a soft map ``(N, M, M)`` and
    its gradient's mean at the true obstacle cells and at the free cells."""
    soft = soft.detach().clone().requires_grad_(True)
    labels = torch.from_numpy(maps.labels.astype(np.float32))
    mask = labels >= 0
    dist = planner(planner_input(soft, torch.from_numpy(maps.goals.astype(np.int64))))
    loss = ((dist - labels) ** 2)[mask].mean()
    loss.backward()
    obstacles = torch.from_numpy(maps.obstacles > 0)
    return dict(loss=float(loss.detach()), grad_obstacles=float(soft.grad[obstacles].mean()),
                grad_free=float(soft.grad[~obstacles].mean()))


def planning_loss_landscape(planner_run: str, maps: PlanningData, scales=SCALES, uniform=UNIFORM) -> pd.DataFrame:
    """One row per soft map: ``map`` ("true map x a" or "uniform p"), its value, the loss and the two gradients."""
    folder = RunStore().resolve(planner_run)
    points = hashlib.sha256(json.dumps([list(scales), list(uniform)]).encode()).hexdigest()[:8]
    key = f"landscape-{folder.name}-{len(maps)}-{array_hash(maps.obstacles, maps.goals, maps.labels)[:12]}-{points}"

    def compute():
        torch.manual_seed(0)
        planner = load_run_model(folder, "cpu")
        for q in planner.parameters():
            q.requires_grad_(False)
        true = torch.from_numpy(maps.obstacles).float()
        rows = [dict(map="true map x a", value=a, **loss_and_gradient(planner, true * a, maps)) for a in scales]
        rows += [dict(map="uniform p", value=p, **loss_and_gradient(planner, torch.full_like(true, p), maps))
                 for p in uniform]
        return dict(planner_run=folder.name, maps=len(maps), rows=rows)
    rows = cached_json(eval_folder() / f"{key}.json", compute)["rows"]
    return pd.DataFrame(rows, columns=["map", "value", "loss", "grad_obstacles", "grad_free"])


def live_zone(landscape: pd.DataFrame) -> tuple:
    """The uniform probabilities at which the gradient tells obstacles from free cells (negative at obstacles,
    positive at free cells): where a mapper's initial map must sit for the planning loss to teach it."""
    u = landscape[landscape["map"] == "uniform p"]
    return tuple(u.loc[(u.grad_obstacles < 0) & (u.grad_free > 0), "value"])
