"""Figures for the book (matplotlib); every function returns the figure."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from spt.data.datasets import PlanningData, generate
from spt.data.maps import arm_joints, arm_obstacles, configuration_space
from spt.paper import REPRO_ABLATIONS, SETTING_LABELS
from spt.evaluation.metrics import _pick, greedy_actions, hard_cells, optimal_actions, rollout, t_half_width
from spt.report.ablations import axis_values, grid_base


PAGE_INCHES = 10.0  # the widest figure whose 10-point text still reads at about 10 px once the page scales it


def finish_figure(fig):
    """Fit the figure to the page's width (a wider one is scaled down, its text kept in points, so that text stays
    readable where the page shrinks the image), lay it out and close it: returned as a cell's last value, a notebook
    draws it once."""
    width, height = fig.get_size_inches()
    if width > PAGE_INCHES:
        fig.set_size_inches(PAGE_INCHES, height * PAGE_INCHES / width)
    fig.tight_layout()
    plt.close(fig)
    return fig


def _distance_image(labels):
    img = labels.astype(float)
    img[labels < 0] = np.nan
    return img


def plot_samples(task: str, map_size: int, n: int = 3, seed: int = 0):
    """Sample maps (obstacles black, goal red) above their distance fields."""
    d = generate(task, map_size, n, seed, progress=False)
    fig, axes = plt.subplots(2, n, figsize=(2.6 * n, 5.2))
    for i in range(n):
        ax = axes[0, i]
        ax.imshow(d.obstacles[i], cmap="Greys", vmin=0, vmax=1)
        r, c = divmod(int(d.goals[i]), map_size)
        ax.plot(c, r, "r*", ms=10)
        ax.set_title(f"map {i}")
        im = axes[1, i].imshow(_distance_image(d.labels[i]), cmap="viridis")
        axes[1, i].set_title("steps to goal")
        fig.colorbar(im, ax=axes[1, i], fraction=0.046)
    for ax in axes.ravel():
        ax.set_xticks([])
        ax.set_yticks([])
    fig.suptitle(SETTING_LABELS.get((task, map_size), f"{task} M={map_size}"))
    return finish_figure(fig)


def plot_arm(map_size: int = 18, seed: int = 3, config=(4, 3)):
    """The arm's workspace with its circular obstacles beside the configuration space it induces."""
    rng = np.random.default_rng(seed)
    centres, radii, active = arm_obstacles(8, map_size, rng, 5)
    k = int(np.argmax(active.sum(1)))  # the sample with the most obstacles
    cs = configuration_space(centres[k:k + 1], radii[k:k + 1], active[k:k + 1], map_size)[0]
    P = 5.0 * map_size
    elbow, hand = arm_joints(map_size)
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 4.3))
    for c, r, on in zip(centres[k], radii[k], active[k]):
        if on:
            a.add_patch(plt.Circle(c, r, color="0.3"))
    i, j = config
    e, h = elbow[i, j], hand[i, j]
    colour = "tab:red" if cs[i, j] else "tab:blue"
    a.plot([P / 2, e[0], h[0]], [P / 2, e[1], h[1]], "-o", color=colour, lw=3)
    a.set_xlim(0, P)
    a.set_ylim(0, P)
    a.set_aspect("equal")
    a.set_title(f"workspace {P:.0f}x{P:.0f}, arm at cell ({i}, {j})")
    b.imshow(cs, cmap="Greys", origin="lower")
    b.plot(j, i, "o", color=colour, ms=8)
    b.set_xlabel("joint 2 index j (angle 2πj/M)")
    b.set_ylabel("joint 1 index i (angle 2πi/M)")
    b.set_title(f"configuration space M={map_size} (wraps)")
    return finish_figure(fig)


CURVE_LABELS = {"val_action_accuracy": "val action accuracy (%)", "val_hard_action_accuracy": "val hard-cell accuracy (%)",
                "val_pct_opt": "val %Opt", "val_loss": "val loss"}


def plot_learning_curves(frames: dict, metrics=("val_action_accuracy", "val_loss")):
    """Validation curves against training minutes, one panel per metric and one line per run."""
    fig, axes = plt.subplots(1, len(metrics), figsize=(5 * len(metrics), 3.8))
    axes = np.atleast_1d(axes)
    for label, df in frames.items():
        if len(df):
            for ax, m in zip(axes, metrics):
                ax.plot(df["train_minutes"], df[m], "-o", ms=3, label=label)
    for ax, m in zip(axes, metrics):
        ax.set_xlabel("training minutes")
        ax.set_ylabel(CURVE_LABELS.get(m, m))
        if m.endswith("loss"):
            ax.set_yscale("log")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    return finish_figure(fig)


def plot_prediction(pred: np.ndarray, data: PlanningData, index: int = 0, title: str = "prediction"):
    """True distances, predicted distances (one colour scale, with a bar) and the cells where the greedy
    policy on the prediction is not optimal; the goal is a red star in every panel."""
    lab = data.labels[index:index + 1]
    p = pred[index:index + 1]
    act = greedy_actions(p, lab == -1, data.wrap)
    wrong = (lab >= 1) & ~_pick(optimal_actions(lab, data.wrap), act)
    true = _distance_image(lab[0])
    shown = p[0].astype(float).copy()
    shown[lab[0] < 0] = np.nan
    top = np.nanmax(true) if np.isfinite(true).any() else 1.0
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.4))
    for ax, img, name in ((axes[0], true, "true steps to goal"), (axes[1], shown, title)):
        im = ax.imshow(img, cmap="viridis", vmin=0, vmax=top)
        ax.set_title(name)
        fig.colorbar(im, ax=ax, fraction=0.046, label="steps")
    axes[2].imshow(data.obstacles[index], cmap="Greys", vmin=0, vmax=1)
    rr, cc = np.nonzero(wrong[0])
    axes[2].plot(cc, rr, "x", color="tab:orange", ms=6, mew=2)
    axes[2].set_title(f"non-optimal greedy actions: {len(rr)}")
    gr, gc = divmod(int(data.goals[index]), data.map_size)
    for ax in axes:
        ax.plot(gc, gr, "r*", ms=12)
        ax.set_xticks([])
        ax.set_yticks([])
    return finish_figure(fig)


def plot_levers(df):
    """Validation action and hard-cell accuracy of each lever of a lever sweep, with its training minutes."""
    labels = [str(x) for x in df["label"]]
    y = np.arange(len(df))[::-1]
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 0.45 * len(df) + 1.2), sharey=True)
    for ax, col, name in ((a, "val_action_accuracy", "val action accuracy (%)"),
                          (b, "val_hard_action_accuracy", "val hard-cell accuracy (%)")):
        ax.barh(y, df[col], color="tab:blue")
        lo = float(np.nanmin(df[col]))
        ax.set_xlim(max(0.0, lo - (100 - lo) * 0.3), 100)
        ax.set_xlabel(name)
        ax.grid(axis="x", alpha=0.3)
        for yi, v in zip(y, df[col]):
            ax.text(v, yi, f" {v:.1f}", va="center", fontsize=8)
    for yi, t in zip(y, df["train_seconds"] / 60):
        b.text(101, yi, f"{t:.1f} min", va="center", fontsize=8)
    a.set_yticks(y, labels, fontsize=8)
    return finish_figure(fig)


PLANNER_COLOURS = {"SPT": "tab:blue", "VIN": "tab:orange", "GPPN": "tab:green"}


def plot_table1_dots(table, zoom=(90, 100)):
    """Table 1 as a dot plot: per setting one marker per planner row (ours filled, the paper's hollow, the
    reproduction's a cross), the heuristics and chance policies as short grey lines; the right panel zooms."""
    settings = [c for c in table.columns if c != "Overall"]
    x = np.arange(len(settings))
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.8))
    markers = {"SPT": "o", "VIN": "s", "GPPN": "^"}
    lines = {"Euclidean (obstacle-blind)": "--", "Manhattan (obstacle-blind)": "-.",
             "Chance: random valid action": ":", "Chance: constant action": (0, (1, 4))}
    for ax in axes:
        for row in table.index:
            planner, source = row.split(" (")[0], row.split(" (")[-1].rstrip(")")
            if planner not in markers:
                continue
            vals = np.array([v if isinstance(v, (int, float)) else np.nan for v in table.loc[row, settings]], float)
            ours = source.startswith("ours")
            offset = {"SPT": -0.18, "VIN": 0.0, "GPPN": 0.18}[planner] + (-0.05 if ours else 0.05)
            marker = "x" if source == "reproduction" else markers[planner]
            ax.plot(x + offset, vals, marker, ms=7, ls="none", color=PLANNER_COLOURS[planner],
                    mfc=PLANNER_COLOURS[planner] if ours else "none", label=row if ax is axes[0] else None)
        for row, style in lines.items():
            if row in table.index:
                for xi, v in zip(x, table.loc[row, settings]):
                    if isinstance(v, (int, float)):
                        ax.hlines(v, xi - 0.38, xi + 0.38, colors="grey", linestyles=style, lw=1.2)
                if ax is axes[0]:
                    ax.plot([], [], color="grey", ls=style, lw=1.2, label=row)
        ax.set_xticks(x, settings, fontsize=8)
        ax.grid(axis="y", alpha=0.3)
    axes[0].set_ylabel("test action accuracy (%)")
    axes[1].set_ylim(*zoom)
    axes[1].set_title(f"zoom: {zoom[0]}-{zoom[1]} %", fontsize=9)
    fig.legend(loc="lower center", ncol=4, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.17, 1, 1))
    plt.close(fig)
    return fig


def hardest_maps(data: PlanningData, n: int = 2) -> list:
    """Indices of the ``n`` maps with the most hard cells (where walking straight at the goal is wrong)."""
    counts = hard_cells(data.labels, data.goals, data.wrap).sum(axis=(1, 2))
    return [int(i) for i in np.argsort(-counts, kind="stable")[:n]]


def plot_hard_maps(preds: dict, data: PlanningData, indices):
    """One row per map, one panel per planner: its predicted distances (planners that predict action scores
    show the map), the greedy path (red) against the optimal one (white, dashed) from the hard cell farthest
    from the goal, and the cells whose greedy action is not optimal (orange crosses)."""
    fig, axes = plt.subplots(len(indices), len(preds), figsize=(3.6 * len(preds), 3.5 * len(indices)), squeeze=False)
    for row, i in enumerate(indices):
        lab, goal = data.labels[i:i + 1], int(data.goals[i])
        hard = hard_cells(lab, data.goals[i:i + 1], data.wrap)[0]
        pool = np.where(hard, lab[0], -1) if hard.any() else lab[0]
        start = int(np.argmax(pool))
        best = rollout(greedy_actions(lab.astype(float), lab == -1, data.wrap)[0], start, goal, data.wrap)
        for col, (name, pred) in enumerate(preds.items()):
            ax = axes[row, col]
            p = pred[i:i + 1]
            act = greedy_actions(p, lab == -1, data.wrap)
            wrong = (lab[0] >= 1) & ~_pick(optimal_actions(lab, data.wrap), act)[0]
            if p.ndim == 3:
                img = p[0].astype(float).copy()
                img[lab[0] < 0] = np.nan
                ax.imshow(img, cmap="viridis")
            ax.imshow(np.ma.masked_where(data.obstacles[i] == 0, data.obstacles[i]), cmap="Greys", vmin=0, vmax=1)
            path = rollout(act[0], start, goal, data.wrap)
            for cells, style in ((best, dict(color="white", ls="--", lw=2)), (path, dict(color="tab:red", lw=2))):
                rr, cc = zip(*cells)
                ax.plot(cc, rr, **style)
            rr, cc = np.nonzero(wrong)
            ax.plot(cc, rr, "x", color="tab:orange", ms=5, mew=1.5)
            gr, gc = divmod(goal, data.map_size)
            ax.plot(gc, gr, "r*", ms=12)
            sr, sc = divmod(start, data.map_size)
            ax.plot(sc, sr, "o", color="tab:red", ms=6)
            reached = path[-1] == (gr, gc)
            ax.set_title(f"{name}: {len(rr)} wrong cells\npath {len(path) - 1} steps "
                         f"({'optimal ' + str(len(best) - 1) if reached else 'goal not reached'})", fontsize=9)
            ax.set_xticks([])
            ax.set_yticks([])
    return finish_figure(fig)


def zoom_to_data(ax, values, floor=0.0, ceiling=100.0, min_pad=0.5) -> None:
    """Set the y-axis to the data's range with a little room (percentages stay within 0-100)."""
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], float)
    if len(v):
        pad = max(min_pad, 0.08 * (v.max() - v.min()))
        ax.set_ylim(max(floor, v.min() - pad), min(ceiling, v.max() + pad))


def plot_ablation_axes(points, repro: dict | None = None, heuristic=None):
    """One row per ablation axis; the left panel our test action accuracy per value (mean over seeds with 95 %
    t-interval bars; the default point stands at the default's value) beside the reproduction's one-seed accuracy
    and ``heuristic(max_obstacles)``, the Euclidean heuristic on each point's split, where given; the right panel the
    hard-cell accuracy. Each panel's y-axis follows its data; the figure stays narrow enough that its text reads at
    page width."""
    repro = REPRO_ABLATIONS if repro is None else repro
    base = grid_base(points)
    default = points[points.label == "default"]
    fig, axes = plt.subplots(len(repro), 2, figsize=(9.5, 2.5 * len(repro)), squeeze=False)
    for row, (axis, values) in enumerate(repro.items()):
        xs = axis_values(points, axis)
        for col, (metric, colour, label) in enumerate((("action_accuracy", "tab:blue", "ours: action"),
                                                       ("hard_action_accuracy", "tab:orange", "ours: hard cells"))):
            ax, shown = axes[row, col], []
            means, halves = [], []
            for v in xs:
                g = default if v == getattr(base, axis) else points[
                    (points.axis == axis) & (points.value == v) & (points.recipe == base.recipe)]
                vals = g[metric].dropna().to_numpy(float)
                means.append(vals.mean() if len(vals) else np.nan)
                halves.append(t_half_width(vals) if len(vals) > 1 else 0.0)
            ax.errorbar(range(len(xs)), means, yerr=halves, marker="o", capsize=4, color=colour, label=label)
            shown += [m - h for m, h in zip(means, halves)] + [m + h for m, h in zip(means, halves)]
            if col == 0:  # the reproduction's numbers are on its own metric: their own axis, on the right
                twin = ax.twinx()
                theirs = [values[v][0] if v in values else np.nan for v in xs]  # they ran fewer values
                twin.plot(range(len(xs)), theirs, "s--", color="grey")
                zoom_to_data(twin, theirs)
                twin.tick_params(axis="y", labelsize=10, colors="grey")
                if heuristic is not None:  # the obstacle-blind heuristic on each point's own test split
                    bars = [heuristic(v if axis == "max_obstacles" else base.data.max_obstacles) for v in xs]
                    ax.plot(range(len(xs)), bars, ":", color="black", label="Euclidean heuristic (action)")
                    shown += bars
            zoom_to_data(ax, shown)
            ax.set_xticks(range(len(xs)), [str(v) for v in xs], fontsize=10)
            ax.tick_params(axis="y", labelsize=10)
            ax.grid(alpha=0.3)
            ax.set_xlabel(axis.replace("_", " "), fontsize=11)
            ax.set_ylabel(("action %" if col == 0 else "hard-cell %"), fontsize=11)
    axes[0, 0].set_title("test action accuracy (grey, right axis: the reproduction, 1 seed, its metric)", fontsize=10)
    axes[0, 1].set_title("test hard-cell accuracy", fontsize=11)
    axes[0, 0].plot([], [], "s--", color="grey", label="reproduction (right axis)")
    axes[0, 0].legend(fontsize=9, loc="best")
    return finish_figure(fig)


def plot_strata(strata):
    """Action accuracy per bin of each stratum (obstacle regions, detour ratio), one line per predictor."""
    strata = strata.dropna(subset=["action_accuracy"])
    kinds = list(dict.fromkeys(strata["stratum"]))
    fig, axes = plt.subplots(1, len(kinds), figsize=(5.5 * len(kinds), 3.8), squeeze=False)
    for ax, kind in zip(axes[0], kinds):
        part = strata[strata.stratum == kind]
        bins = list(dict.fromkeys(part["bin"].astype(str)))
        for name, g in part.groupby("predictor", sort=False):
            y = g.set_index(g["bin"].astype(str))["action_accuracy"].reindex(bins)
            ax.plot(range(len(bins)), y.to_numpy(), marker="o", label=name,
                    ls="--" if "heuristic" in name else "-")
        ax.set_xticks(range(len(bins)), bins)
        ax.set_xlabel(kind)
        ax.set_ylabel("test action accuracy %")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    return finish_figure(fig)


def plot_views(obs, index: int = 0, cell=None):
    """The four views (RGB above depth) the agent has at one free cell of map ``index``, beside the map."""

    valid = obs.valid[index]
    M = valid.shape[0]
    if cell is None:
        free = np.argwhere(valid)
        cell = tuple(free[np.argmin(((free - (M - 1) / 2) ** 2).sum(1))])  # the free cell nearest the centre
    r, c = cell
    fig, axes = plt.subplots(2, 5, figsize=(12, 5))
    axes[0, 0].imshow(obs.maps.obstacles[index], cmap="Greys", vmin=0, vmax=1)
    axes[0, 0].plot(c, r, "o", color="tab:orange", ms=8)
    axes[0, 0].set_title("map, agent at the dot")
    axes[1, 0].axis("off")
    for k, name in enumerate(("up", "right", "down", "left")):
        axes[0, k + 1].imshow(obs.rgb[index, r, c, k])
        axes[0, k + 1].set_title(f"looking {name}")
        im = axes[1, k + 1].imshow(obs.depth[index, r, c, k].astype(float) * obs.far / 255, cmap="magma",
                                   vmin=0, vmax=obs.far)
        axes[1, k + 1].set_title("depth (cells)")
    fig.colorbar(im, ax=axes[1, 0], fraction=0.8, label="depth, cells")
    for ax in axes.ravel():
        ax.set_xticks([])
        ax.set_yticks([])
    return finish_figure(fig)
