"""Map generators: navigation grids with rotated rectangles, GPPN-style mazes, and the 2-link arm's
configuration space.

Both return boolean obstacle maps ``(N, M, M)`` (True = blocked), drawn from one
``numpy.random.Generator`` with every random number taken up front, so the same seed gives the
same maps however the work is chunked.
"""
from __future__ import annotations

import numpy as np

MIN_MAP_SIZE, MAX_MAP_SIZE = 5, 128  # 128: a sequence of 16k cells, past what attention over all cells can hold
CHUNK = 4096  # maps rasterised at once; bounds memory at about CHUNK * K * M * M floats


def _check_size(map_size: int, max_obstacles: int) -> None:
    if int(map_size) != map_size or map_size < MIN_MAP_SIZE:
        raise ValueError(f"map size must be an integer >= {MIN_MAP_SIZE}, got {map_size}")
    if int(max_obstacles) != max_obstacles or max_obstacles < 0:
        raise ValueError(f"max obstacles must be a non-negative integer, got {max_obstacles}")


def navigation_maps(num: int, map_size: int, rng: np.random.Generator, max_obstacles: int = 5) -> np.ndarray:
    """Maps with 0..K rotated rectangles (integer sides in [1, M/2], centre uniform, any angle).

    A cell is blocked when its centre ``(r + 0.5, c + 0.5)`` lies inside a rectangle.
    """
    _check_size(map_size, max_obstacles)
    M, K = int(map_size), int(max_obstacles)
    counts = rng.integers(0, K + 1, size=num)
    sides = rng.integers(1, M // 2 + 1, size=(num, K, 2)).astype(np.float32)
    centres = rng.uniform(0.0, M, size=(num, K, 2)).astype(np.float32)
    angles = rng.uniform(0.0, 2 * np.pi, size=(num, K)).astype(np.float32)
    active = np.arange(K)[None, :] < counts[:, None]
    rows = (np.arange(M, dtype=np.float32) + 0.5)[None, None, :, None]
    cols = (np.arange(M, dtype=np.float32) + 0.5)[None, None, None, :]
    blocked = np.zeros((num, M, M), dtype=bool)
    for s in range(0, num, CHUNK):
        e = min(num, s + CHUNK)
        dr = rows - centres[s:e, :, 0, None, None]
        dc = cols - centres[s:e, :, 1, None, None]
        cos, sin = np.cos(angles[s:e])[..., None, None], np.sin(angles[s:e])[..., None, None]
        along = dr * cos + dc * sin
        across = -dr * sin + dc * cos
        inside = (np.abs(along) <= sides[s:e, :, 0, None, None] / 2) & (np.abs(across) <= sides[s:e, :, 1, None, None] / 2)
        blocked[s:e] = (inside & active[s:e, :, None, None]).any(axis=1)
    return blocked


def maze_maps(num: int, map_size: int, rng: np.random.Generator, max_obstacles: int = 0) -> np.ndarray:
    """GPPN-style mazes: a randomised depth-first backtracker carves passages between the rooms at odd
    coordinates, then each interior wall cell is freed with a probability ``d ~ U[0, 1]`` drawn per map
    (so the family runs from perfect mazes to nearly open rooms). The outer border stays blocked.
    ``max_obstacles`` is unused (the signature is the generators' common one).
    """
    _check_size(map_size, 0)
    M = int(map_size)
    rooms = np.arange(1, M - 1, 2)
    R = len(rooms)
    blocked = np.ones((num, M, M), dtype=bool)
    free_prob = rng.uniform(0.0, 1.0, size=num)
    steps = ((-1, 0), (1, 0), (0, -1), (0, 1))
    for n in range(num):
        grid = blocked[n]
        seen = np.zeros((R, R), dtype=bool)
        start = (int(rng.integers(R)), int(rng.integers(R)))
        stack = [start]
        seen[start] = True
        grid[rooms[start[0]], rooms[start[1]]] = False
        order = rng.random((R * R * 4 + 4, 4)).argsort(axis=1)  # each visit's neighbour order, drawn up front
        k = 0
        while stack:
            i, j = stack[-1]
            for d in order[k % len(order)]:
                a, b = i + steps[d][0], j + steps[d][1]
                if 0 <= a < R and 0 <= b < R and not seen[a, b]:
                    seen[a, b] = True
                    grid[rooms[i] + steps[d][0], rooms[j] + steps[d][1]] = False  # the wall between
                    grid[rooms[a], rooms[b]] = False
                    stack.append((a, b))
                    break
            else:
                stack.pop()
            k += 1
        interior = grid.copy()
        interior[0, :] = interior[-1, :] = interior[:, 0] = interior[:, -1] = False
        grid[interior & (rng.random((M, M)) < free_prob[n])] = False
    return blocked


def arm_obstacles(num: int, map_size: int, rng: np.random.Generator, max_obstacles: int = 5):
    """Circular workspace obstacles for the arm: centres ``(N, K, 2)``, radii ``(N, K)``, active mask.

    Workspace P = 5M (90 for M=18, 180 for M=36), base at its centre, links P/4 each. An obstacle's
    centre lies at distance D in [0.25P, 0.75P] from the base and its radius is uniform in
    [0.05P, D - 0.15P], so no obstacle covers the base (the reproduction's intent; its code had an
    ``or`` where ``and`` was meant).
    """
    _check_size(map_size, max_obstacles)
    P, K = 5.0 * map_size, int(max_obstacles)
    counts = rng.integers(0, K + 1, size=num)
    # Centre: uniform over the part of the workspace square whose distance to the base is in range,
    # by rejection from the square with a fixed number of candidates per obstacle (deterministic).
    cand = rng.uniform(0.0, P, size=(num, K, 16, 2))
    dist = np.hypot(cand[..., 0] - P / 2, cand[..., 1] - P / 2)
    ok = (dist >= 0.25 * P) & (dist <= 0.75 * P)
    first = ok.argmax(axis=-1)  # P(no valid candidate in 16) < 1e-9; it then falls back to index 0
    centres = np.take_along_axis(cand, first[..., None, None], axis=2)[:, :, 0]
    D = np.take_along_axis(dist, first[..., None], axis=2)[..., 0]
    D = np.maximum(D, 0.25 * P)
    radii = 0.05 * P + rng.random(size=(num, K)) * (D - 0.2 * P)
    active = np.arange(K)[None, :] < counts[:, None]
    return centres, radii, active


def _segment_point_distance(ax, ay, bx, by, px, py):
    """Distance from points p to segments a-b (all broadcastable arrays)."""
    vx, vy = bx - ax, by - ay
    wx, wy = px - ax, py - ay
    t = np.clip((wx * vx + wy * vy) / np.maximum(vx * vx + vy * vy, 1e-12), 0.0, 1.0)
    return np.hypot(wx - t * vx, wy - t * vy)


def arm_joints(map_size: int):
    """Elbow and hand positions ``(M, M, 2)`` for cell (i, j) <-> joint angles (2πi/M, 2πj/M).

    The second angle is the elbow's joint angle, relative to the first link.
    """
    M, P = int(map_size), 5.0 * map_size
    link = P / 4
    t1 = 2 * np.pi * np.arange(M) / M
    t2 = 2 * np.pi * np.arange(M) / M
    a1 = t1[:, None] + np.zeros((1, M))
    a12 = t1[:, None] + t2[None, :]
    elbow = np.stack([P / 2 + link * np.cos(a1), P / 2 + link * np.sin(a1)], axis=-1)
    hand = elbow + np.stack([link * np.cos(a12), link * np.sin(a12)], axis=-1)
    return elbow, hand


def configuration_space(centres: np.ndarray, radii: np.ndarray, active: np.ndarray, map_size: int) -> np.ndarray:
    """Blocked configurations ``(N, M, M)``: either link's segment comes within an obstacle's radius."""
    M, P = int(map_size), 5.0 * map_size
    elbow, hand = arm_joints(M)
    base = np.full_like(elbow, P / 2)
    N = centres.shape[0]
    out = np.zeros((N, M, M), dtype=bool)
    step = max(1, CHUNK // 4)
    for s in range(0, N, step):
        e = min(N, s + step)
        px = centres[s:e, :, 0][:, :, None, None]
        py = centres[s:e, :, 1][:, :, None, None]
        r = radii[s:e][:, :, None, None]
        d1 = _segment_point_distance(base[..., 0], base[..., 1], elbow[..., 0], elbow[..., 1], px, py)
        d2 = _segment_point_distance(elbow[..., 0], elbow[..., 1], hand[..., 0], hand[..., 1], px, py)
        hit = (np.minimum(d1, d2) <= r) & active[s:e][:, :, None, None]
        out[s:e] = hit.any(axis=1)
    return out


def manipulation_maps(num: int, map_size: int, rng: np.random.Generator, max_obstacles: int = 5) -> np.ndarray:
    """Configuration-space maps of the 2-link arm (wrap around on both axes)."""
    centres, radii, active = arm_obstacles(num, map_size, rng, max_obstacles)
    return configuration_space(centres, radii, active, map_size)


def random_goals(blocked: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """One uniformly random free cell per map, as flat indices ``(N,)``; -1 where no cell is free."""
    free = ~blocked.reshape(len(blocked), -1)
    nfree = free.sum(axis=1)
    pick = np.floor(rng.random(len(blocked)) * nfree).astype(np.int64)
    order = np.cumsum(free, axis=1) - 1  # rank of each free cell
    hit = free & (order == pick[:, None])
    goals = hit.argmax(axis=1)
    goals[nfree == 0] = -1
    return goals
