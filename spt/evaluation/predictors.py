"""Reference predictors usable wherever a model is: the sanity rows of every table."""
from __future__ import annotations

import numpy as np

from spt.data.datasets import PlanningData
from spt.errors import SPTError
from spt.evaluation.metrics import heuristic_distance


def oracle(data: PlanningData) -> np.ndarray:
    """The true distances, in the reproduction's encoding (-1 on obstacles and unreachable cells)."""
    return np.where(data.labels < 0, -1, data.labels).astype(np.float32)


def euclidean(data: PlanningData) -> np.ndarray:
    return heuristic_distance(data.goals, data.map_size, data.wrap, "euclidean").astype(np.float32)


def manhattan(data: PlanningData) -> np.ndarray:
    return heuristic_distance(data.goals, data.map_size, data.wrap, "manhattan").astype(np.float32)


def random_policy(data: PlanningData) -> np.ndarray:
    """Chance: a uniformly random valid action at every cell, as action scores ``(N, 4, M, M)``.

    Seeded by the data's hash, so a split always gets the same draw."""
    rng = np.random.default_rng(int(data.sha256[:8], 16) if data.sha256 else 0)
    return rng.random((len(data.labels), 4, data.map_size, data.map_size)).astype(np.float32)


def constant_policy(data: PlanningData) -> np.ndarray:
    """Chance: the same action everywhere (up; where up is blocked, the next valid one of right, down, left)."""
    scores = np.array([4, 3, 2, 1], dtype=np.float32)[None, :, None, None]
    return np.broadcast_to(scores, (len(data.labels), 4, data.map_size, data.map_size)).copy()


REFERENCE = {"oracle": oracle, "euclidean": euclidean, "manhattan": manhattan,
             "random": random_policy, "constant": constant_policy}
CHANCE = ("random", "constant")


def reference_predict(name: str, data: PlanningData) -> np.ndarray:
    if name not in REFERENCE:
        raise SPTError(f"unknown reference predictor {name!r}; choose one of {', '.join(REFERENCE)}")
    return REFERENCE[name](data)
