"""Turning datasets into model inputs, running models over them, and loading stored models."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from spt.data.datasets import PlanningData, check_map_size
from spt.errors import SPTError
from spt.fileio import load_torch
from spt.models import build_model
from spt.models.spt import SPT


def default_device() -> torch.device:
    return torch.device("cuda" if torch.cuda.is_available() else "cpu")


def model_inputs(obstacles: np.ndarray, goals: np.ndarray) -> torch.Tensor:
    """``(B, 2, M, M)`` float: channel 0 the obstacle map, channel 1 the one-hot goal."""
    B, M, _ = obstacles.shape
    x = torch.zeros(B, 2, M * M)
    x[:, 0] = torch.from_numpy(obstacles.reshape(B, -1).astype(np.float32))
    x[torch.arange(B), 1, torch.from_numpy(np.asarray(goals, dtype=np.int64))] = 1.0
    return x.view(B, 2, M, M)


@torch.no_grad()
def predict(model, data: PlanningData, batch_size: int = 0, device=None) -> np.ndarray:
    """Model outputs over a dataset: distances ``(N, M, M)`` or action scores ``(N, 4, M, M)``.

    ``batch_size`` 0 picks 256 maps at M=15 and fewer for larger maps (same cells per batch)."""
    device = device or next(model.parameters()).device
    batch_size = batch_size or max(4, int(256 * (15 / data.map_size) ** 2))
    was_training = model.training
    model.eval()
    outs = []
    for s in range(0, len(data), batch_size):
        x = model_inputs(data.obstacles[s:s + batch_size], data.goals[s:s + batch_size]).to(device)
        outs.append(model(x).float().cpu().numpy())
    model.train(was_training)
    M = data.map_size
    return np.concatenate(outs) if outs else np.zeros((0, M, M), np.float32)


def load_repro_checkpoint(path) -> SPT:
    """The reproduction's released Lightning checkpoint as our ``SPT`` (same weights, same buffer)."""
    path = Path(path)
    if not path.is_file():
        raise SPTError(f"checkpoint not found: {path} (the reproduction's checkpoints live in ../shared/peer/)")
    state = load_torch(path).get("state_dict")
    need = ("model.pos_encoder.pe", "model.transformer_encoder.layers.0.linear1.weight")
    if not isinstance(state, dict) or not all(isinstance(state.get(k), torch.Tensor) for k in need):
        raise SPTError(f"{path}: not one of the reproduction's Lightning SPT checkpoints (no state_dict with "
                       "model.pos_encoder.pe and the transformer's layers)")
    pe = state["model.pos_encoder.pe"]
    d_model, length = pe.shape[1], pe.shape[2]
    M = int(round(length ** 0.5))
    layers = len({k.split(".")[3] for k in state if k.startswith("model.transformer_encoder.layers.")})
    ff = state["model.transformer_encoder.layers.0.linear1.weight"].shape[0]
    model = SPT(M, d_model=d_model, heads=8, layers=layers, ff=ff, dropout=0.1, encoder_depth=2)
    mapped = {}
    for k, v in state.items():
        k = k[len("model."):]
        if k.startswith("conv_encoder.conv"):
            idx = 2 * (int(k[len("conv_encoder.conv")]) - 1)
            k, v = f"encoder.{idx}.{k.rsplit('.', 1)[1]}", (v.flatten(1) if v.dim() > 1 else v)
        elif k.startswith("transformer_encoder."):
            k = k[len("transformer_encoder."):]
        mapped[k] = v
    missing, unexpected = model.load_state_dict(mapped, strict=False)
    if missing or unexpected:
        raise SPTError(f"{path}: checkpoint does not match the SPT layout (missing {missing}, unexpected {unexpected})")
    return model.eval()


def load_weights(model, ckpt: dict, source: str) -> None:
    """Load a checkpoint's weights into ``model``, which may be built for another map size: fixed
    positional encodings are rebuilt for the model's size; anything else that does not fit is an error."""
    if ckpt.get("model_name") != type(model).__name__.lower():
        raise SPTError(f"{source} holds a {ckpt.get('model_name')} model, not a {type(model).__name__}")
    theirs = ckpt.get("model_kwargs", {}).get("output_scale", "steps")
    if theirs != getattr(model, "output_scale", theirs):
        raise SPTError(f"{source} outputs distances as {theirs!r}, this model as {model.output_scale!r}: "
                       "its decoder would mean something else here")
    state, own, learned = ckpt["state_dict"], model.state_dict(), dict(model.named_parameters())
    fixed = {k for k, v in state.items() if k.endswith("pos_encoder.pe") and k in own and own[k].shape != v.shape
             and k not in learned}
    state = {k: v for k, v in state.items() if k not in fixed}
    try:
        missing, unexpected = model.load_state_dict(state, strict=False)
    except RuntimeError as e:
        raise SPTError(f"{source} does not fit this model: {str(e).splitlines()[0]}") from None
    if unexpected or set(missing) - fixed:
        raise SPTError(f"{source} does not fit this model ({len(set(missing) - fixed)} missing, "
                       f"{len(unexpected)} unexpected tensors)")


def load_run_model(folder, device=None, map_size: int | None = None):
    """The best checkpoint of a stored run, rebuilt from the config saved inside it; with ``map_size``,
    rebuilt for that map size (zero-shot transfer; the weights must not depend on the size)."""
    path = Path(folder) / "best.pt"
    if not path.is_file():
        raise SPTError(f"run {folder} has no best.pt checkpoint")
    ckpt = load_torch(path)
    try:
        check_map_size(map_size or ckpt["map_size"])
        model = build_model(ckpt["model_name"], map_size or ckpt["map_size"], **ckpt["model_kwargs"])
    except SPTError as e:
        raise SPTError(f"{path}: not an spt run checkpoint ({e})") from None
    except Exception as e:  # a foreign file's fields: keys missing, arguments our models do not take
        raise SPTError(f"{path}: not an spt run checkpoint ({type(e).__name__}: {str(e)[:80]})") from None
    if not isinstance(ckpt.get("state_dict"), dict):
        raise SPTError(f"{path}: not an spt run checkpoint (no state_dict)")
    load_weights(model, ckpt, f"run {Path(folder).name}")
    return model.to(device or "cpu").eval()
