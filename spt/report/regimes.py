"""Claim 3 where mapping is hard: each handicap of ``sweeps/mapper_regimes.yaml`` (depth noise, pose noise, fewer
positions with views, RGB only), the mapper runs trained under it, and classical mapping with exact planning on
exactly the same observations (``spt.training.mapper_train.scoring_observation``), beside the obstacle-blind
heuristic and a random valid action on the same test maps; a verdict per point on hard cells."""
from __future__ import annotations

import functools

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from spt.data.handicaps import Handicap
from spt.evaluation.metrics import t_half_width
from spt.evaluation.scoring import evaluate_predictions, load_predictor
from spt.models.mapper import (PROJECTION_VERSION, cast_rays, floor_depth, gather_views, map_scores, plan_on_map,
                               project_depth, sample_positions)
from spt.recipes import make_config
from spt.report.comparisons import Comparison
from spt.report.figures import zoom_to_data
from spt.report.glue import mean_pm
from spt.runs.sweep import load_spec
from spt.store import ROOT, RunStore, cached_json, data_dir, eval_folder
from spt.data.datasets import load_or_make_splits
from spt.data.observations import load_or_render
from spt.data.sim import Camera
from spt.training.mapper_train import EVAL_POSITIONS_SEED, scoring_observation

# The regime sweeps, newest first: at the budget sweeps/mapper_levers_budget.yaml chose on validation (4x epochs),
# and the first one, at the profile's mapper budget. The chapter reads the first whose planning-loss points (Claim 3's
# own question) hold every seed; the other stays readable in the lab notebook.
REGIME_SWEEPS = ("mapper_regimes_long", "mapper_regimes")
DEFAULT_VIEWS = 24  # the profile's positions with views per map (TrainConfig.views_per_map)
METRICS = {"action_accuracy": "action %", "hard_action_accuracy": "hard-cell %", "pct_opt": "%Opt",
           "obstacle_iou": "obstacle IoU %"}


def _cells(sigma: float) -> str:
    return f"{sigma:g} {'cell' if sigma == 1 else 'cells'}"


def regime_of(cfg) -> tuple[str, object]:
    """The handicap a mapper config is under, and its strength."""
    if cfg.mapper_inputs == "rgb":
        return "RGB only", "no depth"
    if cfg.pose_noise or cfg.heading_noise:
        return "pose noise", f"{_cells(cfg.pose_noise)}, {cfg.heading_noise:g}°"
    if cfg.depth_noise:
        return "depth noise", _cells(cfg.depth_noise)
    if cfg.views_per_map != DEFAULT_VIEWS:
        return "positions with views", cfg.views_per_map
    return "none", "—"


HANDICAP_ORDER = ("none", "depth noise", "pose noise", "positions with views", "RGB only")


MAPPER_KINDS = {"planning": "planning loss", "map": "map supervision"}  # a regime point's mapper_loss, as the book names it


def mapper_kind(cfg) -> str:
    """The kind of mapper a regime point trains: "planning loss" (Claim 3's own) or "map supervision" (its upper
    bound), read from its config, not its label."""
    return MAPPER_KINDS.get(cfg.mapper_loss, cfg.mapper_loss)


def regime_order(cfg) -> tuple:
    """Where a regime point stands in the book's tables and figure: by mapper kind (the planning loss first), then
    handicap, then strength (pose noise by heading, then position), whatever order its sweep trains in."""
    regime, _ = regime_of(cfg)
    strength = {"depth noise": (cfg.depth_noise,), "pose noise": (cfg.heading_noise, cfg.pose_noise),
                "positions with views": (cfg.views_per_map,)}.get(regime, ())
    return (cfg.mapper_loss != "planning", HANDICAP_ORDER.index(regime), strength)


def regime_sweep(profile: str = "cpu", store=None) -> str:
    """The regime sweep the book reads at ``profile``: the first of ``REGIME_SWEEPS`` whose planning-loss points
    have every seed stored complete (the last one when none has)."""
    store = store or RunStore()
    for name in REGIME_SWEEPS[:-1]:
        planning = [c for _, cfgs in regime_points(profile, name) for c in cfgs if c.mapper_loss == "planning"]
        if planning and all((r := store.run(c)) is not None and r.complete for c in planning):
            return name
    return REGIME_SWEEPS[-1]


def superseded_regime_sweeps(profile: str = "cpu", store=None) -> list[str]:
    """The regime sweeps the book does not read at ``profile`` (all but ``regime_sweep``'s): history, whose unrun
    points nobody plans to train."""
    read = regime_sweep(profile, store)
    return [name for name in REGIME_SWEEPS if name != read]


def regime_budget_md(sweep: str, profile: str = "cpu") -> str:
    """How long a regime sweep trains each mapper, and which budget that is."""
    cfg = regime_points(profile, sweep)[0][1][0]
    which = ("the profile's mapper budget" if sweep == REGIME_SWEEPS[-1] else
             "the budget `sweeps/mapper_levers_budget.yaml` chose on validation")
    return f"{cfg.epochs} epoch{'s' * (cfg.epochs != 1)} over {cfg.train_maps:,} maps with views ({which})"


def unhandicapped(profile: str, sweep: str, mapper_loss: str, seed: int = 0):
    """The config of a regime sweep's no-handicap point of one kind of mapper (``mapper_loss``), at ``seed``; None
    where the sweep has no such point."""
    for _, cfgs in regime_points(profile, sweep):
        if cfgs[0].mapper_loss == mapper_loss and regime_of(cfgs[0])[0] == "none":
            return next((c for c in cfgs if c.seed == seed), None)
    return None


def regime_points(profile: str = "cpu", sweep: str | None = None) -> list[tuple[str, list]]:
    """(label, the configs of its seeds) of every point of a regime sweep (``regime_sweep``'s by default), built at
    ``profile``."""
    spec = load_spec(ROOT / "sweeps" / f"{sweep or regime_sweep(profile)}.yaml")
    points: dict = {}
    for p in spec["points"]:
        over = {k: v for k, v in p.items() if k not in ("label", "seed")}
        points.setdefault(p["label"], []).append(make_config("nav", 15, profile, "mapper", p.get("seed", 0),
                                                             overrides=over))
    return list(points.items())


def _estimated_map(cfg, maps, camera: Camera):
    """Classical mapping's occupancy grid of ``maps`` under ``cfg``'s handicap, from the scoring positions' own
    observation (the one the mapper is scored on)."""
    views = load_or_render(maps, len(maps), camera, root=data_dir() / "observations", progress=False)
    positions = sample_positions(views.valid, cfg.views_per_map, np.random.default_rng(EVAL_POSITIONS_SEED))
    seen = scoring_observation(views, positions, Handicap.of(cfg))
    if cfg.mapper_inputs == "rgb":
        rgb, _ = gather_views(views.rgb, views.depth, positions)
        z, hits, ends = floor_depth(rgb, camera.fov_degrees, camera.height)
        return cast_rays(z, positions, cfg.map_size, camera.fov_degrees, seen.offsets, seen.turns, hits, ends)
    depth = seen.depth.astype(np.float32) * views.far / 255.0
    return project_depth(depth, positions, cfg.map_size, camera.fov_degrees, None, seen.offsets, seen.turns)


@functools.lru_cache(maxsize=4)
def mapper_maps(data, val_maps: int, test_maps: int):
    """The validation and test maps a mapper is chosen and scored on (loaded once per data config)."""
    splits = load_or_make_splits(data, root=data_dir() / "datasets", progress=False)
    return (splits["val"].subset(slice(0, val_maps)) if val_maps else splits["val"],
            splits["test"].subset(slice(0, test_maps)) if test_maps else splits["test"])


def classical_score(cfg) -> dict:
    """Classical mapping with exact planning under ``cfg``'s handicap, on its test maps and scoring positions (the
    mapper's own observation of them), with the map's IoU; RGB only estimates depth from the floor's colour. Cells
    never seen are planned as free or as blocked, whichever plans better on the validation maps (hard cells).
    Cached per handicap in ``data/evals``."""
    val, test = mapper_maps(cfg.data, cfg.val_maps, cfg.test_maps)
    h = Handicap.of(cfg)
    key = f"classical-{cfg.profile}-{test.sha256[:12]}-v{cfg.views_per_map}-{cfg.mapper_inputs}-" \
          f"d{h.depth_noise:g}-p{h.pose_noise:g}-h{h.heading_noise:g}"

    def compute():
        camera = Camera(image_size=cfg.image_size)
        on_val = _estimated_map(cfg, val, camera)
        hard = {free: evaluate_predictions(plan_on_map(on_val, val.goals, unknown_free=free), val,
                                           intervals=False)["hard_action_accuracy"] for free in (True, False)}
        unknown_free = hard[True] >= hard[False]
        estimated = _estimated_map(cfg, test, camera)
        metrics = evaluate_predictions(plan_on_map(estimated, test.goals, unknown_free=unknown_free), test,
                                       intervals=False)
        metrics.update(map_scores((estimated >= 0.5).astype(float), test.obstacles))
        return dict(key=key, projection_version=PROJECTION_VERSION, unknown_free=bool(unknown_free),
                    validation_hard={str(k): v for k, v in hard.items()}, metrics=metrics)
    rec = cached_json(eval_folder() / f"{key}.json", compute, lambda r: r.get("projection_version") == PROJECTION_VERSION)
    return dict(rec["metrics"], unknown_free=rec["unknown_free"])


def reference_rows(profile: str = "cpu") -> dict:
    """The obstacle-blind heuristic and a random valid action on the mapper's test maps (what a mapper must beat)."""
    cfg = make_config("nav", 15, profile, "mapper")
    maps = mapper_maps(cfg.data, cfg.val_maps, cfg.test_maps)[1]

    def compute():
        return {spec: evaluate_predictions(load_predictor(spec)(maps), maps, intervals=False)
                for spec in ("euclidean", "random")}
    return cached_json(eval_folder() / f"mapper-references-{profile}-{maps.sha256[:12]}.json", compute)


def heuristic_bar(profile: str = "cpu") -> float:
    """The obstacle-blind heuristic's action accuracy on the mapper's test maps: the bar a mapper must clear."""
    return reference_rows(profile)["euclidean"]["action_accuracy"]


def has_learned(runs, bar: float) -> bool:
    """Whether mapper ``runs`` learned: their mean action accuracy above ``bar`` (at or below it: not learned, and a
    comparison with them does not count)."""
    return bool(runs) and float(np.mean([r.metric("action_accuracy") for r in runs])) > bar


def regime_comparison(runs, classical: dict, metric: str = "hard_action_accuracy") -> Comparison | None:
    """The mapper's seeds minus classical mapping on ``metric`` (a t-interval: classical is one deterministic score)."""
    v = np.array([r.metric(metric) for r in runs], float)
    if not len(v):
        return None
    h = t_half_width(v)
    d = float(v.mean() - classical[metric])
    return Comparison("mapper", "classical", metric, d, d - h, d + h, True)


def point_name(regime: str, strength) -> str:
    """A regime point as the book names it: "no handicap", else the handicap and its strength."""
    return "no handicap" if regime == "none" else f"{regime} {strength}"


def regime_table(profile: str = "cpu", store=None, sweep: str | None = None) -> pd.DataFrame:
    """One row per regime point and mapper kind, numbers as numbers: the mapper's mean over seeds of each metric and
    its 95 % t-interval half-width (column "<metric> ±", NaN with one seed), classical mapping on the same
    observations, and the verdict on hard cells (supported: the mapper's interval above classical; not supported:
    below; inconclusive: overlapping, one seed, or a mapper at or below the obstacle-blind heuristic's action
    accuracy on the same maps, which has not learned at this budget). ``regime_views`` formats it for the page."""
    store = store or RunStore()
    bar = heuristic_bar(profile)
    rows = []
    points = sorted(regime_points(profile, sweep or regime_sweep(profile, store)),
                    key=lambda point: regime_order(point[1][0]))
    for _, cfgs in points:
        regime, strength = regime_of(cfgs[0])
        runs = [r for c in cfgs if (r := store.run(c)) is not None and r.complete]
        classical = classical_score(cfgs[0])
        c = regime_comparison(runs, classical)
        learned = has_learned(runs, bar)
        word = ("inconclusive" if c is None or not learned or c.direction == "tied" or np.isnan(c.low) else
                "supported" if c.direction == "ahead" else "not supported")
        row = {"handicap": regime, "strength": strength, "point": point_name(regime, strength),
               "mapper": mapper_kind(cfgs[0]), "seeds run": len(runs), "seeds planned": len(cfgs)}
        for key, name in METRICS.items():
            v = np.array([r.metric(key) for r in runs], float)
            row[name] = float(v.mean()) if len(v) else float("nan")
            row[f"{name} ±"] = t_half_width(v)  # NaN under two seeds
            row[f"classical {name}"] = classical.get(key, float("nan"))
        row["CPU-minutes a run"] = (float(np.mean([r.cpu_seconds for r in runs])) / 60 if runs else float("nan"))
        row["classical plans unseen cells as"] = "free" if classical.get("unknown_free") else "blocked"
        row["learned"] = learned if runs else None
        row["verdict"] = word if runs else "not trained yet"
        rows.append(row)
    return pd.DataFrame(rows)


def _per_handicap(rows: pd.DataFrame) -> list[str]:
    """"label (n): handicaps" for each verdict of one mapper kind's rows, the ungated ones apart."""
    kinds = [("not learned" if r["verdict"] == "inconclusive" and r["learned"] is not None and not r["learned"] else r["verdict"])
             for _, r in rows.iterrows()]
    said = {w: [n for n, k in zip(rows["point"], kinds) if k == w]
            for w in ("supported", "not supported", "inconclusive", "not learned", "not trained yet")}
    if len(said["not trained yet"]) == len(rows):
        return [f"not trained yet at this budget ({len(rows)} of {len(rows)} handicaps)"]
    return [f"{label} ({len(said[w])}): {'; '.join(said[w])}" for w, label in
            (("supported", "above classical mapping on hard cells"),
             ("not supported", "below it"), ("inconclusive", "not distinguishable or one seed"),
             ("not learned", "not learned at this budget (at or below the obstacle-blind heuristic)"),
             ("not trained yet", "not trained yet")) if said[w]]


def regime_summary_md(table: pd.DataFrame) -> str:
    """Where the planning-loss mapper beats classical mapping on hard cells, where it does not, and what is untested;
    then the same for the map-supervised mapper (the upper bound), with where its mean is above classical's: a
    markdown list, an item per mapper kind and under it one per verdict."""
    def item(title: str, rows: pd.DataFrame) -> str:
        return f"- {title}\n" + "\n".join(f"  - {line}" for line in _per_handicap(rows))
    text = item("**Planning-loss mapper**", table[table["mapper"] == "planning loss"])
    upper = table[table["mapper"] == "map supervision"]
    if len(upper):
        text += "\n" + item("**Map-supervised mapper** (the upper bound)", upper)
        ahead = [r["point"] for _, r in upper.iterrows() if r["learned"] is not None and r["learned"]
                 and r["hard-cell %"] > r["classical hard-cell %"]]
        if ahead:
            text += (f"\n  - its mean hard-cell accuracy is above classical mapping's under {'; '.join(ahead)}: there "
                     "the handicap costs the projection more than the learned mapper")
    return text


def plot_regimes(table: pd.DataFrame, metric: str = "hard-cell %"):
    """Hard-cell accuracy against each handicap's strength: the mappers (mean over seeds) and classical mapping."""
    regimes = [r for r in dict.fromkeys(table["handicap"]) if r != "none"]
    cols = 2
    rows_ = -(-len(regimes) // cols)
    fig, axes = plt.subplots(rows_, cols, figsize=(8, 3.3 * rows_), squeeze=False)
    base = table[table["handicap"] == "none"]
    for ax in axes.flat[len(regimes):]:
        ax.set_visible(False)
    for ax, regime in zip(axes.flat, regimes):
        part = pd.concat([base, table[table["handicap"] == regime]])
        if regime == "positions with views":  # the unhandicapped point is the default count: in its place
            part = part.assign(strength=part["strength"].replace("—", DEFAULT_VIEWS))
            part = part.sort_values("strength", key=lambda v: v.astype(int), kind="stable")
        labels = list(dict.fromkeys(str(s) for s in part["strength"]))
        x = np.arange(len(labels))
        for mapper, style in (("planning loss", "o-"), ("map supervision", "s--")):
            rows = part[part["mapper"] == mapper]
            y = rows[metric].to_numpy(float)
            ax.plot(x[:len(y)], y, style, label=f"mapper, {mapper}")
        classical = part[part["mapper"] == "planning loss"][f"classical {metric}"].to_numpy(float)
        ax.plot(x[:len(classical)], classical, "k^:", label="classical + exact planning")
        ax.set_xticks(x, labels, rotation=20, ha="right", fontsize=10)
        ax.set_title(regime, fontsize=12)
        ax.set_ylabel(metric)
        zoom_to_data(ax, [v for line in ax.get_lines() for v in line.get_ydata()])
    handles, names = axes[0][0].get_legend_handles_labels()  # below the panels: inside one, it hides a line
    fig.legend(handles, names, loc="lower center", ncol=3, fontsize=9, frameon=False)
    fig.tight_layout(rect=(0, 0.9 / (3.3 * rows_), 1, 1))
    plt.close(fig)
    return fig


def regime_views(table: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """The regime table as a reader reads it, narrow enough for the page: the planning-loss mapper's rows and the
    map-supervised mapper's (each metric's mean ± 95 % t-interval over seeds, whether it learned, the verdict), and
    classical mapping's, one row per handicap."""
    mappers = pd.DataFrame({
        "handicap": table["point"], "mapper": table["mapper"],
        "seeds": [f"{a} of {b}" for a, b in zip(table["seeds run"], table["seeds planned"])],
        **{name: [mean_pm(m, h) if m == m else "not run" for m, h in zip(table[name], table[f"{name} ±"])]
           for name in METRICS.values()},
        "CPU-min a run": [f"{v:.1f}" if v == v else "—" for v in table["CPU-minutes a run"]],
        "learned?": [{True: "yes", False: "no"}.get(v, "—") for v in table["learned"]],
        "verdict": table["verdict"]})
    kind = lambda name: mappers[mappers["mapper"] == name].drop(columns="mapper").reset_index(drop=True)
    classical = table.drop_duplicates(["point"])[
        ["point", *(f"classical {m}" for m in METRICS.values()), "classical plans unseen cells as"]]
    return kind("planning loss"), kind("map supervision"), classical.rename(
        columns=lambda c: c.removeprefix("classical ")).rename(
        columns={"point": "handicap", "plans unseen cells as": "unseen cells planned as"}).reset_index(drop=True)
