"""Levers on the baselines' speed that did not become their implementation (``spt bench baselines``).

At the widths the cpu profile trains (VIN with 10 Q-maps, GPPN with 64 hidden channels, navigation M=15, batch 32,
one thread, as the protocol's runs train) each lever is timed in turn with the plain training step (forward,
cross-entropy, backward, RMSprop), so both see each phase of a busy machine: the median of the per-turn speed-ups.
The levers: ``torch.compile`` of the whole model (its compile time apart), and, for VIN, the value update written
as F² shifted multiply-adds with the reward's part convolved once (``vin_shifted``: the form a compiler fuses into
one loop over the cells per iteration), compiled. Each lever's outputs are checked against the plain model's first.
"""
from __future__ import annotations

import os
import tempfile
import time

import numpy as np
import torch
import torch.nn.functional as F

from spt.machine import one_thread_gflops
from spt.models import build_model
from spt.models.vin import pad

LEVER_POINTS = (("vin", {"q_channels": 10}), ("gppn", {"hidden": 64, "iterations": 20, "kernel": 5,
                                                         "forget_bias": 1.0}))
MAP_SIZE, BATCH = 15, 32


def vin_shifted(model):
    """VIN's forward (``forward_reference``'s function) with the reward's Q-part convolved once and each iteration's
    value part as F² shifted multiply-adds of the padded value map: about half the FLOPs, all elementwise."""
    k, M = model.kernel, model.map_size

    def forward(x):
        r = model.r(model.h(pad(x, 3, model.wrap)))
        from_reward = F.conv2d(pad(r, k, model.wrap), model.q.weight)
        v = from_reward.max(1, keepdim=True).values
        for _ in range(model.iterations - 1):
            vp, q = pad(v, k, model.wrap), from_reward
            for i in range(k):
                for j in range(k):
                    q = q + model.w[:, 0, i, j].view(1, -1, 1, 1) * vp[:, :, i:i + M, j:j + M]
            v = q.max(1, keepdim=True).values
        weight = torch.cat([model.q.weight, model.w], dim=1)
        return model.policy(F.conv2d(pad(torch.cat([r, v], 1), k, model.wrap), weight))
    return forward


def vin_shifted_flops(model) -> float:
    """Forward FLOPs ``vin_shifted`` performs per map (multiply-adds 2 each, as ``VIN.flops_per_map`` counts)."""
    L, Q, k, hid = model.map_size ** 2, model.w.shape[0], model.kernel, model.h.out_channels
    start = 2.0 * L * (2 * 9 * hid + hid + k * k * Q)
    return start + (model.iterations - 1) * 2.0 * L * k * k * Q + 2.0 * L * (2 * k * k * Q + Q * 4)


def _step_seconds(forward, params, x, y, steps: int) -> float:
    """Median CPU-seconds of one training step of ``forward`` (one warm-up step first)."""
    opt = torch.optim.RMSprop(params, lr=1e-3, eps=1e-6)
    times = []
    for i in range(steps + 1):
        t = time.thread_time()
        loss = F.cross_entropy(forward(x), y)
        opt.zero_grad()
        loss.backward()
        opt.step()
        if i:
            times.append(time.thread_time() - t)
    return float(np.median(times))


def _levers(name: str, model) -> dict:
    """lever -> (forward, forward FLOPs per map) for planner ``name``."""
    levers = {"torch_compile": (torch.compile(model), model.flops_per_map())}
    if name == "vin":
        levers["vin_shifted_compiled"] = (torch.compile(vin_shifted(model)), vin_shifted_flops(model))
    return levers


def bench_baseline_levers(quick: bool = False) -> list[dict]:
    """One row per planner and lever: plain and lever maps/s, the median speed-up over turns, compile seconds,
    each form's fraction of the one-thread matmul peak (FLOPs it performs), and the largest output difference."""
    steps, turns = (1, 1) if quick else (5, 3)
    before, cache = torch.get_num_threads(), os.environ.get("TORCHINDUCTOR_CACHE_DIR")
    torch.set_num_threads(1)
    rows = []
    scratch = tempfile.TemporaryDirectory()  # an empty compile cache: the compile time a fresh machine pays
    os.environ["TORCHINDUCTOR_CACHE_DIR"] = scratch.name
    try:
        for name, width in LEVER_POINTS:
            torch.manual_seed(0)
            model = build_model(name, MAP_SIZE, wrap=False, **width)
            for p in model.parameters():  # weights away from zero, so that every path of the output is checked
                torch.nn.init.normal_(p, std=0.1)
            x = (torch.rand(BATCH, 2, MAP_SIZE, MAP_SIZE) > 0.8).float()
            y = torch.randint(0, 4, (BATCH, MAP_SIZE, MAP_SIZE))
            for lever, (forward, flops) in _levers(name, model).items():
                row = dict(model=name, variant=width, lever=lever, map_size=MAP_SIZE, batch=BATCH)
                try:
                    t = time.perf_counter()
                    with torch.no_grad():
                        row["max_output_difference"] = float((forward(x) - model(x)).abs().max())
                    _step_seconds(forward, model.parameters(), x, y, 1)
                    row["compile_seconds"] = time.perf_counter() - t
                except Exception as e:  # no C++ compiler, an op the compiler cannot take: unavailable here
                    rows.append(dict(row, error=f"{type(e).__name__}: {str(e).splitlines()[0][:120]}"))
                    continue
                plain, fast, peaks = [], [], []
                for _ in range(turns):
                    first = one_thread_gflops()
                    plain.append(_step_seconds(model, model.parameters(), x, y, steps))
                    fast.append(_step_seconds(forward, model.parameters(), x, y, steps))
                    peaks.append((first + one_thread_gflops()) / 2)
                peak = float(np.median(peaks))
                rows.append(dict(row, plain_maps_per_s=BATCH / float(np.median(plain)),
                                 lever_maps_per_s=BATCH / float(np.median(fast)),
                                 speedup=float(np.median([p / f for p, f in zip(plain, fast)])),
                                 one_thread_matmul_gflops=peak,
                                 plain_fraction_of_peak=3 * model.flops_per_map() * BATCH / np.median(plain) / 1e9 / peak,
                                 lever_fraction_of_peak=3 * flops * BATCH / np.median(fast) / 1e9 / peak))
    finally:
        torch.set_num_threads(before)
        if cache is None:
            del os.environ["TORCHINDUCTOR_CACHE_DIR"]
        else:
            os.environ["TORCHINDUCTOR_CACHE_DIR"] = cache
        scratch.cleanup()
    return rows


def format_baseline_levers(rows: list[dict]) -> str:
    lines = [f"{'planner':<22}{'lever':<22}{'plain maps/s':>13}{'lever maps/s':>13}{'speed-up':>9}"
             f"{'compile s':>10}{'of peak':>14}"]
    for r in rows:
        label = r["model"] + "".join(f" {k}={v}" for k, v in r["variant"].items() if k in ("q_channels", "hidden"))
        if "error" in r:
            lines.append(f"{label:<22}{r['lever']:<22}unavailable: {r['error']}")
            continue
        lines.append(f"{label:<22}{r['lever']:<22}{r['plain_maps_per_s']:>13.1f}{r['lever_maps_per_s']:>13.1f}"
                     f"{r['speedup']:>8.2f}x{r['compile_seconds']:>10.0f}"
                     f"{r['plain_fraction_of_peak']:>7.2f}->{r['lever_fraction_of_peak']:.2f}")
    return "\n".join(lines)
