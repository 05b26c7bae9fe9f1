"""Planning metrics over a batch of maps, for distance predictions (N, M, M) or action scores (N, 4, M, M).

Counted cells are free cells that can reach the goal, goal excluded (label >= 1). The greedy action of
a distance prediction steps to the valid neighbour (inside the map, or wrapped on a torus, and free)
with the lowest predicted distance; of action scores, the valid action with the highest score. Ties
go to the first action in the order up, right, down, left. An action is optimal when it reaches a
cell one step closer to the goal. Cell metrics are pooled over all counted cells of the batch.
"""
from __future__ import annotations

import math

import numpy as np

from spt.errors import SPTError
from spt.data.labels import ACTIONS, neighbour_values

METRICS = ("action_accuracy", "hard_action_accuracy", "pct_opt", "pct_suc", "repro_accuracy", "mse")


def greedy_actions(pred: np.ndarray, blocked: np.ndarray, wrap: bool) -> np.ndarray:
    """``(N, M, M)`` action index chosen at every cell (-1 where no neighbour is valid)."""
    pred = np.asarray(pred, dtype=np.float64)
    if pred.ndim == 3:
        score = -neighbour_values(np.nan_to_num(pred, nan=np.inf), blocked, wrap, invalid=np.inf)
    elif pred.ndim == 4 and pred.shape[1] == 4:
        valid = np.isfinite(neighbour_values(np.zeros(blocked.shape), blocked, wrap, invalid=np.inf))
        score = np.where(valid, np.nan_to_num(pred, nan=-np.inf), -np.inf)
    else:
        raise SPTError(f"prediction must be distances (N, M, M) or action scores (N, 4, M, M), got {pred.shape}")
    act = score.argmax(axis=1)
    act[~np.isfinite(score.max(axis=1))] = -1
    return act


def optimal_actions(labels: np.ndarray, wrap: bool) -> np.ndarray:
    """``(N, 4, M, M)`` bool: the action leads to a cell one step closer to the goal."""
    lab = labels.astype(np.float64)
    nv = neighbour_values(lab, labels < 0, wrap, invalid=np.inf)
    return nv == (lab - 1)[:, None]


def _pick(mask4: np.ndarray, act: np.ndarray) -> np.ndarray:
    got = np.take_along_axis(mask4, np.maximum(act, 0)[:, None], axis=1)[:, 0]
    return got & (act >= 0)


def strict_scores(pred: np.ndarray, labels: np.ndarray, goals: np.ndarray, wrap: bool) -> dict:
    """Two stricter readings of action accuracy, for comparing scales (not used by the tables):
    ``single_target_accuracy`` counts a cell right only when the greedy action is the *first* optimal
    action in the order up, right, down, left (a classifier scored against one target action per cell,
    ties not forgiven); ``maps_all_right`` is the share of maps on which every counted cell is right."""
    lab = np.asarray(labels)
    counted = lab >= 1
    act = greedy_actions(pred, lab == -1, wrap)
    optimal = optimal_actions(lab, wrap)
    target = optimal.argmax(axis=1)
    single = (act == target) & counted
    good = _pick(optimal, act) & counted
    cells = counted.sum()
    all_right = (good.sum(axis=(1, 2)) == counted.sum(axis=(1, 2)))
    return dict(single_target_accuracy=100.0 * single.sum() / cells if cells else float("nan"),
                maps_all_right=100.0 * all_right.mean() if len(lab) else float("nan"))


def rollout(act: np.ndarray, start: int, goal: int, wrap: bool) -> list:
    """The cells ``(row, col)`` visited by following one map's action field ``act`` (M, M) from ``start``
    until the goal, a cell with no valid action, or a repeated cell (a loop)."""
    M = act.shape[-1]
    r, c = divmod(int(start), M)
    path, seen = [(r, c)], {(r, c)}
    while r * M + c != goal and act[r, c] >= 0:
        dr, dc = ACTIONS[act[r, c]]
        r, c = r + dr, c + dc
        if wrap:
            r, c = r % M, c % M
        if (r, c) in seen or not (0 <= r < M and 0 <= c < M):
            path.append((r, c))
            break
        path.append((r, c))
        seen.add((r, c))
    return path


def heuristic_distance(goals: np.ndarray, map_size: int, wrap: bool, kind: str = "euclidean") -> np.ndarray:
    """Obstacle-blind distance to the goal ``(N, M, M)``; torus-aware when ``wrap``."""
    M = map_size
    gr, gc = np.divmod(np.asarray(goals), M)
    dr = np.abs(np.arange(M)[None, :, None] - gr[:, None, None])
    dc = np.abs(np.arange(M)[None, None, :] - gc[:, None, None])
    if wrap:
        dr, dc = np.minimum(dr, M - dr), np.minimum(dc, M - dc)
    if kind == "euclidean":
        return np.hypot(dr, dc)
    if kind == "manhattan":
        return (dr + dc).astype(np.float64)
    raise SPTError(f"unknown heuristic {kind!r}")


def right_cells(pred: np.ndarray, labels: np.ndarray, wrap: bool) -> np.ndarray:
    """``(N, M, M)``: the counted cells (free, reachable, not the goal) where ``pred``'s greedy action is optimal."""
    return _pick(optimal_actions(labels, wrap), greedy_actions(pred, labels == -1, wrap)) & (labels >= 1)


def hard_cells(labels, goals, wrap, optimal=None) -> np.ndarray:
    """Counted cells where the greedy Euclidean heuristic picks a non-optimal action.

    ``optimal`` is ``optimal_actions(labels, wrap)`` when the caller has it already.
    """
    h = heuristic_distance(goals, labels.shape[-1], wrap, "euclidean")
    act = greedy_actions(h, labels == -1, wrap)
    optimal = optimal_actions(labels, wrap) if optimal is None else optimal
    return (labels >= 1) & ~_pick(optimal, act)


def steps_to_goal(act: np.ndarray, goals: np.ndarray, wrap: bool) -> np.ndarray:
    """Steps the greedy policy needs from every cell to reach the goal; -1 if it never does.

    Binary lifting over the policy's next-cell table: O(log(M*M)) passes instead of M*M steps.
    """
    N, M, _ = act.shape
    cells = np.arange(M * M)
    r, c = np.divmod(cells, M)
    nxt = np.tile(cells, (N, 1))
    a = act.reshape(N, -1)
    for k, (dr, dc) in enumerate(ACTIONS):
        rr, cc = r + dr, c + dc
        if wrap:
            rr, cc = rr % M, cc % M
        inside = (rr >= 0) & (rr < M) & (cc >= 0) & (cc < M)
        target = np.where(inside, rr.clip(0, M - 1) * M + cc.clip(0, M - 1), cells)
        sel = a == k
        nxt[sel] = np.broadcast_to(target, (N, M * M))[sel]
    rows = np.arange(N)[:, None]
    nxt[np.arange(N), goals] = goals  # the goal absorbs
    levels = int(np.ceil(np.log2(M * M))) + 1
    jumps = [nxt]
    for _ in range(levels - 1):
        j = jumps[-1]
        jumps.append(j[rows, j])
    pos = np.tile(cells, (N, 1))
    steps = np.zeros((N, M * M), dtype=np.int64)
    g = goals[:, None]
    for k in range(levels - 1, -1, -1):
        cand = jumps[k][rows, pos]
        move = cand != g
        pos = np.where(move, cand, pos)
        steps += move * (1 << k)
    hit = np.where(nxt[rows, pos] == g, steps + 1, -1)
    hit[pos == g] = 0  # only the goal itself
    return hit.reshape(N, M, M)


def repro_accuracy(pred: np.ndarray, labels: np.ndarray) -> float:
    """The reproduction's accuracy function, quirks included, averaged over maps as it was.

    Its labels mark obstacles and unreachable cells alike with -1. For cells (i, j) with i, j < M-1
    only, it takes the neighbours up (i-1; at i = 0 Python's index -1 wraps to the last row), down,
    right and left (j-1 wraps likewise); a neighbour whose value is 0 (falsy: the goal) or that is in
    its obstacle list (cells with label -1 and both coordinates < M-1) is set to 1e9; it marks every
    direction equal to the minimum. A free cell is correct when some direction is marked on both the
    truth and the prediction; cells in the last row or column are never marked but still counted.
    """
    truth = np.where(labels < 0, -1.0, labels.astype(np.float64))
    pred = np.asarray(pred, dtype=np.float64)
    N, M, _ = truth.shape
    obst = truth == -1
    inner = np.zeros((M, M), dtype=bool)
    inner[:M - 1, :M - 1] = True
    in_list = obst & inner[None]

    def marks(v):
        i = np.arange(M - 1)
        up = v[:, (i - 1) % M][:, :, :M - 1]
        down = v[:, i + 1][:, :, :M - 1]
        right = v[:, :M - 1][:, :, i + 1]
        left = v[:, :M - 1][:, :, (i - 1) % M]
        vals = np.stack([up, down, right, left], axis=1)
        vals = np.where(vals != 0, vals, 1e9)
        blocked = np.stack([
            np.concatenate([np.zeros((N, 1, M - 1), bool), in_list[:, :M - 2, :M - 1]], axis=1),
            np.concatenate([in_list[:, 1:M - 1, :M - 1], np.zeros((N, 1, M - 1), bool)], axis=1),
            np.concatenate([in_list[:, :M - 1, 1:M - 1], np.zeros((N, M - 1, 1), bool)], axis=2),
            np.concatenate([np.zeros((N, M - 1, 1), bool), in_list[:, :M - 1, :M - 2]], axis=2),
        ], axis=1)
        vals = np.where(blocked, 1e9, vals)
        return vals == vals.min(axis=1, keepdims=True)

    correct = (marks(truth) & marks(pred)).any(axis=1) & ~obst[:, :M - 1, :M - 1]
    free = (~obst).reshape(N, -1).sum(axis=1)
    per_map = 100.0 * correct.reshape(N, -1).sum(axis=1) / np.maximum(free, 1)
    return float(per_map.mean())


# Per-map counts behind the ratio metrics: metric -> (numerator, denominator).
RATIOS = {"action_accuracy": ("correct", "cells"), "hard_action_accuracy": ("hard_correct", "hard"),
          "pct_opt": ("opt", "cells")}


def bootstrap_intervals(per_map: dict, reps: int = 1000, seed: int = 0, level: float = 0.95) -> dict:
    """Map-level bootstrap: resample maps with replacement and pool their cells; ``{metric: [lo, hi]}``."""
    n = len(per_map["cells"])
    if n == 0:
        return {k: [float("nan"), float("nan")] for k in RATIOS}
    idx = np.random.default_rng(seed).integers(0, n, size=(reps, n))
    out = {}
    for name, (num, den) in RATIOS.items():
        a, b = per_map[num][idx].sum(1), per_map[den][idx].sum(1)
        vals = 100.0 * a / np.maximum(b, 1)
        lo, hi = np.quantile(vals, [(1 - level) / 2, (1 + level) / 2])
        out[name] = [float(lo), float(hi)]
    return out


def t_quantile(level: float, df: float) -> float:
    """The two-sided ``level`` quantile of Student's t with ``df`` degrees of freedom (``scipy.stats.t.ppf``'s value,
    from ``scipy.special``: scipy.stats takes seconds to import, and every chapter's kernel would pay it)."""
    from scipy.special import stdtrit  # half a second to import; only intervals need it (not `spt runs`, say)
    return float(stdtrit(df, (1 + level) / 2))


def t_half_width(values, level: float = 0.95) -> float:
    """Half-width of the Student-t interval of the mean of ``values`` (over seeds); NaN for fewer than two."""
    v = np.asarray(values, dtype=float)
    v = v[~np.isnan(v)]
    if len(v) < 2:
        return float("nan")
    return t_quantile(level, len(v) - 1) * float(v.std(ddof=1)) / len(v) ** 0.5


def _welch(a, b) -> tuple[float, float, float]:
    """(mean of a minus mean of b, its standard error, Welch-Satterthwaite degrees of freedom); NaN error and df
    with fewer than two of either, df NaN where the error is 0."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    diff = float(a.mean() - b.mean())
    if len(a) < 2 or len(b) < 2:
        return diff, float("nan"), float("nan")
    va, vb = a.var(ddof=1) / len(a), b.var(ddof=1) / len(b)
    if va + vb == 0:
        return diff, 0.0, float("nan")
    return diff, math.sqrt(va + vb), (va + vb) ** 2 / (va ** 2 / (len(a) - 1) + vb ** 2 / (len(b) - 1))


def welch_p(a, b) -> float:
    """Two-sided p-value of Welch's t-test of equal means (NaN with fewer than two of either; 1 or 0 when both
    samples are constant and equal or not)."""
    from scipy.special import stdtr  # as in t_quantile: only tests of differences need it
    diff, se, df = _welch(a, b)
    if math.isnan(se):
        return float("nan")
    if se == 0:
        return 1.0 if diff == 0 else 0.0
    return float(2 * stdtr(df, -abs(diff) / se))


def welch_interval(a, b, level: float = 0.95) -> tuple[float, float, float]:
    """Mean of ``a`` minus mean of ``b`` and its Welch t-interval (NaN bounds with fewer than two of either)."""
    diff, se, df = _welch(a, b)
    if math.isnan(se):
        return diff, math.nan, math.nan
    if se == 0:
        return diff, diff, diff
    h = t_quantile(level, df) * se
    return diff, diff - h, diff + h


def holm(pvalues) -> list[float]:
    """Holm's step-down adjustment of a family of p-values (NaN entries stay NaN and do not count in the family):
    reject where the adjusted value is below the level, and the family-wise error stays at the level."""
    p = [float(x) for x in pvalues]
    order = sorted((i for i, x in enumerate(p) if not math.isnan(x)), key=lambda i: p[i])
    out, running = [float("nan")] * len(p), 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (len(order) - rank) * p[i]))
        out[i] = running
    return out


def evaluate(pred: np.ndarray, labels: np.ndarray, goals: np.ndarray, wrap: bool, chunk: int = 512,
             intervals: bool = False) -> dict:
    """All metrics (percentages 0-100, ``mse`` in squared steps) for one batch of predictions.

    With ``intervals``, ``ci95`` holds map-level bootstrap 95 % intervals of the ratio metrics."""
    pred, labels, goals = np.asarray(pred), np.asarray(labels), np.asarray(goals)
    if labels.ndim != 3 or pred.shape[0] != labels.shape[0] or pred.shape[-2:] != labels.shape[-2:]:
        raise SPTError(f"prediction shape {pred.shape} does not fit labels {labels.shape}")
    sums = dict(cells=0, correct=0, hard=0, hard_correct=0, opt=0, suc=0, sq=0.0, reach=0)
    per_map = {k: [] for k in ("cells", "correct", "hard", "hard_correct", "opt")}
    for s in range(0, len(labels), chunk):
        p, lab, g = pred[s:s + chunk], labels[s:s + chunk], goals[s:s + chunk]
        counted = lab >= 1
        act = greedy_actions(p, lab == -1, wrap)
        optimal = optimal_actions(lab, wrap)
        good = _pick(optimal, act) & counted
        hard = hard_cells(lab, g, wrap, optimal)
        hit = steps_to_goal(act, g, wrap)
        for key, mask in (("cells", counted), ("correct", good), ("hard", hard), ("hard_correct", good & hard),
                          ("opt", (hit == lab) & counted)):
            per_map[key].append(mask.sum(axis=(1, 2)))
        sums["cells"] += int(counted.sum())
        sums["correct"] += int(good.sum())
        sums["hard"] += int(hard.sum())
        sums["hard_correct"] += int((good & hard).sum())
        sums["opt"] += int(((hit == lab) & counted).sum())
        sums["suc"] += int(((hit >= 0) & counted).sum())
        if p.ndim == 3:
            reach = lab >= 0
            sums["sq"] += float(((p.astype(np.float64) - lab) ** 2)[reach].sum())
            sums["reach"] += int(reach.sum())

    def pct(a, b):
        return 100.0 * a / b if b else float("nan")

    is_dist = pred.ndim == 3
    extra = {}
    if intervals:
        extra["ci95"] = bootstrap_intervals({k: np.concatenate(v) if v else np.zeros(0, int)
                                             for k, v in per_map.items()})
    return dict(
        action_accuracy=pct(sums["correct"], sums["cells"]),
        hard_action_accuracy=pct(sums["hard_correct"], sums["hard"]),
        pct_opt=pct(sums["opt"], sums["cells"]),
        pct_suc=pct(sums["suc"], sums["cells"]),
        repro_accuracy=repro_accuracy(pred, labels) if is_dist else float("nan"),
        mse=sums["sq"] / sums["reach"] if is_dist and sums["reach"] else float("nan"),
        hard_cell_share=pct(sums["hard"], sums["cells"]),
        num_cells=sums["cells"],
        num_maps=int(len(labels)),
        **extra,
    )
