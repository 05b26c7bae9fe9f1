"""The mapping chapter's numbers: the classical baseline, the SPT on the true map, the mapper runs."""
from __future__ import annotations


import numpy as np
import pandas as pd

from spt.recipes import MAPPER_PER_PROFILE, make_config
from spt.models.mapper import PROJECTION_VERSION, gather_views, map_scores, plan_on_map, planner_input, project_depth, sample_positions
from spt.training.mapper_train import EVAL_POSITIONS_SEED
from spt.store import RunStore, cached_json, data_dir, eval_folder
from spt.data.observations import load_or_render
from spt.data.sim import Camera
from spt.evaluation.scoring import evaluate_predictions
from spt.models.inference import load_run_model, predict
from spt.evaluation.metrics import _pick, greedy_actions, optimal_actions, t_half_width
from spt.runs.sweep import load_results, load_spec
from spt.report.glue import seeds_cell
from spt.report.regimes import has_learned, heuristic_bar, mapper_maps, reference_rows, unhandicapped
from spt.report.matched import SWEEP_DIR
from spt.report.figures import finish_figure
import matplotlib.pyplot as plt
import torch

BASELINE_LABELS = {"classical": "classical: depth grid + exact planning",
                   "classical_depth_noise": "classical, depth noise 0.5 cells",
                   "ceiling": "frozen SPT on the true map"}
BASELINE_DEPTH_NOISE = 0.5  # cells: the robustness variant of sweeps/mappers.yaml, given to the classical baseline too
SHOWN = {"action_accuracy": "action %", "hard_action_accuracy": "hard-cell %", "pct_opt": "%Opt",
         "map_accuracy": "map accuracy %", "obstacle_iou": "obstacle IoU %"}


def chapter_planner(profile: str = "cpu", sweep: str | None = None) -> str:
    """The frozen SPT the chapter's mapper runs plan with: the planner of the runs the mapper sweep's manifest
    (``data/sweeps/mappers.csv``, or ``sweep``'s) names, else the profile's (its Table 1 navigation cell). The
    baselines' ceiling and every run the chapter reads use it, so an older sweep reads against its own planner."""
    names = load_results(sweep or MAPPER_SWEEP)
    store = RunStore()
    planners = {rec["config"].get("planner_run") for name in (names["run"] if names is not None and "run" in names else ())
                if isinstance(name, str) and (rec := store.record_by_name(name)) is not None
                and rec["config"].get("profile") == profile}
    return planners.pop() if len(planners) == 1 else make_config("nav", 15, profile, "mapper").planner_run


def mapper_config(profile: str = "cpu", seed: int = 0, planner: str | None = None, **overrides):
    """A mapper run's config as the chapter reads it: the profile's, planning through ``planner`` (default
    ``chapter_planner``: pass it where many configs are built, so the manifest is read once)."""
    return make_config("nav", 15, profile, "mapper", seed,
                       overrides={"planner_run": planner or chapter_planner(profile), **overrides})


def test_maps(profile: str = "cpu"):
    """The profile's mapper config and the test maps its runs are scored on."""
    cfg = mapper_config(profile)
    return cfg, mapper_maps(cfg.data, cfg.val_maps, cfg.test_maps)[1]


def test_views(profile: str = "cpu", num: int | None = None, progress: bool = False):
    """The first ``num`` (default: all) mapper test maps of a profile with their views (cached once rendered)."""
    cfg, test = test_maps(profile)
    return cfg, load_or_render(test, num or len(test), Camera(image_size=cfg.image_size),
                               root=data_dir() / "observations", progress=progress)


def baselines(profile: str = "cpu") -> dict:
    """Classical mapping + exact planning, and the frozen SPT on the true map, on the mapper's test maps
    and view positions; cached in the evaluation store (``data/evals/mapping-baselines-<profile>.json``)."""
    cfg, maps = test_maps(profile)
    planner_stored = RunStore().record_by_name(cfg.planner_run) is not None

    def current(rec):
        rows = rec.get("rows", {})
        return (rec.get("maps_sha256") == maps.sha256 and rec.get("planner_run") == cfg.planner_run
                and rec.get("projection_version") == PROJECTION_VERSION
                and ("ceiling" in rows) == planner_stored and "classical_depth_noise" in rows)
    return cached_json(eval_folder() / f"mapping-baselines-{profile}.json", lambda: _baseline_rows(profile), current)


def _baseline_rows(profile: str) -> dict:
    _, maps = test_maps(profile)
    cfg, obs = test_views(profile)
    positions = sample_positions(obs.valid, cfg.views_per_map, np.random.default_rng(EVAL_POSITIONS_SEED))
    _, depth = gather_views(obs.rgb, obs.depth, positions)
    rows = {}
    noise = np.random.default_rng(EVAL_POSITIONS_SEED + 1).normal(0.0, BASELINE_DEPTH_NOISE, depth.shape)
    for key, cells in (("classical", depth.astype(np.float32) * obs.far / 255.0),
                       ("classical_depth_noise", np.clip(depth.astype(np.float32) * obs.far / 255.0 + noise, 0, obs.far))):
        estimated = project_depth(cells.astype(np.float32), positions, cfg.map_size, 90.0)
        rows[key] = evaluate_predictions(plan_on_map(estimated, obs.maps.goals, unknown_free=False), obs.maps)
        rows[key].update(map_scores((estimated >= 0.5).astype(float), obs.maps.obstacles))
    store = RunStore()
    if store.record_by_name(cfg.planner_run):
        model = load_run_model(store.resolve(cfg.planner_run))
        ceiling = evaluate_predictions(predict(model, obs.maps), obs.maps)
        ceiling.update(map_scores(obs.maps.obstacles.astype(float), obs.maps.obstacles))
        rows["ceiling"] = ceiling
    return dict(profile=profile, maps_sha256=maps.sha256, test_maps=len(obs), planner_run=cfg.planner_run,
                views_per_map=cfg.views_per_map, image_size=cfg.image_size, projection_version=PROJECTION_VERSION,
                rows=rows)


def _against(runs, base: dict, against: str) -> list[tuple[str, str]]:
    """Action and hard-cell accuracy of mapper ``runs`` (mean ± 95 % t-interval over seeds) against one baseline
    row: per metric, the comparison's word ("above", "below", "not distinguishable from") and its phrase."""
    parts = []
    for key, label in (("action_accuracy", "action accuracy"), ("hard_action_accuracy", "hard-cell accuracy")):
        v = np.array([r.metric(key) for r in runs])
        h, b = t_half_width(v), base[key]
        if np.isnan(h):
            word = "above" if v.mean() > b else "below"
            parts.append((word, f"{label} {v.mean():.2f} % (one seed) against {against} {b:.2f} %: {word}"))
        else:
            word = "above" if v.mean() - h > b else "below" if v.mean() + h < b else "not distinguishable from"
            parts.append((word, f"{label} {v.mean():.2f} ± {h:.2f} % ({len(v)} seeds), {word} {against} {b:.2f} %"))
    return parts


def claim3_verdict(profile: str = "cpu", store=None) -> str:
    """Claim 3 from the stored runs: the planning-loss mapper (no map labels) against classical mapping + exact
    planning on the same test maps and views, on action and hard-cell accuracy (95 % t-interval over seeds
    against the classical baseline's single value), with the map-supervised mapper as the upper bound, and the
    same comparison under depth noise."""
    store = store or RunStore()
    rows = baselines(profile)["rows"]
    planning = _kind_runs(profile, store, mapper_loss="planning")
    if not planning:
        return "Claim 3 cannot be judged yet: no planning-loss mapper run is stored."
    parts = _against(planning, rows["classical"], "classical")
    holds = all(word == "above" for word, _ in parts)
    bar = heuristic_bar(profile)
    action = float(np.mean([r.metric("action_accuracy") for r in planning]))
    learned = has_learned(planning, bar)
    mapped = _kind_runs(profile, store, mapper_loss="map")
    upper = (f" The map-supervised mapper reaches {np.mean([r.metric('action_accuracy') for r in mapped]):.2f} % "
             f"action accuracy ({len(mapped)} seed{'s' if len(mapped) > 1 else ''}).") if mapped else ""
    noisy = _kind_runs(profile, store, mapper_loss="planning", depth_noise=BASELINE_DEPTH_NOISE)
    under_noise = (f" With depth noise (σ = {BASELINE_DEPTH_NOISE:g} cells) on both: "
                   + "; ".join(p for _, p in _against(noisy, rows["classical_depth_noise"], "classical")) + "."
                   if noisy and "classical_depth_noise" in rows else "")
    ceiling, classical = rows.get("ceiling"), rows["classical"]
    capped = [(label, ceiling[k], classical[k]) for k, label in (("action_accuracy", "action accuracy"),
                                                                 ("hard_action_accuracy", "hard-cell accuracy"))
              if ceiling and ceiling[k] < classical[k]]
    bound = (" The planner bounds it: the frozen SPT on the *true* map reaches "
             + " and ".join(f"{c:.2f} % {label} (classical {b:.2f} %)" for label, c, b in capped)
             + ", below classical mapping's exact planning, so no mapper planning through this SPT can beat classical "
             "there; the comparison tests the planner as much as the mapper." if capped else "")
    verdict = (f"Claim 3 **{'holds' if holds else 'does not hold'} here** (it needs the mapper above classical on both)"
               if learned else f"Claim 3 **cannot be judged here**: the planning-loss mapper's action accuracy "
               f"({action:.2f} %) is at or below the obstacle-blind heuristic's ({bar:.2f} %), so it has not learned "
               "at this budget and its comparison does not count")
    return "The planning-loss mapper: " + "; ".join(p for _, p in parts) + f". {verdict}.{upper}{under_noise}{bound}"


MAPPER_SWEEP = "mappers"  # sweeps/mappers.yaml: every trained mapper kind the table shows, with its seeds


def mapper_start(profile: str = "cpu") -> str:
    """How the mapper sweep's planning-loss point starts: its initial obstacle probability, or PyTorch's default."""
    init = kind_point(profile, mapper_loss="planning").get("mapper_init", 0.0)
    return f"at obstacle probability {init:g}" if init else "where PyTorch's initialisation puts it"


def stored_mapper_runs(table: pd.DataFrame) -> int:
    """How many trained mapper runs a ``mapper_table`` holds (its "k of n" seed cells, summed)."""
    return sum(int(str(v).split(" of ")[0]) for v in table["seeds"] if " of " in str(v))


def mapper_table(profile: str = "cpu", store=None) -> pd.DataFrame:
    """Every mapper kind of ``sweeps/mappers.yaml`` (built at ``profile``) as "mean ± 95 % t-interval" over its
    stored seeds, then the two baselines. A kind with no stored seed reads "not run"."""
    store = store or RunStore()
    spec = load_spec(SWEEP_DIR / f"{MAPPER_SWEEP}.yaml")
    kinds: dict = {}
    planner = chapter_planner(profile)
    for p in spec["points"]:
        over = {k: v for k, v in p.items() if k not in ("label", "seed")}
        rec = store.run(mapper_config(profile, p.get("seed", 0), planner, **over))
        kinds.setdefault(p.get("label", over.get("mapper_loss")), []).append(rec)
    rows = []
    for label, recs in kinds.items():
        done = [r for r in recs if r is not None and r.complete]
        row = {"kind": f"mapper: {label}", "seeds": f"{len(done)} of {len(recs)}"}
        for key, name in SHOWN.items():
            row[name] = seeds_cell([r.metric(key) for r in done])
        row["minutes"] = f"{np.mean([r.minutes for r in done]):.1f}" if done else "—"
        rows.append(row)
    for key, m in baselines(profile)["rows"].items():
        rows.append({"kind": BASELINE_LABELS[key], "seeds": "—", **{name: f"{m[k]:.2f}" for k, name in SHOWN.items()},
                     "minutes": "—"})
    refs = reference_rows(profile)  # what a mapper must beat on the same test maps: no map at all
    for key, label in (("euclidean", "obstacle-blind heuristic (no map)"), ("random", "random valid action")):
        rows.append({"kind": label, "seeds": "—", **{name: f"{refs[key][k]:.2f}" if k in refs[key] else "—"
                                                     for k, name in SHOWN.items()}, "minutes": "—"})
    return pd.DataFrame(rows)


def mapper_predictions(profile: str = "cpu", num: int = 3, kinds=("planning", "map"), store=None,
                       sweep: str | None = None) -> dict:
    """The first ``num`` mapper test maps at the fixed scoring view positions: for each estimate (classical
    depth projection, then the seed-0 run of each ``mapper_loss`` in ``kinds`` that is stored: the mapper sweep's,
    or regime sweep ``sweep``'s no-handicap point) its obstacle probabilities ``(num, M, M)`` and the distances
    planned on them (classical: exact shortest paths; a mapper: the frozen SPT). Also the true maps (``"maps"``)."""

    store = store or RunStore()
    cfg, obs = test_views(profile, num=num)
    positions = sample_positions(obs.valid, cfg.views_per_map, np.random.default_rng(EVAL_POSITIONS_SEED))
    rgb, depth = gather_views(obs.rgb, obs.depth, positions)
    classical = project_depth((depth.astype(np.float32) * obs.far / 255.0), positions, cfg.map_size, 90.0)
    out = {"maps": obs.maps, "estimates": {"classical": (classical, plan_on_map(classical, obs.maps.goals,
                                                                                  unknown_free=False))}}
    planner = None
    for loss in kinds:
        run_cfg = (unhandicapped(profile, sweep, loss) if sweep else
                   mapper_config(profile, 0, cfg.planner_run, **kind_point(profile, mapper_loss=loss)))
        rec = store.run(run_cfg) if run_cfg is not None else None
        if rec is None or not rec.complete:
            continue
        planner = planner or load_run_model(store.resolve(cfg.planner_run))
        mapper = load_run_model(store.resolve(rec.name))
        goals = torch.from_numpy(obs.maps.goals.astype(np.int64))
        with torch.no_grad():
            prob = torch.sigmoid(mapper(torch.from_numpy(rgb), torch.from_numpy(depth), torch.from_numpy(positions)))
            dist = planner(planner_input(prob, goals))
        out["estimates"][loss] = (prob.numpy(), dist.numpy())
    out["positions"] = positions
    return out


ESTIMATE_TITLES = {"classical": "classical (depth grid)", "planning": "mapper, planning loss",
                   "map": "mapper, map supervision", "sparse": "mapper, sparse paths", "noisy": "mapper, noisy distances"}


def plot_mapper_maps(pred: dict, index: int = 0):
    """One test map: the true map and true distances (left), then each estimate's obstacle probabilities
    (top; the view positions as dots) and the distances planned on it (bottom), with the cells where its
    greedy action is not optimal crossed."""

    maps, estimates = pred["maps"], pred["estimates"]
    lab = maps.labels[index:index + 1]
    M = maps.map_size
    fig, axes = plt.subplots(2, 1 + len(estimates), figsize=(2.6 * (1 + len(estimates)), 5.8), squeeze=False)
    true_d = lab[0].astype(float)
    true_d[lab[0] < 0] = np.nan
    vmax = np.nanmax(true_d)
    axes[0, 0].imshow(maps.obstacles[index], cmap="Greys", vmin=0, vmax=1)
    axes[0, 0].set_title("true map")
    axes[1, 0].imshow(true_d, cmap="viridis", vmin=0, vmax=vmax)
    axes[1, 0].set_title("true distances")
    pos = pred["positions"][index]
    pr, pc = np.divmod(pos[pos >= 0], M)
    for col, (name, (prob, dist)) in enumerate(estimates.items(), start=1):
        im = axes[0, col].imshow(prob[index], cmap="Greys", vmin=0, vmax=1)
        axes[0, col].plot(pc, pr, ".", color="tab:orange", ms=5)
        acc = 100.0 * ((prob[index] >= 0.5) == maps.obstacles[index].astype(bool)).mean()
        axes[0, col].set_title(f"{ESTIMATE_TITLES.get(name, name)}\nmap accuracy {acc:.1f} %", fontsize=11)
        d = np.where(np.isfinite(dist[index]), dist[index], np.nan).astype(float)
        d[lab[0] < 0] = np.nan
        axes[1, col].imshow(d, cmap="viridis", vmin=0, vmax=vmax)
        act = greedy_actions(np.nan_to_num(dist[index:index + 1], nan=1e6, posinf=1e6), lab == -1, maps.wrap)
        wrong = (lab[0] >= 1) & ~_pick(optimal_actions(lab, maps.wrap), act)[0]
        rr, cc = np.nonzero(wrong)
        axes[1, col].plot(cc, rr, "x", color="tab:red", ms=5, mew=1.5)
        axes[1, col].set_title(f"planned distances\n{len(rr)} cells with a wrong action", fontsize=11)
    gr, gc = divmod(int(maps.goals[index]), M)
    for ax in axes.ravel():
        ax.plot(gc, gr, "r*", ms=11)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.colorbar(im, ax=axes[0, -1], fraction=0.046, label="obstacle probability")
    return finish_figure(fig)


KIND_KEYS = ("mapper_loss", "depth_noise", "pose_noise", "heading_noise", "views_per_map", "mapper_inputs")


def kind_point(profile: str = "cpu", **kind) -> dict:
    """The fields the mapper sweep's point of this kind (``mapper_loss``, a handicap) sets, its start and view
    features included, without label and seed; the bare kind where the sweep has no such point."""
    defaults = make_config("nav", 15, profile, "mapper")
    same = lambda p: all(p.get(k, getattr(defaults, k)) == kind.get(k, getattr(defaults, k)) for k in KIND_KEYS)
    point = next((p for p in load_spec(SWEEP_DIR / f"{MAPPER_SWEEP}.yaml")["points"] if same(p)), kind)
    return {k: v for k, v in point.items() if k not in ("label", "seed")}


def _kind_runs(profile: str, store, **kind):
    planner, point = chapter_planner(profile), kind_point(profile, **kind)
    recs = [store.run(mapper_config(profile, seed, planner, **point)) for seed in (0, 1, 2)]
    return [r for r in recs if r is not None and r.complete]


def robustness_verdict(profile: str = "cpu", store=None) -> str:
    """How the planning-loss mapper's action and hard-cell accuracy change with depth noise and with RGB only
    (means over stored seeds, each against the clean RGB-D planning-loss mapper), and the classical baseline's
    change under the same depth noise."""
    store = store or RunStore()
    clean = _kind_runs(profile, store, mapper_loss="planning")
    if not clean:
        return "No planning-loss mapper is stored yet, so robustness cannot be judged."

    def mean(runs, key):
        return float(np.mean([r.metric(key) for r in runs]))
    parts = []
    for label, over in (("with depth noise (σ = 0.5 cells)", dict(mapper_loss="planning", depth_noise=BASELINE_DEPTH_NOISE)),
                        ("from RGB only", dict(mapper_loss="planning", mapper_inputs="rgb"))):
        runs = _kind_runs(profile, store, **over)
        if not runs:
            parts.append(f"{label}: not run yet")
            continue
        da = mean(runs, "action_accuracy") - mean(clean, "action_accuracy")
        dh = mean(runs, "hard_action_accuracy") - mean(clean, "hard_action_accuracy")
        dm = mean(runs, "map_accuracy") - mean(clean, "map_accuracy")
        parts.append(f"{label} ({len(runs)} seed{'s' if len(runs) > 1 else ''}) its action accuracy changes by {_signed(da)} points, hard-cell "
                     f"accuracy by {_signed(dh)} and map accuracy by {_signed(dm)}")
    rows = baselines(profile)["rows"]
    c, n = rows["classical"], rows["classical_depth_noise"]
    return ("Against the clean RGB-D planning-loss mapper: " + "; ".join(parts) + ". Classical mapping under the "
            f"same depth noise changes by {_signed(n['action_accuracy'] - c['action_accuracy'])} (action) and "
            f"{_signed(n['hard_action_accuracy'] - c['hard_action_accuracy'])} (hard cells).")


def _signed(x: float) -> str:
    """A difference with its sign, two decimals, and no "-0.00"."""
    return f"{x + 0.0:+.2f}" if round(x, 2) != 0 else "+0.00"


def mapper_cost(profile: str = "cpu", store=None) -> dict:
    """What the profile's mapper results cost: rendering (images, seconds, images/s, from the observation
    manifests stored with the first complete mapper run) and training (runs, total CPU-minutes)."""
    store = store or RunStore()
    runs = [r for r in store.runs(model="mapper") if r.complete and r.config.profile == profile]
    out = dict(runs=len(runs), train_minutes=float(sum(r.minutes for r in runs)),
               render_seconds=float("nan"), images=0, images_per_s=float("nan"))
    if runs:
        views = (store.record_by_name(runs[0].name) or {}).get("observations", {})
        out["render_seconds"] = float(sum(v["render_seconds"] for v in views.values()))
        out["images"] = int(sum(v["images"] for v in views.values()))
        out["images_per_s"] = out["images"] / out["render_seconds"] if out["render_seconds"] else float("nan")
    return out


def mapper_cost_md(profile: str = "cpu", store=None) -> str:
    """``mapper_cost`` as the chapter's sentence, with the paper profile's mapper budget beside it."""
    c = mapper_cost(profile, store)
    paper = MAPPER_PER_PROFILE["paper"]
    if c["runs"]:
        done = (f"The {c['runs']} mapper runs stored for this profile rendered {c['images']:,} views once "
                f"({c['render_seconds'] / 60:.1f} minutes on one core, {c['images_per_s']:.0f} images/s; every run "
                f"reuses the cache) and trained for {c['train_minutes']:.1f} minutes in all "
                f"({c['train_minutes'] / c['runs']:.1f} per run).")
    else:
        done = "No mapper run is stored for this profile yet, so there is no cost to report."
    return (done + f" The paper profile renders {paper['image_size']}-pixel views of {paper['train_maps']:,} "
            f"training and {paper['test_maps']:,} test maps and trains {paper['epochs']} epochs: a GPU job. "
            "The paper's own setting — Gibson or HM3D scenes in Habitat, their top-down occupancy cut into "
            "0.5 m cells — runs through the same interface, `make_simulator(\"habitat\", scene=...)`, where "
            "`habitat_sim` is installed.")


def planner_md(cfg, store=None) -> str:
    """Which frozen SPT a mapper config plans with: the profile's Table 1 navigation cell at its size, or another
    stored run of the profile, named by its recipe beside the cell."""
    cell = make_config("nav", cfg.map_size, cfg.profile).run_name
    if cfg.planner_run == cell:
        return f"the Table 1 navigation M={cfg.map_size} model"
    planner = (store or RunStore()).run(cfg.planner_run)
    return (f"the profile's navigation M={cfg.map_size} model under the `{planner.config.recipe if planner else '?'}` "
            f"recipe, which the mappers were trained against; the Table 1 cell is `{cell}`")


def planner_bound_md(profile: str = "cpu") -> str:
    """The discussion's paragraph on Claim 3, from the stored numbers: how well classical mapping recovers the maps,
    and where the frozen SPT caps any mapper."""
    rows = baselines(profile)["rows"]
    classical, ceiling = rows["classical"], rows.get("ceiling")
    text = (f"Classical mapping with exact shortest paths recovers {classical['map_accuracy']:.2f} % of the cells from "
            f"the same depth views and scores {classical['hard_action_accuracy']:.2f} % on hard cells")
    if ceiling:
        text += (f", while a mapper plans through the frozen SPT, which on the *true* map scores "
                 f"{ceiling['hard_action_accuracy']:.2f} % there")
    text += "."
    return text + " Whether a mapper beats classical mapping with a converged SPT is a question for the `paper` profile."
