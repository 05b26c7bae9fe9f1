import numpy as np
from matplotlib.path import Path

from spt.data.datasets import generate
from spt.data.maps import arm_joints, arm_obstacles, configuration_space, maze_maps, navigation_maps


def test_same_seed_same_bytes_and_hash():
    a = generate("nav", 15, 300, 7, progress=False)
    b = generate("nav", 15, 300, 7, progress=False)
    c = generate("nav", 15, 300, 8, progress=False)
    assert a.obstacles.tobytes() == b.obstacles.tobytes() and a.labels.tobytes() == b.labels.tobytes()
    assert a.sha256 == b.sha256 != c.sha256
    m1, m2 = generate("manip", 18, 50, 3, progress=False), generate("manip", 18, 50, 3, progress=False)
    assert m1.sha256 == m2.sha256


def test_navigation_rectangles_against_polygon_test():
    M, K, n = 15, 5, 40
    maps = navigation_maps(n, M, np.random.default_rng(5), K)
    rng = np.random.default_rng(5)  # replay the draws in the generator's order
    counts = rng.integers(0, K + 1, size=n)
    sides = rng.integers(1, M // 2 + 1, size=(n, K, 2))
    centres = rng.uniform(0.0, M, size=(n, K, 2))
    angles = rng.uniform(0.0, 2 * np.pi, size=(n, K))
    pts = np.array([(r + 0.5, c + 0.5) for r in range(M) for c in range(M)])
    for i in range(n):
        want = np.zeros(M * M, bool)
        for k in range(counts[i]):
            h, w = sides[i, k] / 2
            u = np.array([np.cos(angles[i, k]), np.sin(angles[i, k])])
            v = np.array([-np.sin(angles[i, k]), np.cos(angles[i, k])])
            corners = [centres[i, k] + a * h * u + b * w * v for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
            want |= Path(corners).contains_points(pts, radius=1e-6) | Path(corners[::-1]).contains_points(pts, radius=1e-6)
        got = maps[i].ravel()
        assert (got == want).mean() > 0.995  # cells exactly on an edge may differ by rounding


def test_configuration_space_against_sampled_links():
    M = 18
    centres, radii, active = arm_obstacles(30, M, np.random.default_rng(2), 5)
    cspace = configuration_space(centres, radii, active, M)
    elbow, hand = arm_joints(M)
    base = np.array([2.5 * M, 2.5 * M])
    t = np.linspace(0, 1, 400)[:, None]
    checked = 0
    for n in range(30):
        for i, j in np.random.default_rng(n).integers(0, M, size=(20, 2)):
            pts = np.concatenate([base + t * (elbow[i, j] - base), elbow[i, j] + t * (hand[i, j] - elbow[i, j])])
            margins = [np.linalg.norm(pts - centres[n, k], axis=1).min() - radii[n, k]
                       for k in range(centres.shape[1]) if active[n, k]]
            if margins and min(abs(m) for m in margins) < 0.05:
                continue  # too close to call by sampling
            want = bool(margins) and min(margins) <= 0
            assert cspace[n, i, j] == want
            checked += 1
    assert checked > 500


def test_manipulation_obstacles_never_cover_the_base():
    M = 36
    centres, radii, active = arm_obstacles(2000, M, np.random.default_rng(0), 5)
    d = np.hypot(centres[..., 0] - 2.5 * M, centres[..., 1] - 2.5 * M)
    assert (d - radii >= 0.15 * 5 * M - 1e-9)[active].all()


def test_mazes_connect_every_room_and_keep_their_border():
    from spt.data.labels import distance_labels
    M = 15
    mazes = maze_maps(60, M, np.random.default_rng(3))
    assert mazes.shape == (60, M, M) and mazes.dtype == bool
    assert mazes[:, 0].all() and mazes[:, -1].all() and mazes[:, :, 0].all() and mazes[:, :, -1].all()
    rooms = np.zeros((M, M), bool)
    rooms[1:-1:2, 1:-1:2] = True
    assert not mazes[:, rooms].any()  # rooms are never walls
    # the backtracker's spanning tree joins every room to every other: all reachable from room (1, 1)
    labels = distance_labels(mazes, np.full(60, M + 1), wrap=False)
    assert (labels[:, rooms] >= 0).all()
    # the per-map free probability spans perfect mazes (about half the cells walls) to open rooms
    density = mazes.mean(axis=(1, 2))
    assert density.max() > 0.45 and density.min() < 0.3


def test_a_perfect_maze_is_a_tree():
    # with no wall freed, passages form a spanning tree: free cells = rooms + (rooms - 1) openings
    rng = np.random.default_rng(0)
    M = 11
    R = (M - 1) // 2
    for maze in maze_maps(200, M, rng):
        free = int((~maze).sum())
        if free == 2 * R * R - 1:
            break
    else:
        raise AssertionError("no perfect maze among 200 draws")
    assert free == 2 * R * R - 1


def test_maze_data_through_the_generator():
    d = generate("maze", 15, 20, seed=0, progress=False)
    assert d.manifest["task"] == "maze" and not d.wrap
    assert (d.obstacles.reshape(20, -1)[np.arange(20), d.goals] == 0).all()
    assert generate("maze", 15, 20, seed=0, progress=False).sha256 == d.sha256
