"""Augmentation: the 8 symmetries of the square (and, on a torus, shifts), moving labels with the map.

A rotated or mirrored map is another map of the same family, and its shortest-path labels are the
original labels moved the same way, so no label has to be recomputed.
"""
from __future__ import annotations

import numpy as np


def _transform(a: np.ndarray, k: int) -> np.ndarray:
    """Symmetry ``k`` in 0..7 of the last two axes: rotate by 90° (k % 4) times, mirror if k >= 4."""
    a = np.rot90(a, k % 4, axes=(-2, -1))
    return a[..., ::-1] if k >= 4 else a


def augment_batch(obstacles: np.ndarray, goals: np.ndarray, labels: np.ndarray, rng: np.random.Generator,
                  wrap: bool = False):
    """One random symmetry per map (and a random shift per map when ``wrap``); returns new arrays."""
    N, M, _ = obstacles.shape
    goal_maps = np.zeros((N, M * M), dtype=np.uint8)
    goal_maps[np.arange(N), goals] = 1
    goal_maps = goal_maps.reshape(N, M, M)
    obs, lab, gm = np.empty_like(obstacles), np.empty_like(labels), np.empty_like(goal_maps)
    which = rng.integers(0, 8, size=N)
    for k in range(8):
        sel = np.flatnonzero(which == k)
        if len(sel):
            obs[sel] = _transform(obstacles[sel], k)
            lab[sel] = _transform(labels[sel], k)
            gm[sel] = _transform(goal_maps[sel], k)
    if wrap:
        shifts = rng.integers(0, M, size=(N, 2))
        for i, (dr, dc) in enumerate(shifts):
            obs[i] = np.roll(obs[i], (dr, dc), axis=(0, 1))
            lab[i] = np.roll(lab[i], (dr, dc), axis=(0, 1))
            gm[i] = np.roll(gm[i], (dr, dc), axis=(0, 1))
    return obs, gm.reshape(N, -1).argmax(axis=1).astype(goals.dtype), lab
