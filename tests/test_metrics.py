import math

import numpy as np
import pytest

from spt.data.datasets import generate
from spt.data.labels import ACTIONS, distance_labels
from spt.evaluation.metrics import evaluate, greedy_actions, optimal_actions, repro_accuracy, steps_to_goal
from spt.evaluation.predictors import euclidean, oracle


@pytest.fixture(scope="module")
def nav():
    return generate("nav", 15, 200, 11, progress=False)


@pytest.fixture(scope="module")
def manip():
    return generate("manip", 18, 100, 11, progress=False)


def valid_moves(blocked, r, c, wrap):
    M = blocked.shape[0]
    for k, (dr, dc) in enumerate(ACTIONS):
        rr, cc = r + dr, c + dc
        if wrap:
            rr, cc = rr % M, cc % M
        if 0 <= rr < M and 0 <= cc < M and not blocked[rr, cc]:
            yield k, rr, cc


@pytest.mark.parametrize("which", ["nav", "manip"])
def test_oracle_scores_100_except_repro(which, request):
    d = request.getfixturevalue(which)
    m = evaluate(oracle(d), d.labels, d.goals, d.wrap)
    for key in ("action_accuracy", "hard_action_accuracy", "pct_opt", "pct_suc"):
        assert m[key] == 100.0
    assert m["mse"] == 0.0
    assert m["repro_accuracy"] < 95.0


def test_adversarial_scores_only_where_every_move_is_optimal(nav):
    d = nav
    opt = optimal_actions(d.labels, False)
    scores = np.where(opt, 0.0, 1.0)  # prefers any non-optimal move
    m = evaluate(scores, d.labels, d.goals, False)
    forced = total = 0
    for n in range(len(d)):
        b = d.obstacles[n].astype(bool)
        for r, c in zip(*np.nonzero(d.labels[n] >= 1)):
            moves = [d.labels[n][rr, cc] == d.labels[n][r, c] - 1 for _, rr, cc in valid_moves(b, r, c, False)]
            forced += all(moves)
            total += 1
    assert m["action_accuracy"] == pytest.approx(100.0 * forced / total)
    assert m["hard_action_accuracy"] == 0.0 or forced > 0


def test_ties_go_to_the_first_valid_action_in_order(nav):
    d = nav.subset(slice(0, 20))
    act = greedy_actions(np.zeros(d.labels.shape), d.obstacles.astype(bool), False)
    for n in range(len(d)):
        b = d.obstacles[n].astype(bool)
        for r, c in zip(*np.nonzero(~b)):
            moves = list(valid_moves(b, r, c, False))
            assert act[n, r, c] == (moves[0][0] if moves else -1)


def test_goal_and_unreachable_cells_do_not_count():
    blocked = np.zeros((1, 7, 7), bool)
    blocked[0, :, 3] = True
    goals = np.array([0])
    labels = distance_labels(blocked, goals)
    pred = np.where(labels < 0, 0, labels).astype(float)
    base = evaluate(pred, labels, goals, False)
    assert base["action_accuracy"] == 100.0 and base["num_cells"] == 7 * 3 - 1  # goal excluded
    pred2 = pred.copy()
    pred2[0, :, 4:] = -5.0  # nonsense behind the wall, where the goal cannot be reached
    assert evaluate(pred2, labels, goals, False)["action_accuracy"] == 100.0
    scores = np.where(optimal_actions(labels, False), 1.0, 0.0)
    scores[0, :, 0, 0] = [5.0, -5.0, 3.0, 9.0]  # the goal's own action scores
    assert evaluate(scores, labels, goals, False)["action_accuracy"] == 100.0


def test_wraparound_is_used_on_the_torus():
    M = 7
    blocked = np.zeros((1, M, M), bool)
    labels = distance_labels(blocked, np.array([0]), wrap=True)
    assert labels[0, 0, M - 1] == 1 and labels[0, M - 1, M - 1] == 2
    pred = labels.astype(float)
    assert evaluate(pred, labels, np.array([0]), True)["action_accuracy"] == 100.0
    act = greedy_actions(pred, blocked, True)
    assert act[0, 0, M - 1] == 1  # "right" wraps to the goal
    # the torus-aware heuristic: Euclidean on the torus is perfect on an empty torus
    from spt.data.datasets import PlanningData
    d = PlanningData(blocked.astype(np.uint8), np.array([0]), labels, dict(wrap=True))
    assert evaluate(euclidean(d), labels, np.array([0]), True)["action_accuracy"] == 100.0


def rollout(act, goal, M, wrap, limit):
    out = np.full(M * M, -1)
    for s in range(M * M):
        pos, t = s, 0
        while pos != goal and t <= limit:
            k = act.ravel()[pos]
            if k < 0:
                break
            r, c = divmod(pos, M)
            rr, cc = r + ACTIONS[k][0], c + ACTIONS[k][1]
            if wrap:
                rr, cc = rr % M, cc % M
            if 0 <= rr < M and 0 <= cc < M:
                pos = rr * M + cc
            t += 1
        out[s] = t if pos == goal else -1
    return out.reshape(M, M)


@pytest.mark.parametrize("wrap", [False, True])
def test_steps_to_goal_matches_rollout(rng, wrap):
    M = 9
    blocked = rng.random((6, M, M)) < 0.2
    goals = np.array([rng.choice(np.flatnonzero(~b.ravel())) for b in blocked])
    labels = distance_labels(blocked, goals, wrap)
    pred = labels + rng.integers(0, 3, size=labels.shape)  # noisy: some loops, some detours
    act = greedy_actions(pred.astype(float), blocked, wrap)
    got = steps_to_goal(act, goals, wrap)
    for n in range(6):
        np.testing.assert_array_equal(got[n], rollout(act[n], goals[n], M, wrap, M * M))
    m = evaluate(pred.astype(float), labels, goals, wrap)
    assert m["pct_opt"] <= m["pct_suc"] <= 100.0


def repro_loop(pred, truth):
    """The reproduction's accuracy, transcribed as loops from its description."""
    M = truth.shape[0]
    obstacles = [[i, j] for i in range(M - 1) for j in range(M - 1) if truth[i, j] == -1]

    def actions(v):
        out = np.zeros((M, M, 4))
        for i in range(M - 1):
            for j in range(M - 1):
                vals = [1e9] * 4
                for k, (ii, jj) in enumerate(((i - 1, j), (i + 1, j), (i, j + 1), (i, j - 1))):
                    if v[ii][jj]:
                        vals[k] = v[ii][jj]
                    if [ii, jj] in obstacles:
                        vals[k] = 1e9
                out[i, j] = [1 if x == min(vals) else 0 for x in vals]
        return out

    t, p = actions(truth), actions(pred)
    free = correct = 0
    for i in range(M):
        for j in range(M):
            if truth[i, j] != -1:
                free += 1
                correct += any(t[i, j, k] == p[i, j, k] == 1 for k in range(4))
    return 100.0 * correct / free


def test_repro_accuracy_matches_loop_transcription(nav, rng):
    d = nav.subset(slice(0, 15))
    truth = np.where(d.labels < 0, -1, d.labels).astype(float)
    for pred in (truth, truth + rng.normal(0, 1, truth.shape), np.round(truth + rng.normal(0, 1, truth.shape))):
        want = np.mean([repro_loop(p, t) for p, t in zip(pred, truth)])
        assert repro_accuracy(pred, d.labels) == pytest.approx(want)


def test_shape_errors_are_clear(nav):
    from spt.errors import SPTError
    with pytest.raises(SPTError, match="prediction"):
        evaluate(np.zeros((3, 15, 15)), nav.labels, nav.goals, False)
    with pytest.raises(SPTError, match="action scores"):
        greedy_actions(np.zeros((2, 3, 15, 15)), nav.obstacles[:2].astype(bool), False)


def test_bootstrap_interval_holds_the_estimate_and_narrows_with_more_maps():
    from spt.evaluation.predictors import random_policy
    small, large = generate("nav", 15, 40, seed=5, progress=False), generate("nav", 15, 400, seed=5, progress=False)
    widths = []
    for d in (small, large):
        m = evaluate(random_policy(d), d.labels, d.goals, d.wrap, intervals=True)
        for k in ("action_accuracy", "hard_action_accuracy", "pct_opt"):
            lo, hi = m["ci95"][k]
            assert lo <= m[k] <= hi
        widths.append(m["ci95"]["action_accuracy"][1] - m["ci95"]["action_accuracy"][0])
    assert widths[1] < widths[0] / 2
    o = evaluate(oracle(large), large.labels, large.goals, large.wrap, intervals=True)
    assert o["ci95"]["action_accuracy"] == [100.0, 100.0]


def test_chance_policies_choose_valid_actions_and_are_reproducible():
    from spt.evaluation.metrics import greedy_actions
    from spt.evaluation.predictors import constant_policy, random_policy
    d = generate("nav", 15, 50, seed=6, progress=False)
    assert np.array_equal(random_policy(d), random_policy(d))
    blocked = d.labels == -1
    for pred in (random_policy(d), constant_policy(d)):
        act = greedy_actions(pred, blocked, d.wrap)
        free = d.labels >= 1
        assert (act[free] >= 0).all()  # every counted cell has a valid neighbour: a valid action is chosen
    act = greedy_actions(constant_policy(d), blocked, d.wrap)
    up_free = np.zeros_like(blocked)
    up_free[:, 1:] = ~blocked[:, :-1]
    assert (act[(d.labels >= 1) & up_free] == 0).all()  # "up" wherever up is valid
    m = evaluate(random_policy(d), d.labels, d.goals, d.wrap)
    assert 35 < m["action_accuracy"] < 70  # near chance, far from a planner


def test_strict_scores_do_not_forgive_ties():
    from spt.evaluation.metrics import strict_scores
    # open 3x3 map, goal in the bottom-right corner: from the top-left corner up/left are invalid,
    # right and down are both optimal (a tie); the first optimal action in order is "right"
    labels = np.array([[[4, 3, 2], [3, 2, 1], [2, 1, 0]]], dtype=np.int16)
    goals = np.array([8])
    prefer_down = labels.astype(float).copy()
    prefer_down[0, 0, 1] += 0.5  # the right neighbour looks worse: greedy steps down, still optimal
    s = strict_scores(labels.astype(float), labels, goals, wrap=False)
    assert s == {"single_target_accuracy": 100.0, "maps_all_right": 100.0}
    s = strict_scores(prefer_down, labels, goals, wrap=False)
    assert s["maps_all_right"] == 100.0 and s["single_target_accuracy"] < 100.0
    wrong = labels.astype(float).copy()
    wrong[0, 1, 2] = 9.0  # from (0, 2) stepping down now looks bad: the greedy action goes left, away
    assert strict_scores(wrong, labels, goals, wrap=False)["maps_all_right"] == 0.0


def test_rollout_follows_actions_and_stops_at_a_loop():
    from spt.evaluation.metrics import rollout
    act = np.full((3, 3), 1)  # always step right
    assert rollout(act, start=0, goal=2, wrap=False) == [(0, 0), (0, 1), (0, 2)]
    act[0, 1] = 3  # right, then left: a loop between (0, 0) and (0, 1)
    assert rollout(act, start=0, goal=2, wrap=False) == [(0, 0), (0, 1), (0, 0)]
    act = np.full((3, 3), 1)
    assert rollout(act, start=2, goal=1, wrap=True) == [(0, 2), (0, 0), (0, 1)]  # through the torus edge
    act[1, 1] = -1
    assert rollout(act, start=4, goal=0, wrap=False) == [(1, 1)]  # no valid action


def test_hard_map_panels_draw_every_planner(rng):
    from spt.data.datasets import generate
    from spt.report.figures import hardest_maps, plot_hard_maps
    d = generate("nav", 9, 12, seed=2, progress=False)
    idx = hardest_maps(d, 2)
    assert len(idx) == 2 and len(set(idx)) == 2
    action_scores = rng.normal(size=(2, 4, 9, 9))
    fig = plot_hard_maps({"true": d.labels[idx].astype(float), "noise": action_scores}, d.subset(idx), range(2))
    titles = [ax.get_title() for ax in fig.axes]
    assert titles[0].startswith("true: 0 wrong cells") and "optimal" in titles[0]


def test_welch_p_matches_scipy_and_holm_steps_down():
    from scipy import stats
    from spt.evaluation.metrics import holm, welch_p
    a, b = [98.0, 98.4, 97.9], [96.0, 96.9, 95.5, 96.2]
    assert welch_p(a, b) == pytest.approx(stats.ttest_ind(a, b, equal_var=False).pvalue)
    assert math.isnan(welch_p([1.0], [2.0, 3.0])) and welch_p([1, 1], [1, 1]) == 1.0 and welch_p([1, 1], [2, 2]) == 0.0
    # Holm: the smallest of m p-values times m, the next times m-1, ..., kept monotone and at most 1; NaN left out
    assert holm([0.01, 0.04, 0.03, float("nan"), 0.5]) == pytest.approx([0.04, 0.09, 0.09, float("nan"), 0.5],
                                                                        nan_ok=True)
    assert holm([]) == [] and holm([0.6, 0.6]) == [1.0, 1.0]


def test_welch_interval_matches_scipy():
    from scipy import stats
    from spt.evaluation.metrics import welch_interval
    a, b = [98.0, 98.4, 97.9], [96.0, 96.9, 95.5, 96.2]
    d, lo, hi = welch_interval(a, b)
    res = stats.ttest_ind(a, b, equal_var=False)
    ci = res.confidence_interval(0.95)
    assert d == pytest.approx(sum(a) / 3 - sum(b) / 4)
    assert (lo, hi) == pytest.approx((ci.low, ci.high))
    assert math.isnan(welch_interval([1.0], [2.0, 3.0])[1])
