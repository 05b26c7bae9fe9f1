"""Diagnostics of a planner at initialisation: does its output depend on the map at all?

``state_washout`` builds GPPN at PyTorch's initialisation (or with a forget-gate bias) on a few maps and
measures the spread of its output over maps and cells and the gradient that reaches its first convolution.
With the forget gate near 1/2, K steps wash the map out of the LSTM's state; on a torus (no border to tell
cells apart) the output is then the same everywhere and almost no gradient reaches the input.
"""
from __future__ import annotations

import numpy as np
import torch

from spt.data.datasets import generate
from spt.models.inference import model_inputs
from spt.training.loop import output_spread
from spt.training.objectives import loss_fn
from spt.models.gppn import GPPN
from spt.store import cached_json, eval_folder


def state_washout(task: str = "manip", map_size: int = 18, forget_bias: float = 0.0, hidden: int = 16,
                  maps: int = 8, seed: int = 0) -> dict:
    """Output spread and the input convolution's gradient norm of a freshly initialised GPPN (K = 2M)."""
    data = generate(task, map_size, maps, seed, progress=False)
    torch.manual_seed(seed)
    net = GPPN(map_size, hidden=hidden, wrap=data.wrap, forget_bias=forget_bias)
    out = net(model_inputs(data.obstacles, data.goals))
    loss_fn("ce_action", out, torch.from_numpy(data.labels), data.wrap).backward()
    return dict(task=task, map_size=map_size, iterations=net.iterations, forget_bias=forget_bias,
                spread=output_spread(out.detach().numpy()), input_gradient=float(net.hid.weight.grad.norm()))


def washout_table(forget_biases=(0.0, 1.0, 3.0), force: bool = False) -> list[dict]:
    """``state_washout`` on the torus (manipulation M=18) and on navigation M=15, for each forget-gate bias; kept in
    the evaluation store (``gppn-washout.json``, with the code version), so a chapter reads it instead of training."""
    def compute():
        return dict(forget_biases=list(forget_biases),
                    rows=[state_washout(task, M, fb) for task, M in (("manip", 18), ("nav", 15)) for fb in forget_biases])
    return cached_json(eval_folder() / "gppn-washout.json", compute,
                       lambda rec: rec.get("forget_biases") == list(forget_biases), force=force)["rows"]


def sci(x: float) -> str:
    """A small number as the book writes it: 3·10⁻⁸."""
    if x == 0 or not np.isfinite(x):
        return str(x)
    e = int(np.floor(np.log10(abs(x))))
    sup = str(e).translate(str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹"))
    return f"{x / 10 ** e:.0f}·10{sup}"
