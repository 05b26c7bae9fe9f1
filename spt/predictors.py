"""Reference predictors usable wherever a model is: the sanity rows of every table."""
from __future__ import annotations

import numpy as np

from .datasets import PlanningData
from .errors import SPTError
from .metrics import heuristic_distance


def oracle(data: PlanningData) -> np.ndarray:
    """The true distances, in the reproduction's encoding (-1 on obstacles and unreachable cells)."""
    return np.where(data.labels < 0, -1, data.labels).astype(np.float32)


def euclidean(data: PlanningData) -> np.ndarray:
    return heuristic_distance(data.goals, data.map_size, data.wrap, "euclidean").astype(np.float32)


def manhattan(data: PlanningData) -> np.ndarray:
    return heuristic_distance(data.goals, data.map_size, data.wrap, "manhattan").astype(np.float32)


REFERENCE = {"oracle": oracle, "euclidean": euclidean, "manhattan": manhattan}


def reference_predict(name: str, data: PlanningData) -> np.ndarray:
    if name not in REFERENCE:
        raise SPTError(f"unknown reference predictor {name!r}; choose one of {', '.join(REFERENCE)}")
    return REFERENCE[name](data)
