"""What a mapping agent is handicapped by, drawn once so that the learned mapper and classical mapping meet the
same observations: noise on depth (cells), noise on the believed pose (odometry: position in cells, heading in
degrees), and how many positions of a map have views (``views_per_map``, chosen where positions are sampled).

The views themselves are rendered at the true poses; pose noise changes only where the agent believes it stood
and which way it believes it looked, never the map or the images."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Handicap:
    depth_noise: float = 0.0    # std of Gaussian noise on each depth pixel, in cells
    pose_noise: float = 0.0     # std of the believed position's error per axis, in cells
    heading_noise: float = 0.0  # std of the believed heading's error, in degrees (the four views turn together)

    def __post_init__(self):
        for name in ("depth_noise", "pose_noise", "heading_noise"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")

    @classmethod
    def of(cls, cfg) -> "Handicap":
        """A mapper run's handicap, from its config."""
        return cls(cfg.depth_noise, cfg.pose_noise, cfg.heading_noise)

    @property
    def none(self) -> bool:
        return not (self.depth_noise or self.pose_noise or self.heading_noise)


@dataclass
class Observed:
    """What the agent has at its ``(N, K)`` positions: depth (uint8, as rendered, noise added), and its believed
    pose error: ``offsets`` ``(N, K, 2)`` cells (row, col) and ``turns`` ``(N, K)`` radians (0 without noise)."""
    depth: np.ndarray
    offsets: np.ndarray
    turns: np.ndarray


def observe(depth: np.ndarray, positions: np.ndarray, far: float, handicap: Handicap,
            rng: np.random.Generator) -> Observed:
    """The handicapped observation of gathered views ``depth`` ``(N, K, 4, H, W)`` uint8 (0..255 over 0..far cells)
    at ``positions`` ``(N, K)``. Draws depth noise, then position, then heading errors, in that order, from ``rng``:
    the same generator state gives the same observation."""
    N, K = positions.shape
    if handicap.depth_noise > 0:
        noisy = depth.astype(np.float32) + rng.normal(0, handicap.depth_noise * 255 / far, depth.shape)
        depth = np.clip(np.rint(noisy), 0, 255).astype(np.uint8)
    offsets = (rng.normal(0, handicap.pose_noise, (N, K, 2)) if handicap.pose_noise > 0
               else np.zeros((N, K, 2))).astype(np.float32)
    turns = (rng.normal(0, math.radians(handicap.heading_noise), (N, K)) if handicap.heading_noise > 0
             else np.zeros((N, K))).astype(np.float32)
    padding = positions < 0
    offsets[padding], turns[padding] = 0.0, 0.0
    return Observed(depth, offsets, turns)
