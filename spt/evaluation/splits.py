"""The test splits as they are: what removing training duplicates takes out, against a fresh draw.

``make_splits`` removes every validation and test map that also occurs (with its goal) in the training split.
The maps removed are the ones most likely to repeat: mostly the obstacle-free ones, whose only freedom is the
goal cell. So a test split holds more obstacles and more hard cells than a plain draw from the generator, and
the hard-cell share a page quotes depends on which sample it comes from. ``describe_split`` measures both
samples; ``split_descriptions`` stores the measurement in the evaluation store (``data/evals``).
"""
from __future__ import annotations

import dataclasses

import numpy as np

from spt.recipes import make_config
from spt.data.datasets import DataConfig, generate, load_or_make_splits, map_keys
from spt.fileio import data_dir
from spt.evaluation.metrics import hard_cells
from spt.paper import SETTINGS
from spt.store import RunStore, cached_json, eval_folder
from spt.evaluation.scoring import evaluate_model


def sample_shares(obstacles, goals, labels, wrap: bool) -> dict:
    """Obstacle, unreachable and hard-cell shares of a sample of maps (percent), and its obstacle-free maps."""
    free = labels != -1
    counted = labels >= 1
    hard = hard_cells(labels, goals, wrap)
    return {"maps": int(len(goals)),
            "obstacle-free maps (%)": 100.0 * float((obstacles.reshape(len(goals), -1).sum(1) == 0).mean()),
            "obstacle cells (%)": 100.0 * float((~free).mean()),
            "unreachable free cells (%)": 100.0 * float((labels == -2).sum() / max(1, free.sum())),
            "hard cells (% of counted)": 100.0 * float(hard.sum() / max(1, counted.sum()))}


def describe_split(cfg: DataConfig) -> dict:
    """The test split of ``cfg`` beside the draw it was cut from (the same generator, seed and count, before the
    duplicates of training maps were removed): how many maps went, how many of those had no obstacle, and the
    shares of both samples."""
    splits = load_or_make_splits(cfg, root=data_dir() / "datasets", progress=False)
    test = splits["test"]
    seed = np.random.SeedSequence(cfg.seed).spawn(3)[2]  # the test split's child seed (make_splits)
    draw = generate(cfg.task, cfg.map_size, cfg.num_test, seed, cfg.max_obstacles, progress=False)
    train_keys = set(map_keys(splits["train"]).tolist())
    removed = np.array([k in train_keys for k in map_keys(draw).tolist()], dtype=bool)
    empty = draw.obstacles.reshape(len(draw), -1).sum(1) == 0
    return dict(data_config=dataclasses.asdict(cfg), test_sha256=test.sha256,
                removed=int(removed.sum()), removed_obstacle_free=int((removed & empty).sum()),
                obstacle_free_in_draw=int(empty.sum()),
                split=sample_shares(test.obstacles, test.goals, test.labels, test.wrap),
                draw=sample_shares(draw.obstacles, draw.goals, draw.labels, draw.wrap))


def split_descriptions(profile: str = "cpu", settings=SETTINGS, force: bool = False) -> list[dict]:
    """``describe_split`` of each setting's test split under ``profile``, from the evaluation store when current."""
    out = []
    for task, M in settings:
        data = make_config(task, M, profile).data
        path = eval_folder() / f"split-{data.key}.json"
        rec = cached_json(path, lambda: describe_split(data),
                          current=lambda r: r.get("data_config") == dataclasses.asdict(data), force=force)
        out.append(dict(rec, task=task, map_size=M))
    return out


def mean_distance_mse(cfg: DataConfig) -> float:
    """The squared error of always predicting the mean distance on ``cfg``'s test split (reachable cells): a run
    whose test MSE sits there has learned nothing about the map. Cached in the evaluation store, so a chapter
    reads it without regenerating the splits."""
    def compute():
        test = load_or_make_splits(cfg, root=data_dir() / "datasets", progress=False)["test"]
        reach = test.labels[test.labels >= 0].astype(float)
        return dict(data_config=dataclasses.asdict(cfg), test_sha256=test.sha256,
                    mse=float(((reach - reach.mean()) ** 2).mean()))
    return cached_json(eval_folder() / f"mean-mse-{cfg.key}.json", compute,
                       current=lambda r: r.get("data_config") == dataclasses.asdict(cfg))["mse"]


FRESH_SEED = 20261218  # the seed of the fresh draws the headline cells are also scored on (not any split's seed)


def fresh_draw_score(run: str, profile: str = "cpu", force: bool = False) -> dict:
    """Run ``run`` scored on a fresh draw of its setting's generator (the test split's size, no maps removed),
    beside its stored test-split score; stored in the evaluation store."""
    rec = RunStore().record_by_name(run)
    cfg = make_config(rec["config"]["task"], rec["config"]["map_size"], profile).data
    n = rec["data_sizes"]["test"] if "data_sizes" in rec else cfg.num_test

    def compute():
        draw = generate(cfg.task, cfg.map_size, n, FRESH_SEED, cfg.max_obstacles, progress=False)
        m = evaluate_model(f"run:{run}", draw)
        keep = ("action_accuracy", "hard_action_accuracy", "pct_opt", "hard_cell_share", "num_maps", "ci95")
        return dict(run=run, seed=FRESH_SEED, maps=n, draw_sha256=draw.sha256,
                    fresh={k: m[k] for k in keep if k in m},
                    split={k: rec["metrics"][k] for k in keep if k in rec["metrics"]})
    return cached_json(eval_folder() / f"fresh-{run}.json", compute,
                       current=lambda r: r.get("run") == run and r.get("maps") == n, force=force)
