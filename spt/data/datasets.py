"""Datasets: generation with a manifest, atomic save, verified load, and train/val/test splits."""
from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm  # plain text bars: no ipywidgets warning in notebooks, streamed by papermill

from spt import __version__
from spt.errors import SPTError
from spt.fileio import atomic_write
from spt.data.labels import distance_labels, label_faults
from spt.data.maps import MAX_MAP_SIZE, MIN_MAP_SIZE, manipulation_maps, maze_maps, navigation_maps, random_goals

from spt.names_choices import TASKS  # noqa: E402  (nav, manip, maze)
FORMAT = "spt-dataset/1"
LABEL_ENCODING = "steps to goal >= 0; -1 obstacle; -2 free but cannot reach the goal"
_GEN_CHUNK = 10_000


@dataclass(frozen=True)
class DataConfig:
    """Everything that determines a set of splits."""
    task: str = "nav"
    map_size: int = 15
    max_obstacles: int = 5
    num_train: int = 100_000
    num_val: int = 5_000
    num_test: int = 5_000
    seed: int = 0
    dedup: bool = True  # drop val/test maps that also occur in train

    def __post_init__(self):
        check_task(self.task)
        check_map_size(self.map_size)
        for name in ("num_train", "num_val", "num_test", "max_obstacles"):
            if getattr(self, name) < 0:
                raise SPTError(f"{name} must be >= 0, got {getattr(self, name)}")

    @property
    def key(self) -> str:
        k = f"{self.task}{self.map_size}-k{self.max_obstacles}-{self.num_train}-{self.num_val}-{self.num_test}-s{self.seed}"
        return k if self.dedup else k + "-dup"


@dataclass
class PlanningData:
    """A batch of maps: ``obstacles`` (N, M, M) uint8, ``goals`` (N,) flat indices, ``labels`` (N, M, M) int16."""
    obstacles: np.ndarray
    goals: np.ndarray
    labels: np.ndarray
    manifest: dict

    def __len__(self):
        return len(self.goals)

    @property
    def map_size(self) -> int:
        return self.obstacles.shape[-1]

    @property
    def wrap(self) -> bool:
        return bool(self.manifest.get("wrap", False))

    @property
    def sha256(self) -> str:
        return self.manifest["sha256"]

    def subset(self, index) -> "PlanningData":
        return PlanningData(self.obstacles[index], self.goals[index], self.labels[index], dict(self.manifest))

    def goal_maps(self) -> np.ndarray:
        g = np.zeros(self.obstacles.shape, dtype=np.uint8)
        g.reshape(len(self), -1)[np.arange(len(self)), self.goals] = 1
        return g




def check_map_size(map_size) -> None:
    """The one rule for a map size: an integer from 5 to 128."""
    if isinstance(map_size, bool) or int(map_size) != map_size or not MIN_MAP_SIZE <= map_size <= MAX_MAP_SIZE:
        raise SPTError(f"map size must be an integer from {MIN_MAP_SIZE} to {MAX_MAP_SIZE}, got {map_size}")


def check_task(task: str) -> None:
    if task not in TASKS:
        raise SPTError(f"unknown task {task!r}; choose one of {', '.join(TASKS)}")


def array_hash(obstacles, goals, labels) -> str:
    h = hashlib.sha256()
    for a in (obstacles, goals, labels):
        a = np.ascontiguousarray(a)
        h.update(f"{a.dtype.str}{a.shape}".encode())
        h.update(a.tobytes())
    return h.hexdigest()


MAX_OBSTACLES = 64        # obstacles per map (the paper's settings use 5 to 15)
MAX_MAPS = 10_000_000     # maps in one file
CONFIRM_MINUTES, CONFIRM_GB = 5.0, 4.0  # above either, the command line asks for --yes first


def generation_cost(task: str, map_size: int, num: int, max_obstacles: int = 5) -> dict:
    """A rough cost of generating ``num`` maps on one core of a 2-core laptop-class CPU: minutes, and GB of
    memory (obstacles, labels and the generator's working arrays; the file on disk is smaller)."""
    cells = num * map_size * map_size
    return dict(minutes=cells * (max(1, max_obstacles) + map_size / 3) / 2e7 / 60, gb=4 * cells / 1e9)


def check_generation(task: str, map_size: int, num: int, max_obstacles: int = 5, go_ahead: bool = False) -> dict:
    """Refuse, in one line, a generation out of bounds, or one that costs more than a few minutes or GB unless
    ``go_ahead``; returns the cost estimate."""
    check_task(task)
    check_map_size(map_size)
    if not 0 <= max_obstacles <= MAX_OBSTACLES:
        raise SPTError(f"max obstacles must be from 0 to {MAX_OBSTACLES}, got {max_obstacles}")
    if not 0 <= num <= MAX_MAPS:
        raise SPTError(f"the number of maps must be from 0 to {MAX_MAPS:,}, got {num:,}")
    cost = generation_cost(task, map_size, num, max_obstacles)
    if not go_ahead and (cost["minutes"] > CONFIRM_MINUTES or cost["gb"] > CONFIRM_GB):
        raise SPTError(f"{num:,} {task} maps of {map_size}x{map_size} would take about {cost['minutes']:.0f} minutes "
                       f"and {cost['gb']:.1f} GB of memory here; pass --yes to go ahead")
    return cost


def generate(task: str, map_size: int, num: int, seed, max_obstacles: int = 5, progress: bool = True) -> PlanningData:
    """Generate ``num`` maps with goals and labels; deterministic in (task, size, num, seed, K)."""
    check_task(task)
    check_map_size(map_size)
    if num < 0 or max_obstacles < 0:
        raise SPTError(f"counts must be non-negative (num={num}, max obstacles={max_obstacles})")
    if max_obstacles > MAX_OBSTACLES or num > MAX_MAPS:
        check_generation(task, map_size, num, max_obstacles, go_ahead=True)
    rng = np.random.default_rng(seed)
    make = {"nav": navigation_maps, "manip": manipulation_maps, "maze": maze_maps}[task]
    wrap = task_wraps(task)
    M = int(map_size)
    obstacles = np.empty((num, M, M), dtype=np.uint8)
    goals = np.empty(num, dtype=np.int32)
    labels = np.empty((num, M, M), dtype=np.int16)
    with tqdm(total=num, desc=f"{task} M={M}", unit="map", disable=not progress or num < 20_000) as bar:
        for s in range(0, num, _GEN_CHUNK):
            n = min(_GEN_CHUNK, num - s)
            blocked = make(n, M, rng, max_obstacles)
            g = random_goals(blocked, rng)
            while (g < 0).any():  # a map with no free cell: draw it again
                bad = np.flatnonzero(g < 0)
                blocked[bad] = make(len(bad), M, rng, max_obstacles)
                g[bad] = random_goals(blocked[bad], rng)
            obstacles[s:s + n] = blocked
            goals[s:s + n] = g
            labels[s:s + n] = distance_labels(blocked, g, wrap=wrap)
            bar.update(n)
    manifest = dict(format=FORMAT, task=task, map_size=M, max_obstacles=int(max_obstacles), num=int(num),
                    seed=seed if isinstance(seed, int) else str(seed), wrap=wrap, label_encoding=LABEL_ENCODING,
                    spt_version=__version__)
    manifest["sha256"] = array_hash(obstacles, goals, labels)
    return PlanningData(obstacles, goals, labels, manifest)


def map_keys(data: PlanningData) -> np.ndarray:
    """One 16-byte digest per (map, goal) pair, for finding duplicates."""
    flat = np.concatenate([np.packbits(data.obstacles.reshape(len(data), -1), axis=1),
                           data.goals[:, None].astype("<i4").view(np.uint8)], axis=1)
    return np.array([hashlib.blake2b(row.tobytes(), digest_size=16).digest() for row in flat])


def remove_overlap(data: PlanningData, reference_keys: set) -> tuple[PlanningData, int]:
    keys = map_keys(data)
    keep = np.array([k not in reference_keys for k in keys], dtype=bool)
    removed = int((~keep).sum())
    if removed:
        out = data.subset(keep)
        out.manifest["num"] = int(keep.sum())
        out.manifest["sha256"] = array_hash(out.obstacles, out.goals, out.labels)
        return out, removed
    return data, 0


def make_splits(cfg: DataConfig, progress: bool = True) -> dict[str, PlanningData]:
    """Train/val/test from independent child seeds of ``cfg.seed``; val/test overlap with train removed."""
    seeds = np.random.SeedSequence(cfg.seed).spawn(3)
    sizes = dict(train=cfg.num_train, val=cfg.num_val, test=cfg.num_test)
    splits = {}
    for (name, n), ss in zip(sizes.items(), seeds):
        d = generate(cfg.task, cfg.map_size, n, ss, cfg.max_obstacles, progress)
        d.manifest.update(split=name, seed=cfg.seed, data_config=dataclasses.asdict(cfg), removed_duplicates=0)
        splits[name] = d
    if cfg.dedup and cfg.num_train:
        train_keys = set(map_keys(splits["train"]).tolist())
        for name in ("val", "test"):
            splits[name], removed = remove_overlap(splits[name], train_keys)
            splits[name].manifest["removed_duplicates"] = removed
    return splits


def save(data: PlanningData, path) -> Path:
    """Write atomically: a temporary file in the same folder, then rename."""
    path = Path(path)
    check_writable(path)
    atomic_write(path, lambda f: np.savez_compressed(f, obstacles=data.obstacles, goals=data.goals, labels=data.labels,
                                                     manifest=np.array(json.dumps(data.manifest))))
    return path


def check_writable(path) -> None:
    """Fail early (before hours of work) when ``path`` cannot be written as a file."""
    path = Path(path)
    if path.is_dir():
        raise SPTError(f"{path} is a directory; give a file name such as {path / 'maps.npz'}")
    parent = path.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir() or not os.access(parent, os.W_OK | os.X_OK):
        raise SPTError(f"cannot write {path}: {parent} is not a writable folder")


def load(path, verify: bool = True) -> PlanningData:
    """Load and check a dataset file; any problem is a one-line ``SPTError``."""
    path = Path(path)
    if not path.is_file():
        raise SPTError(f"dataset file not found: {path}")
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in ("obstacles", "goals", "labels", "manifest")}
        manifest = json.loads(str(arrays["manifest"]))
    except KeyError as e:
        raise SPTError(f"{path}: not an spt dataset (missing {e})") from None
    except Exception as e:  # zip/pickle/json errors from a damaged file
        raise SPTError(f"{path}: corrupt dataset file ({type(e).__name__}: {e})") from None
    obs, goals, labels = arrays["obstacles"], arrays["goals"], arrays["labels"]
    if not isinstance(manifest, dict) or manifest.get("format") != FORMAT:
        raise SPTError(f"{path}: unknown dataset format {manifest.get('format') if isinstance(manifest, dict) else None!r}")
    missing = [k for k in MANIFEST_KEYS if k not in manifest]
    if missing:
        raise SPTError(f"{path}: manifest lacks {', '.join(missing)}")
    M, N = manifest["map_size"], manifest["num"]
    expect = dict(obstacles=((N, M, M), np.uint8), goals=((N,), np.int32), labels=((N, M, M), np.int16))
    for name, (shape, dtype) in expect.items():
        a = arrays[name]
        if a.shape != shape or a.dtype != dtype:
            raise SPTError(f"{path}: {name} has shape {a.shape} {a.dtype}, manifest says {shape} {np.dtype(dtype)}")
    if verify and array_hash(obs, goals, labels) != manifest["sha256"]:
        raise SPTError(f"{path}: arrays do not match the manifest hash (file corrupt or edited)")
    check_manifest(path, manifest, obs, goals, labels)
    return PlanningData(obs, goals, labels, manifest)


MANIFEST_KEYS = ("format", "task", "map_size", "num", "wrap", "sha256")


def check_manifest(path, manifest: dict, obs, goals, labels) -> None:
    """The arrays must be what the manifest says, map by map (vectorised, so a whole file costs milliseconds):
    binary obstacles, goals on free cells inside the map, labels equal to the shortest paths of the stated task
    (``spt.data.labels.label_faults``, with the task's wraparound), and maps of the stated generator's family (a maze's
    border is blocked and its rooms, the cells at odd coordinates, are free; open navigation maps are not mazes)."""
    if manifest["task"] not in TASKS:
        raise SPTError(f"{path}: manifest task {manifest['task']!r} is not one of {', '.join(TASKS)}")
    if manifest["wrap"] != task_wraps(manifest["task"]):
        raise SPTError(f"{path}: manifest says task {manifest['task']} with wrap={manifest['wrap']}, "
                       f"but {manifest['task']} maps {'wrap' if task_wraps(manifest['task']) else 'do not wrap'}")
    M, N = manifest["map_size"], len(goals)
    if not N:
        return
    if obs.max() > 1:
        raise SPTError(f"{path}: obstacle values must be 0 or 1; map {int(np.flatnonzero(obs.reshape(N, -1).max(1) > 1)[0])} "
                       f"holds {int(obs.max())}")
    if ((goals < 0) | (goals >= M * M)).any():
        raise SPTError(f"{path}: the goal of map {int(np.flatnonzero((goals < 0) | (goals >= M * M))[0])} lies outside "
                       f"the {M}x{M} map")
    on_obstacle = obs.reshape(N, -1)[np.arange(N), goals].astype(bool)
    if on_obstacle.any():
        raise SPTError(f"{path}: the goal of map {int(np.flatnonzero(on_obstacle)[0])} lies on an obstacle")
    faults = label_faults(obs, goals, labels, manifest["wrap"])
    if len(faults):
        raise SPTError(f"{path}: the labels of {len(faults)} map(s) (first: map {int(faults[0])}) are not the "
                       f"shortest-path distances of a {manifest['task']} map (labels or manifest edited, or the file "
                       "was made by other code)")
    mazes = maze_like(obs)
    if manifest["task"] == "maze" and not mazes.all():
        raise SPTError(f"{path}: map {int(np.flatnonzero(~mazes)[0])} is not a maze (its border or rooms are open), "
                       "but the manifest says task maze")
    if manifest["task"] != "maze" and N >= 8 and mazes.all():
        raise SPTError(f"{path}: every map is a maze (blocked border, free rooms), but the manifest says task "
                       f"{manifest['task']}")


def maze_like(obs: np.ndarray) -> np.ndarray:
    """Per map: the border all blocked and every room (odd row and column) free, as ``maze_maps`` makes them."""
    border = np.concatenate([obs[:, 0, :], obs[:, -1, :], obs[:, :, 0], obs[:, :, -1]], axis=1).all(axis=1)
    rooms = ~obs[:, 1:-1:2, 1:-1:2].astype(bool).reshape(len(obs), -1).any(axis=1)
    return border & rooms


def task_wraps(task: str) -> bool:
    """Whether the task's maps wrap around (the arm's joint angles do; navigation maps do not)."""
    check_task(task)
    return task == "manip"


def splits_stored(cfg: DataConfig, root) -> bool:
    """Whether the splits of ``cfg`` are already generated under ``root``."""
    return all((Path(root) / cfg.key / f"{s}.npz").is_file() for s in ("train", "val", "test"))


def load_or_make_splits(cfg: DataConfig, root="data/datasets", progress: bool = True) -> dict[str, PlanningData]:
    """Splits cached under ``root/cfg.key``; generated (and saved) when absent."""
    folder = Path(root) / cfg.key
    files = {s: folder / f"{s}.npz" for s in ("train", "val", "test")}
    if all(f.is_file() for f in files.values()):
        return {s: load(f) for s, f in files.items()}
    splits = make_splits(cfg, progress)
    for s, d in splits.items():
        save(d, files[s])
    return splits
