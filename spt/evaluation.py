"""Scoring any predictor by name: reference predictors, the reproduction's checkpoints, stored runs."""
from __future__ import annotations

from pathlib import Path

from .datasets import PlanningData, load
from .errors import SPTError
from .inference import load_repro_checkpoint, load_run_model, predict
from .metrics import evaluate
from .predictors import REFERENCE, reference_predict
from .runs import ROOT, RunStore

PEER_DIR = ROOT.parent / "shared" / "peer"
PEER_CHECKPOINTS = {("nav", 15): "dspt15.ckpt", ("nav", 30): "dspt30.ckpt", ("manip", 18): "dspt18.ckpt"}


def load_predictor(spec: str):
    """``oracle`` | ``euclidean`` | ``manhattan`` | ``repro:PATH`` | ``run:NAME`` -> callable(data) -> prediction."""
    if spec in REFERENCE:
        return lambda data: reference_predict(spec, data)
    kind, _, arg = spec.partition(":")
    if kind == "repro" and arg:
        model = load_repro_checkpoint(arg)
    elif kind == "run" and arg:
        model = load_run_model(RunStore().resolve(arg))
    else:
        raise SPTError(f"unknown model {spec!r}; use oracle, euclidean, manhattan, repro:CKPT or run:NAME")

    def run(data: PlanningData):
        if getattr(model, "map_size", data.map_size) != data.map_size:
            raise SPTError(f"model {spec} was built for M={model.map_size}, data has M={data.map_size}")
        return predict(model, data)
    return run


def evaluate_predictions(pred, data: PlanningData) -> dict:
    return evaluate(pred, data.labels, data.goals, data.wrap)


def evaluate_model(spec: str, data) -> dict:
    """All metrics of predictor ``spec`` on ``data`` (a PlanningData or a dataset path)."""
    if not isinstance(data, PlanningData):
        data = load(data)
    result = evaluate_predictions(load_predictor(spec)(data), data)
    result.update(model=spec, task=data.manifest["task"], map_size=data.map_size, data_sha256=data.sha256)
    return result


def peer_checkpoint(task: str, map_size: int, peer_dir=None):
    """Path of the reproduction's released checkpoint for a setting, or None when absent."""
    name = PEER_CHECKPOINTS.get((task, map_size))
    path = Path(peer_dir or PEER_DIR) / name if name else None
    return path if path and path.is_file() else None
