"""The Habitat backend: a user's own scene (Gibson, HM3D) cut into M x M cells of ``cell_metres``.

Needs ``habitat_sim``, which has no wheel for this Python on PyPI; where it does not import, building
this backend is a one-line error saying how to get it. The scene's navigable top-down view gives the
obstacle map (a cell is free when most of it is navigable); the agent's RGB-D sensors give the views
from every free cell's centre along the four headings.
"""
from __future__ import annotations

import numpy as np

from spt.errors import SPTError
from spt.data.sim.base import HEADINGS, Camera, Simulator, Views, checked_map, quantise_depth

INSTALL_HINT = ("habitat-sim is not installed (it has no PyPI wheel for this Python): install it with conda, "
                "`conda install habitat-sim headless -c conda-forge -c aihabitat`, or use the pybullet backend")


def _import_habitat():
    try:
        import habitat_sim  # optional dependency
    except ImportError:
        raise SPTError(INSTALL_HINT) from None
    return habitat_sim


class HabitatSimulator(Simulator):
    name = "habitat"

    def __init__(self, camera: Camera | None = None, scene: str = "", map_size: int = 15, origin=None):
        super().__init__(camera)
        if not scene:
            raise SPTError("the habitat backend needs scene=PATH (a .glb or .basis.glb scene of your own)")
        self.hs = _import_habitat()
        self.map_size, self.origin = map_size, origin
        self.sim = self.hs.Simulator(self._configuration(scene))
        self.agent = self.sim.initialize_agent(0)

    def _configuration(self, scene: str):
        hs, cam = self.hs, self.camera
        backend = hs.SimulatorConfiguration()
        backend.scene_id = scene
        sensors = []
        for uuid, kind in (("rgb", hs.SensorType.COLOR), ("depth", hs.SensorType.DEPTH)):
            spec = hs.CameraSensorSpec()
            spec.uuid, spec.sensor_type = uuid, kind
            spec.resolution = [cam.image_size, cam.image_size]
            spec.hfov = cam.fov_degrees
            spec.position = [0.0, cam.height * cam.cell_metres, 0.0]
            sensors.append(spec)
        agent = hs.agent.AgentConfiguration()
        agent.sensor_specifications = sensors
        return hs.Configuration(backend, [agent])

    def close(self) -> None:
        if getattr(self, "sim", None) is not None:
            self.sim.close()
            self.sim = None

    def occupancy(self) -> np.ndarray:
        """The scene's obstacle map ``(M, M)``: cells of ``cell_metres`` from ``origin`` (default: the
        navigable area's lower bound), blocked unless most of the cell is navigable."""
        M, metres = self.map_size, self.camera.cell_metres
        pf = self.sim.pathfinder
        lower, _ = pf.get_bounds()
        origin = np.asarray(self.origin if self.origin is not None else [lower[0], lower[2]], float)
        sub = 4  # navigability samples per cell side
        top = np.asarray(pf.get_topdown_view(metres / sub, float(lower[1])), bool)
        shift = np.rint((origin - [lower[0], lower[2]]) / (metres / sub)).astype(int)
        grid = np.zeros((M * sub, M * sub), bool)
        r0, c0 = shift[1], shift[0]
        part = top[max(0, r0):r0 + M * sub, max(0, c0):c0 + M * sub]
        grid[:part.shape[0], :part.shape[1]] = part
        return grid.reshape(M, sub, M, sub).mean(axis=(1, 3)) < 0.5

    def render(self, obstacles=None, seed: int = 0) -> Views:
        """Views of the scene's own map (``obstacles`` defaults to ``occupancy()``; the scene sets the colours)."""
        hs, cam = self.hs, self.camera
        obstacles = checked_map(self.occupancy() if obstacles is None else obstacles)
        M, n = obstacles.shape[0], cam.image_size
        far = cam.far_for(M)
        lower, _ = self.sim.pathfinder.get_bounds()
        origin = np.asarray(self.origin if self.origin is not None else [lower[0], lower[2]], float)
        rgb = np.zeros((M, M, 4, n, n, 3), np.uint8)
        depth = np.zeros((M, M, 4, n, n), np.uint8)
        for r, c in zip(*np.nonzero(~obstacles)):
            for k, (dr, dc) in enumerate(HEADINGS):
                state = hs.AgentState()
                x, z = origin + (np.array([c, r]) + 0.5) * cam.cell_metres
                state.position = np.array([x, float(lower[1]), z], np.float32)
                yaw = np.arctan2(-dc, -dr)  # Habitat looks along -z; heading k looks along (dr, dc) in (z, x)
                state.rotation = hs.utils.common.quat_from_angle_axis(float(yaw), np.array([0.0, 1.0, 0.0]))
                self.agent.set_state(state)
                obs = self.sim.get_sensor_observations()
                rgb[r, c, k] = np.asarray(obs["rgb"])[..., :3]
                depth[r, c, k] = quantise_depth(np.asarray(obs["depth"]) / cam.cell_metres, far)
        return Views(rgb, depth, ~obstacles, far)
