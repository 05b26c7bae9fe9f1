"""Observation datasets: every free cell's four first-person views of a split's first N maps, cached.

Cached like map datasets: ``data/observations/<key>.npz`` (compressed, uint8), with a manifest that
names the maps' dataset hash, the camera and the backend, written atomically; a corrupt or stale file
is an error naming it.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from spt import __version__
from spt.data.datasets import PlanningData
from spt.errors import SPTError
from spt.fileio import atomic_write, data_dir
from spt.data.sim import Camera, make_simulator

FORMAT = "spt-observations-1"


@dataclass
class Observations:
    """Views of N maps: ``rgb`` ``(N, M, M, 4, H, W, 3)``, ``depth`` ``(N, M, M, 4, H, W)`` (uint8 over
    0..``far`` cells), ``valid`` ``(N, M, M)`` (free cells, where the agent can stand), and the maps."""
    rgb: np.ndarray
    depth: np.ndarray
    valid: np.ndarray
    maps: PlanningData
    manifest: dict

    def __len__(self) -> int:
        return len(self.valid)

    @property
    def far(self) -> float:
        return float(self.manifest["far"])


def observation_key(data: PlanningData, num: int, camera: Camera, backend: str) -> str:
    cam = hashlib.sha256(json.dumps(dataclasses.asdict(camera), sort_keys=True).encode()).hexdigest()[:8]
    return f"{backend}-{data.manifest['task']}{data.map_size}-{data.sha256[:10]}-n{num}-px{camera.image_size}-{cam}"


def render_observations(data: PlanningData, num: int | None = None, camera: Camera | None = None,
                        backend: str = "pybullet", progress: bool = True) -> Observations:
    """Render the first ``num`` maps of ``data`` (map i is coloured from seed i)."""
    if data.wrap:
        raise SPTError("first-person views exist for navigation maps only (this dataset is a torus)")
    camera = camera or Camera()
    num = len(data) if num is None else num
    if not 1 <= num <= len(data):
        raise SPTError(f"num must be from 1 to the {len(data)} maps of the dataset, got {num}")
    M, n = data.map_size, camera.image_size
    rgb = np.zeros((num, M, M, 4, n, n, 3), np.uint8)
    depth = np.zeros((num, M, M, 4, n, n), np.uint8)
    valid = np.zeros((num, M, M), bool)
    started, far = time.perf_counter(), camera.far_for(M)
    with make_simulator(backend, camera) as sim, tqdm(total=num, desc=f"rendering {backend}", unit="map",
                                                      disable=not progress) as bar:
        for i in range(num):
            v = sim.render(data.obstacles[i], seed=i)
            rgb[i], depth[i], valid[i] = v.rgb, v.depth, v.valid
            bar.update(1)
            bar.set_postfix(images_s=f"{4 * valid[:i + 1].sum() / (time.perf_counter() - started):.0f}")
    seconds = time.perf_counter() - started
    manifest = dict(format=FORMAT, backend=backend, camera=dataclasses.asdict(camera), far=far, num=num,
                    maps_sha256=data.sha256, task=data.manifest["task"], map_size=M, spt_version=__version__,
                    images=int(4 * valid.sum()), render_seconds=round(seconds, 2),
                    images_per_s=round(4 * valid.sum() / max(seconds, 1e-9), 1))
    return Observations(rgb, depth, valid, data.subset(slice(0, num)), manifest)


def save_observations(obs: Observations, path) -> None:
    path = Path(path)
    manifest = json.dumps(obs.manifest).encode()
    atomic_write(path, lambda f: np.savez_compressed(f, rgb=obs.rgb, depth=obs.depth, valid=obs.valid,
                                                     manifest=np.frombuffer(manifest, np.uint8)))


def load_observations(path, maps: PlanningData) -> Observations:
    """Load a cached observation file and check it belongs to ``maps`` (same dataset hash)."""
    path = Path(path)
    if not path.is_file():
        raise SPTError(f"observation file not found: {path}")
    try:
        with np.load(path) as z:
            manifest = json.loads(z["manifest"].tobytes().decode())
            rgb, depth, valid = z["rgb"], z["depth"], z["valid"]
    except Exception as e:  # zip, pickle and JSON errors alike: the file is damaged
        raise SPTError(f"{path}: corrupt observation file ({e.__class__.__name__}); delete it to re-render") from None
    if manifest.get("format") != FORMAT or manifest.get("maps_sha256") != maps.sha256:
        raise SPTError(f"{path}: rendered from other maps or another format; delete it to re-render")
    num = manifest["num"]
    if rgb.shape[:3] != (num, maps.map_size, maps.map_size) or not np.array_equal(valid, maps.obstacles[:num] == 0):
        raise SPTError(f"{path}: its arrays do not match its manifest and maps; delete it to re-render")
    return Observations(rgb, depth, valid, maps.subset(slice(0, num)), manifest)


def load_or_render(data: PlanningData, num: int, camera: Camera | None = None, backend: str = "pybullet",
                   root=None, progress: bool = True) -> Observations:
    """The cached observations of ``data``'s first ``num`` maps, rendered and saved when absent."""
    camera = camera or Camera()
    path = Path(root or data_dir() / "observations") / f"{observation_key(data, num, camera, backend)}.npz"
    if path.is_file():
        return load_observations(path, data)
    obs = render_observations(data, num, camera, backend, progress)
    save_observations(obs, path)
    return obs
