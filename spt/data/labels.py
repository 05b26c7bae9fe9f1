"""Shortest-path labels: 4-connected unit steps from every cell to the goal, by batched BFS.

Encoding of the label arrays (int16):
- ``d >= 0``: number of unit steps to the goal (0 at the goal);
- ``OBSTACLE`` (-1): a blocked cell;
- ``UNREACHABLE`` (-2): a free cell with no path to the goal.
"""
from __future__ import annotations

import numpy as np

OBSTACLE = -1
UNREACHABLE = -2
CHUNK = 2048

# (row, col) offsets of the four actions: up, right, down, left. The order is also the tie rule.
ACTIONS = np.array([(-1, 0), (0, 1), (1, 0), (0, -1)])


def shift(a: np.ndarray, dr: int, dc: int, wrap: bool, fill=False) -> np.ndarray:
    """``out[..., r, c] = a[..., r + dr, c + dc]``; out of range gives ``fill`` unless ``wrap``."""
    if wrap:
        return np.roll(a, (-dr, -dc), axis=(-2, -1))
    out = np.full_like(a, fill)
    M0, M1 = a.shape[-2], a.shape[-1]
    rs, rd = (slice(dr, M0), slice(0, M0 - dr)) if dr >= 0 else (slice(0, M0 + dr), slice(-dr, M0))
    cs, cd = (slice(dc, M1), slice(0, M1 - dc)) if dc >= 0 else (slice(0, M1 + dc), slice(-dc, M1))
    out[..., rd, cd] = a[..., rs, cs]
    return out


def _dilate(front: np.ndarray, wrap: bool) -> np.ndarray:
    out = np.zeros_like(front)
    out[:, 1:, :] |= front[:, :-1, :]
    out[:, :-1, :] |= front[:, 1:, :]
    out[:, :, 1:] |= front[:, :, :-1]
    out[:, :, :-1] |= front[:, :, 1:]
    if wrap:
        out[:, 0, :] |= front[:, -1, :]
        out[:, -1, :] |= front[:, 0, :]
        out[:, :, 0] |= front[:, :, -1]
        out[:, :, -1] |= front[:, :, 0]
    return out


def distance_labels(blocked: np.ndarray, goals: np.ndarray, wrap: bool = False) -> np.ndarray:
    """Labels ``(N, M, M)`` int16 for obstacle maps ``(N, M, M)`` and flat goal indices ``(N,)``."""
    blocked = np.asarray(blocked, dtype=bool)
    N, M, M2 = blocked.shape
    goals = np.asarray(goals)
    if M != M2 or goals.shape != (N,):
        raise ValueError(f"expected maps (N, M, M) and goals (N,), got {blocked.shape} and {goals.shape}")
    if ((goals < 0) | (goals >= M * M)).any() or blocked.reshape(N, -1)[np.arange(N), goals].any():
        raise ValueError("every goal must be a free cell inside the map")
    out = np.empty((N, M, M), dtype=np.int16)
    for s in range(0, N, CHUNK):
        e = min(N, s + CHUNK)
        free = ~blocked[s:e]
        front = np.zeros_like(free)
        front.reshape(e - s, -1)[np.arange(e - s), goals[s:e]] = True
        seen = front.copy()
        dist = np.zeros(free.shape, dtype=np.int16)
        while front.any():
            dist += ~seen  # a cell's distance is the number of rounds it started unseen
            front = _dilate(front, wrap) & free & ~seen
            seen |= front
        dist[~seen] = UNREACHABLE
        dist[~free] = OBSTACLE
        out[s:e] = dist
    return out


def neighbour_values(values: np.ndarray, blocked: np.ndarray, wrap: bool, invalid=np.inf) -> np.ndarray:
    """``(N, 4, M, M)``: ``values`` at each action's neighbour, ``invalid`` where it is off-map or blocked."""
    values = np.asarray(values, dtype=np.float64)
    free = ~np.asarray(blocked, dtype=bool)
    out = np.empty((values.shape[0], 4) + values.shape[1:], dtype=np.float64)
    for k, (dr, dc) in enumerate(ACTIONS):
        v = shift(values, dr, dc, wrap, fill=invalid)
        ok = shift(free, dr, dc, wrap, fill=False)
        out[:, k] = np.where(ok, v, invalid)
    return out


def label_faults(blocked: np.ndarray, goals: np.ndarray, labels: np.ndarray, wrap: bool) -> np.ndarray:
    """Indices of the maps whose ``labels`` are not the shortest-path distances of ``blocked`` and ``goals``,
    checked locally and exactly: -1 on obstacles only; 0 at the goal only; every other reachable cell one more
    than its smallest reachable neighbour; no unreachable cell beside a reachable one (those equations have the
    true distances as their only solution). Vectorised, chunk by chunk: milliseconds per thousand maps."""
    N = len(goals)
    bad = np.zeros(N, dtype=bool)
    for s in range(0, N, CHUNK):
        e = min(N, s + CHUNK)
        blk, lab = np.asarray(blocked[s:e], dtype=bool), np.asarray(labels[s:e]).astype(np.int32)
        n, M = len(lab), lab.shape[-1]
        flat = lab.reshape(n, -1)
        at_goal = np.zeros((n, M * M), dtype=bool)
        at_goal[np.arange(n), goals[s:e]] = True
        at_goal = at_goal.reshape(lab.shape)
        reach = lab >= 0
        wrong = (blk != (lab == OBSTACLE)) | ((lab < UNREACHABLE) | (lab > M * M))
        wrong |= at_goal & (lab != 0)
        wrong |= ~at_goal & (lab == 0)
        big = np.iinfo(np.int32).max // 2
        best = np.full(lab.shape, big, dtype=np.int64)
        beside_reach = np.zeros(lab.shape, dtype=bool)
        for dr, dc in ACTIONS:
            v = shift(np.where(reach, lab, big), dr, dc, wrap, fill=big)
            best = np.minimum(best, v)
            beside_reach |= shift(reach, dr, dc, wrap, fill=False)
        wrong |= reach & ~at_goal & (lab != best + 1)
        wrong |= (lab == UNREACHABLE) & beside_reach
        bad[s:e] = wrong.reshape(n, -1).any(axis=1) | (flat[np.arange(n), goals[s:e]] != 0)
    return np.flatnonzero(bad)
