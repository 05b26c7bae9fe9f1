import numpy as np
import pytest

from spt.data.labels import OBSTACLE, UNREACHABLE, distance_labels


def brute_force(blocked, goal, wrap):
    """Bellman-Ford relaxation to a fixed point: independent of the BFS frontier code."""
    M = blocked.shape[0]
    INF = 10 ** 6
    d = np.full((M, M), INF)
    d[divmod(goal, M)] = 0
    changed = True
    while changed:
        changed = False
        for r in range(M):
            for c in range(M):
                if blocked[r, c]:
                    continue
                for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                    rr, cc = r + dr, c + dc
                    if wrap:
                        rr, cc = rr % M, cc % M
                    if 0 <= rr < M and 0 <= cc < M and not blocked[rr, cc] and d[rr, cc] + 1 < d[r, c]:
                        d[r, c] = d[rr, cc] + 1
                        changed = True
    out = np.where(d >= INF, UNREACHABLE, d)
    out[blocked] = OBSTACLE
    return out


@pytest.mark.parametrize("wrap", [False, True])
def test_labels_match_brute_force(rng, wrap):
    for M in (5, 6, 9):
        blocked = rng.random((12, M, M)) < 0.35
        goals = np.array([rng.choice(np.flatnonzero(~b.ravel())) for b in blocked])
        got = distance_labels(blocked, goals, wrap=wrap)
        for b, g, lab in zip(blocked, goals, got):
            np.testing.assert_array_equal(lab, brute_force(b, g, wrap))


def test_encoding_of_obstacles_and_unreachable_cells():
    blocked = np.zeros((1, 5, 5), bool)
    blocked[0, :, 2] = True  # a wall splits the map
    lab = distance_labels(blocked, np.array([0]))[0]
    assert lab[0, 0] == 0 and lab[4, 1] == 5
    assert (lab[:, 2] == OBSTACLE).all()
    assert (lab[:, 3:] == UNREACHABLE).all()
    # on a torus the wall no longer splits the map
    lab = distance_labels(blocked, np.array([0]), wrap=True)[0]
    assert lab[0, 4] == 1 and (lab[:, 3:] > 0).all()


def test_goal_on_obstacle_is_an_error():
    blocked = np.zeros((1, 5, 5), bool)
    blocked[0, 0, 0] = True
    with pytest.raises(ValueError, match="free cell"):
        distance_labels(blocked, np.array([0]))
