"""The simulator interface: a camera, the views it returns, and the backend registry."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from spt.errors import SPTError
from spt.data.labels import ACTIONS

# The four headings follow the actions' order (up, right, down, left): heading k looks along ACTIONS[k].
HEADINGS = ACTIONS
BACKENDS = ("pybullet", "habitat")


@dataclass(frozen=True)
class Camera:
    """A first-person pinhole camera at a cell's centre. Lengths are in cells (a cell is ``cell_metres``)."""
    image_size: int = 32        # square images, pixels
    fov_degrees: float = 90.0   # horizontal = vertical field of view
    height: float = 0.5         # camera height above the floor
    obstacle_height: float = 1.0
    far: float = 0.0            # depth beyond this is clipped; 0 = the map's diagonal
    cell_metres: float = 0.5    # what one cell stands for (the reproduction's Habitat cells are 0.5 m)

    def __post_init__(self):
        if not 8 <= self.image_size <= 256:
            raise SPTError(f"image_size must be from 8 to 256 pixels, got {self.image_size}")
        if not 10 <= self.fov_degrees <= 170:
            raise SPTError(f"fov_degrees must be from 10 to 170, got {self.fov_degrees}")
        if not 0 < self.height < self.obstacle_height:
            raise SPTError(f"camera height must be above the floor and below the obstacles, got {self.height}")

    def far_for(self, map_size: int) -> float:
        return self.far or float(np.hypot(map_size, map_size))


@dataclass
class Views:
    """Every free cell's four views of one map.

    ``rgb`` ``(M, M, 4, H, W, 3)`` uint8 and ``depth`` ``(M, M, 4, H, W)`` uint8 (0..255 over 0..far cells);
    zero at blocked cells, where ``valid`` ``(M, M)`` is False. ``far`` is the depth scale in cells."""
    rgb: np.ndarray
    depth: np.ndarray
    valid: np.ndarray
    far: float

    def depth_cells(self) -> np.ndarray:
        return self.depth.astype(np.float32) * (self.far / 255.0)


class Simulator:
    """A backend renders the views of one obstacle map ``(M, M)`` (True = blocked)."""
    name = "base"

    def __init__(self, camera: Camera | None = None):
        self.camera = camera or Camera()

    def render(self, obstacles: np.ndarray, seed: int = 0) -> Views:
        raise NotImplementedError

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def quantise_depth(depth: np.ndarray, far: float) -> np.ndarray:
    return np.clip(np.rint(depth / far * 255.0), 0, 255).astype(np.uint8)


def checked_map(obstacles) -> np.ndarray:
    """An obstacle map as a square bool array with at least one free cell, or a one-line ``SPTError``."""
    obstacles = np.asarray(obstacles).astype(bool)
    if obstacles.ndim != 2 or obstacles.shape[0] != obstacles.shape[1]:
        raise SPTError(f"an obstacle map must be square (M, M), got shape {obstacles.shape}")
    if obstacles.all():
        raise SPTError("the obstacle map has no free cell, so there is nowhere to stand and nothing to render")
    return obstacles
