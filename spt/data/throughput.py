"""How fast maps and their labels are generated: every setting against a plain per-map Python implementation
(``spt bench data``)."""
from __future__ import annotations
import time
from collections import deque
import numpy as np
from spt.data.datasets import generate, task_wraps
from spt.data.maps import arm_joints, arm_obstacles
from spt.paper import SETTINGS  # noqa: E402  (the five settings, written once)


def plain_python_map(task: str, M: int, rng) -> tuple:
    """One map the slow, obvious way: test each cell in Python loops, then breadth-first search."""
    if task == "nav":
        K = 5
        n = rng.integers(0, K + 1)
        blocked = [[False] * M for _ in range(M)]
        for _ in range(n):
            w, h = rng.integers(1, M // 2 + 1, size=2)
            cr, cc = rng.uniform(0, M, size=2)
            a = rng.uniform(0, 2 * np.pi)
            for r in range(M):
                for c in range(M):
                    dr, dc = r + 0.5 - cr, c + 0.5 - cc
                    u, v = dr * np.cos(a) + dc * np.sin(a), -dr * np.sin(a) + dc * np.cos(a)
                    if abs(u) <= w / 2 and abs(v) <= h / 2:
                        blocked[r][c] = True
    else:
        centres, radii, active = arm_obstacles(1, M, rng, 5)
        elbow, hand = arm_joints(M)
        P = 5.0 * M
        blocked = [[False] * M for _ in range(M)]
        for i in range(M):
            for j in range(M):
                for k in np.flatnonzero(active[0]):
                    p = centres[0, k]
                    for a, b in (((P / 2, P / 2), elbow[i, j]), (elbow[i, j], hand[i, j])):
                        a, b = np.asarray(a), np.asarray(b)
                        t = np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0, 1)
                        if np.linalg.norm(p - (a + t * (b - a))) <= radii[0, k]:
                            blocked[i][j] = True
    free = [(r, c) for r in range(M) for c in range(M) if not blocked[r][c]]
    goal = free[rng.integers(len(free))] if free else (0, 0)
    wraps = task_wraps(task)
    dist = [[-1] * M for _ in range(M)]
    dist[goal[0]][goal[1]] = 0
    queue = deque([goal])
    while queue:
        r, c = queue.popleft()
        for dr, dc in ((-1, 0), (0, 1), (1, 0), (0, -1)):
            rr, cc = r + dr, c + dc
            if wraps:
                rr, cc = rr % M, cc % M
            if 0 <= rr < M and 0 <= cc < M and not blocked[rr][cc] and dist[rr][cc] < 0:
                dist[rr][cc] = dist[r][c] + 1
                queue.append((rr, cc))
    return blocked, dist


def bench_data(quick: bool = False) -> list[dict]:
    rows = []
    for task, M in SETTINGS:
        n = int((20_000 if quick else 100_000) * (15 / M) ** 2)
        t = time.perf_counter()
        generate(task, M, n, 0, progress=False)
        ours = n / (time.perf_counter() - t)
        rng = np.random.default_rng(0)
        m = 10 if quick else 100
        t = time.perf_counter()
        for _ in range(m):
            plain_python_map(task, M, rng)
        plain = m / (time.perf_counter() - t)
        rows.append(dict(task=task, map_size=M, maps=n, maps_per_s=ours, plain_maps_per_s=plain,
                         speedup=ours / plain, seconds_for_100k=100_000 / ours))
    return rows
