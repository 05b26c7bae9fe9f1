"""The embedded backend: a navigation map as boxes in pybullet, rendered by its CPU TinyRenderer.

World frame: cell (r, c) is centred at x = c + 0.5, y = -(r + 0.5), z up; one unit is one cell.
Obstacle cells are boxes ``obstacle_height`` tall, a wall rings the map, and each map draws its own
floor, obstacle and wall colours, so RGB (not only depth) tells obstacles from free space.
"""
from __future__ import annotations

import math

import numpy as np

from spt.errors import SPTError
from spt.data.sim.base import HEADINGS, Camera, Simulator, Views, checked_map, quantise_depth


def _import_pybullet():
    try:
        import pybullet  # loads (and prints its build line) only when rendering
    except ImportError:
        raise SPTError("pybullet is not installed: pip install pybullet==3.2.7 (it is in requirements.txt)") from None
    return pybullet


class PyBulletSimulator(Simulator):
    name = "pybullet"

    def __init__(self, camera: Camera | None = None):
        super().__init__(camera)
        self.p = _import_pybullet()
        self.client = self.p.connect(self.p.DIRECT)  # (pybullet prints its build time at exit; harmless)

    def close(self) -> None:
        if self.client is not None and self.p.isConnected(self.client):
            self.p.disconnect(self.client)
        self.client = None

    def _box(self, half, rgba, positions):
        p, cid = self.p, self.client
        vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=rgba, physicsClientId=cid)
        for i in range(0, len(positions), 256):  # batches bound the call's size
            p.createMultiBody(baseMass=0, baseVisualShapeIndex=vis, batchPositions=positions[i:i + 256],
                              physicsClientId=cid)

    def build_scene(self, obstacles: np.ndarray, seed: int) -> None:
        """Floor, walls and one box per obstacle cell, coloured from ``seed``."""
        p, cid = self.p, self.client
        p.resetSimulation(physicsClientId=cid)
        M, h = obstacles.shape[0], self.camera.obstacle_height
        rng = np.random.default_rng(seed)
        floor, box, wall = (np.r_[rng.uniform(lo, hi, 3), 1.0] for lo, hi in ((0.55, 0.95), (0.05, 0.5), (0.3, 0.7)))
        self._box([M / 2 + 1, M / 2 + 1, 0.05], floor.tolist(), [[M / 2, -M / 2, -0.05]])
        rr, cc = np.nonzero(obstacles)
        if len(rr):
            self._box([0.5, 0.5, h / 2], box.tolist(), [[c + 0.5, -(r + 0.5), h / 2] for r, c in zip(rr, cc)])
        ring = [[M / 2, 0.5, h / 2], [M / 2, -M - 0.5, h / 2]]
        self._box([M / 2 + 1, 0.5, h / 2], wall.tolist(), ring)
        self._box([0.5, M / 2 + 1, h / 2], wall.tolist(), [[-0.5, -M / 2, h / 2], [M + 0.5, -M / 2, h / 2]])

    def view(self, r: int, c: int, heading: int, map_size: int):
        """RGB ``(H, W, 3)`` uint8 and z-depth ``(H, W)`` in cells from cell (r, c) along ``HEADINGS[heading]``."""
        p, cam = self.p, self.camera
        dr, dc = HEADINGS[heading]
        eye = [c + 0.5, -(r + 0.5), cam.height]
        target = [eye[0] + dc, eye[1] - dr, cam.height]
        near, far = 0.05, cam.far_for(map_size)
        view = p.computeViewMatrix(eye, target, [0, 0, 1], physicsClientId=self.client)
        proj = p.computeProjectionMatrixFOV(cam.fov_degrees, 1.0, near, far, physicsClientId=self.client)
        n = cam.image_size
        _, _, rgba, zbuf, _ = p.getCameraImage(n, n, view, proj, renderer=p.ER_TINY_RENDERER,
                                               flags=p.ER_NO_SEGMENTATION_MASK, physicsClientId=self.client)
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(n, n, 4)[..., :3]
        zbuf = np.asarray(zbuf, dtype=np.float64).reshape(n, n)
        depth = far * near / (far - (far - near) * zbuf)
        return rgb, depth

    def render(self, obstacles: np.ndarray, seed: int = 0) -> Views:
        obstacles = checked_map(obstacles)
        M, n = obstacles.shape[0], self.camera.image_size
        far = self.camera.far_for(M)
        self.build_scene(obstacles, seed)
        rgb = np.zeros((M, M, 4, n, n, 3), np.uint8)
        depth = np.zeros((M, M, 4, n, n), np.uint8)
        for r, c in zip(*np.nonzero(~obstacles)):
            for k in range(4):
                img, d = self.view(r, c, k, M)
                rgb[r, c, k], depth[r, c, k] = img, quantise_depth(d, far)
        return Views(rgb, depth, ~obstacles, far)


def fov_cells(camera: Camera, distance: float) -> float:
    """Half-width, in cells, of what the camera sees at ``distance`` cells ahead."""
    return distance * math.tan(math.radians(camera.fov_degrees) / 2)
