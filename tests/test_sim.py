"""The simulator layer: pybullet views that see the map, the habitat adapter at its import boundary,
and the observation cache."""
import sys
import types

import numpy as np
import pytest

from spt.data.datasets import generate
from spt.errors import SPTError
from spt.data.observations import load_observations, load_or_render, save_observations
from spt.data.sim import Camera, make_simulator

pytest.importorskip("pybullet")


def corridor(M=9):
    """An empty map with one obstacle cell two cells right of the centre."""
    obs = np.zeros((M, M), bool)
    obs[M // 2, M // 2 + 2] = True
    return obs


def test_depth_sees_an_obstacle_ahead_and_the_wall_behind():
    M = 9
    with make_simulator("pybullet", Camera(image_size=16)) as sim:
        v = sim.render(corridor(M), seed=0)
    r = c = M // 2
    d = v.depth_cells()[r, c]
    centre = d[:, 7, 7]  # a pixel just above the optical axis, per heading (up, right, down, left)
    assert abs(centre[1] - 1.5) < 0.1             # right: the obstacle's near face is 1.5 cells away
    assert np.allclose(centre[[0, 2, 3]], c + 0.5, atol=0.1)  # elsewhere the boundary wall, 4.5 cells away
    assert not v.valid[r, c + 2] and (v.rgb[r, c + 2] == 0).all()  # no views from inside an obstacle


def test_rgb_carries_the_obstacle_colour_and_each_map_has_its_own():
    with make_simulator("pybullet", Camera(image_size=16)) as sim:
        a, b = sim.render(corridor(), seed=0), sim.render(corridor(), seed=1)
    r = c = 4
    ahead = a.rgb[r, c, 1, 6:10, 6:10].reshape(-1, 3)      # looking right, at the obstacle
    floor = a.rgb[r, c, 1, 14:, :].reshape(-1, 3)           # the bottom rows are floor
    assert np.abs(ahead.mean(0) - floor.mean(0)).max() > 20
    assert not np.array_equal(a.rgb, b.rgb)


def test_bad_maps_and_cameras_are_clear_errors():
    with pytest.raises(SPTError, match="square"):
        make_simulator("pybullet").render(np.zeros((4, 5), bool))
    with pytest.raises(SPTError, match="no free cell"):
        make_simulator("pybullet").render(np.ones((5, 5), bool))
    with pytest.raises(SPTError, match="image_size"):
        Camera(image_size=2)
    with pytest.raises(SPTError, match="unknown simulator backend"):
        make_simulator("unreal")


def test_habitat_without_habitat_sim_says_how_to_get_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "habitat_sim", None)  # import fails
    with pytest.raises(SPTError, match="conda install habitat-sim"):
        make_simulator("habitat", scene="my.glb")


def fake_habitat(navigable: np.ndarray, metres_per_sample: float):
    """A stand-in for habitat_sim with the parts the adapter uses: a top-down navigable view and sensors."""
    hs = types.ModuleType("habitat_sim")
    seen = []

    class Spec:
        pass

    class PathFinder:
        def get_bounds(self):
            return np.array([0.0, 0.0, 0.0]), np.array([10.0, 3.0, 10.0])

        def get_topdown_view(self, mpp, height):
            assert abs(mpp - metres_per_sample) < 1e-9
            return navigable

    class Agent:
        def set_state(self, state):
            seen.append((tuple(state.position), state.rotation))

    class Simulator:
        def __init__(self, cfg):
            self.pathfinder = PathFinder()

        def initialize_agent(self, i):
            return Agent()

        def get_sensor_observations(self):
            return {"rgb": np.full((16, 16, 4), 7, np.uint8), "depth": np.full((16, 16), 1.0, np.float32)}

        def close(self):
            pass

    hs.SimulatorConfiguration = hs.CameraSensorSpec = hs.AgentState = Spec
    hs.SensorType = types.SimpleNamespace(COLOR="color", DEPTH="depth")
    hs.agent = types.SimpleNamespace(AgentConfiguration=Spec)
    hs.Configuration = lambda backend, agents: (backend, agents)
    hs.Simulator = Simulator
    hs.utils = types.SimpleNamespace(common=types.SimpleNamespace(quat_from_angle_axis=lambda a, axis: a))
    return hs, seen


def test_habitat_adapter_cuts_the_scene_into_cells_and_renders_free_cells(monkeypatch):
    M, sub = 5, 4
    navigable = np.ones((M * sub, M * sub), bool)
    navigable[0:sub, 0:sub] = False          # cell (0, 0) not navigable
    navigable[sub:sub + 1, :] = False        # a quarter of row 1 blocked: most of it stays navigable
    hs, seen = fake_habitat(navigable, 0.5 / sub)
    monkeypatch.setitem(sys.modules, "habitat_sim", hs)
    sim = make_simulator("habitat", Camera(image_size=16), scene="my.glb", map_size=M)
    occ = sim.occupancy()
    assert occ[0, 0] and occ.sum() == 1
    v = sim.render()
    assert v.valid.sum() == M * M - 1 and len(seen) == 4 * (M * M - 1)
    assert (v.rgb[~v.valid] == 0).all() and (v.rgb[v.valid] == 7).all()
    assert np.allclose(v.depth_cells()[v.valid], 2.0, atol=0.05)  # 1 m is 2 cells of 0.5 m
    x, _, z = seen[0][0]
    assert (x, z) == (0.75, 0.25)  # cell (0, 1): its centre, 0.5 m per cell


def test_observations_are_cached_checked_and_reloaded(tmp_path):
    maps = generate("nav", 7, 3, seed=1, progress=False)
    obs = load_or_render(maps, 2, Camera(image_size=8), root=tmp_path, progress=False)
    assert obs.rgb.shape == (2, 7, 7, 4, 8, 8, 3) and obs.manifest["images"] == 4 * obs.valid.sum()
    files = list(tmp_path.glob("*.npz"))
    assert len(files) == 1
    again = load_or_render(maps, 2, Camera(image_size=8), root=tmp_path, progress=False)
    assert np.array_equal(again.rgb, obs.rgb) and np.array_equal(again.depth, obs.depth)
    other = generate("nav", 7, 3, seed=2, progress=False)
    with pytest.raises(SPTError, match="other maps"):
        load_observations(files[0], other)
    files[0].write_bytes(files[0].read_bytes()[:100])
    with pytest.raises(SPTError, match="corrupt observation file"):
        load_observations(files[0], maps)
    with pytest.raises(SPTError, match="torus"):
        load_or_render(generate("manip", 8, 2, seed=0, progress=False), 1, root=tmp_path)
    save_observations(obs, tmp_path / "x.npz")
    assert not list(tmp_path.glob("*.tmp"))
