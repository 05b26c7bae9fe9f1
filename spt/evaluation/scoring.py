"""Scoring any predictor by name: reference predictors, the reproduction's checkpoints, stored runs."""
from __future__ import annotations

from pathlib import Path

from spt.data.datasets import PlanningData, load, load_or_make_splits
from spt.errors import SPTError
from spt.models.inference import load_repro_checkpoint, load_run_model, predict
from spt.evaluation.metrics import evaluate
from spt.evaluation.predictors import REFERENCE, reference_predict
from spt.store import ROOT, RunStore, cached_json, data_dir, eval_folder
from spt.recipes import make_config

PEER_DIR = ROOT.parent / "shared" / "peer"
PEER_CHECKPOINTS = {("nav", 15): "dspt15.ckpt", ("nav", 30): "dspt30.ckpt", ("manip", 18): "dspt18.ckpt"}


def load_predictor(spec: str):
    """``oracle`` | ``euclidean`` | ``manhattan`` | ``random`` | ``constant`` | ``repro:PATH`` | ``run:NAME`` |
    ``transfer:NAME`` -> callable(data) -> prediction."""
    if spec in REFERENCE:
        return lambda data: reference_predict(spec, data)
    kind, _, arg = spec.partition(":")
    if kind == "repro" and arg:
        model = load_repro_checkpoint(arg)
    elif kind == "run" and arg:
        model = load_run_model(RunStore().resolve(arg))
    elif kind == "transfer" and arg:  # zero-shot: the run's weights rebuilt for each dataset's map size
        folder = RunStore().resolve(arg)
        return lambda data: predict(load_run_model(folder, map_size=data.map_size), data)
    else:
        raise SPTError(f"unknown model {spec!r}; use oracle, euclidean, manhattan, random, constant, repro:CKPT, "
                       "run:NAME or transfer:NAME (a run's weights at another map size)")

    def run(data: PlanningData):
        if getattr(model, "map_size", data.map_size) != data.map_size:
            raise SPTError(f"model {spec} was built for M={model.map_size}, data has M={data.map_size}")
        return predict(model, data)
    return run


def evaluate_predictions(pred, data: PlanningData, intervals: bool = True) -> dict:
    """Every metric of a prediction (distances ``(N, M, M)`` or action scores ``(N, 4, M, M)``) on ``data``,
    with map-level bootstrap 95 % intervals (``ci95``) unless ``intervals`` is False."""
    return evaluate(pred, data.labels, data.goals, data.wrap, intervals=intervals)


def evaluate_model(spec: str, data) -> dict:
    """All metrics of predictor ``spec`` on ``data`` (a PlanningData or a dataset path)."""
    if not isinstance(data, PlanningData):
        data = load(data)
    if not len(data):
        raise SPTError("the dataset holds no maps: nothing to score")
    result = evaluate_predictions(load_predictor(spec)(data), data)
    result.update(model=spec, task=data.manifest["task"], map_size=data.map_size, data_sha256=data.sha256)
    return result


def peer_checkpoint(task: str, map_size: int, peer_dir=None):
    """Path of the reproduction's released checkpoint for a setting, or None when absent."""
    name = PEER_CHECKPOINTS.get((task, map_size))
    path = Path(peer_dir or PEER_DIR) / name if name else None
    return path if path and path.is_file() else None


def _tag(spec: str) -> str:
    if spec.startswith("repro:"):
        return "repro-" + Path(spec[6:]).stem
    return spec.replace(":", "-").replace("/", "_")


def score_path(spec: str, task: str, map_size: int, profile: str = "cpu") -> Path:
    """Where the evaluation store keeps predictor ``spec``'s score on the setting's test split at ``profile``."""
    return _score_file(spec, make_config(task, map_size, profile).data)


def _score_file(spec: str, dcfg) -> Path:
    """The evaluation-store file of predictor ``spec`` on data config ``dcfg``'s test split."""
    return eval_folder() / f"{_tag(spec)}-{dcfg.key}.json"


def score(spec: str, task: str, map_size: int, profile: str = "cpu", force: bool = False) -> dict:
    """Metrics of predictor ``spec`` on the profile's test split, cached in the evaluation store."""
    dcfg = make_config(task, map_size, profile).data  # the split every run of this setting is scored on
    return score_on(spec, dcfg, force=force, profile=profile)


def score_on(spec: str, dcfg, force: bool = False, profile: str = "") -> dict:
    """Metrics of predictor ``spec`` on the test split of data config ``dcfg`` (e.g. more obstacles than a
    profile's own), cached in the evaluation store under the data's key."""

    def compute():
        data = load_or_make_splits(dcfg, root=data_dir() / "datasets", progress=False)["test"]
        return dict(model=spec, task=dcfg.task, map_size=dcfg.map_size, profile=profile, data_config=dcfg.__dict__,
                    data_sha256=data.sha256, metrics=evaluate_predictions(load_predictor(spec)(data), data))
    return cached_json(_score_file(spec, dcfg), compute, force=force)


def validation_score(spec: str, dcfg, maps: int = 0) -> dict:
    """Metrics of predictor ``spec`` on the first ``maps`` validation maps of ``dcfg`` (all of them for 0): the
    maps a run chooses its checkpoint on, so a gate read there (e.g. "above the heuristic") spends no test data.
    Cached in the evaluation store; without intervals (a gate's bar is a point)."""

    def compute():
        data = load_or_make_splits(dcfg, root=data_dir() / "datasets", progress=False)["val"]
        data = data.subset(slice(0, maps)) if maps else data
        return dict(model=spec, task=dcfg.task, map_size=dcfg.map_size, split="val", maps=len(data),
                    data_config=dcfg.__dict__, split_sha256=data.sha256,
                    metrics=evaluate_predictions(load_predictor(spec)(data), data, intervals=False))
    return cached_json(eval_folder() / f"{_tag(spec)}-{dcfg.key}-val{maps or 'all'}.json", compute)


def peer_score(task: str, map_size: int, profile: str = "cpu", peer_dir=None):
    """The reproduction's checkpoint for a setting scored on the profile's test split: from the evaluation
    store when it holds the score (committed, so a clone without the checkpoints keeps it), else scored
    now from ``../shared/peer/``; None when neither exists."""
    name = PEER_CHECKPOINTS.get((task, map_size))
    if name is None:
        return None
    spec = f"repro:{Path(peer_dir or PEER_DIR) / name}"
    if not score_path(spec, task, map_size, profile).is_file() and peer_checkpoint(task, map_size, peer_dir) is None:
        return None
    return score(spec, task, map_size, profile)
