"""Benchmarks that print figures: data generation against a plain per-map implementation, and
training throughput of our SPT against a stock-PyTorch mirror of the reproduction's model."""
from __future__ import annotations

import time

import numpy as np
import torch

from spt.bench_baselines import bench_baseline_levers, format_baseline_levers
from spt.data.throughput import bench_data
from spt.machine import matmul_gflops, one_thread_gflops  # noqa: F401  (re-exported: spt.bench's figures)

from spt.data.datasets import task_wraps

from spt.paper import SETTINGS  # noqa: E402  (the five settings, written once)
from torch.profiler import ProfilerActivity, profile
from spt.recipes import make_config
from spt.models import ReproSPT, SPT, build_model, model_kwargs
from spt.training.objectives import make_optimizer
from torch.nn.attention import SDPBackend, sdpa_kernel


def spt_flops_per_map(M: int, d=64, layers=5, ff=512) -> float:
    """Forward FLOPs of one map (multiply-adds count 2)."""
    L = M * M
    per_layer = L * (4 * d * d + 2 * d * ff) + 2 * L * L * d
    return 2.0 * (L * (2 * d + d * d) + layers * per_layer + L * d)


def train_throughput(model, M: int, batch: int, steps: int, warmup: int = 2, optimizer=None,
                     bf16: bool = False) -> float:
    """Training samples/second (forward, MSE against random targets, backward, optimizer step) on random inputs.

    Works for either output (distances or four action scores): the targets take the output's shape."""
    return batch / float(np.median(_train_step_times(model, M, batch, steps, warmup, optimizer, bf16)))


def _train_step_times(model, M, batch, steps, warmup=2, optimizer=None, bf16=False):
    torch.manual_seed(0)
    opt = optimizer or torch.optim.SGD(model.parameters(), lr=1e-3)
    x = (torch.rand(batch, 2, M, M) > 0.8).float()
    y = None
    model.train()
    times = []
    for i in range(steps + warmup):
        t = time.perf_counter()
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
            out = model(x)
        out = out.float()
        if y is None:
            y = torch.rand(out.shape) * M
        loss = ((out - y) ** 2).mean()
        opt.zero_grad()
        loss.backward()
        opt.step()
        if i >= warmup:  # warm-up steps excluded
            times.append(time.perf_counter() - t)
    return times


# Where a training step's time goes, by the operator's name (self time, torch.profiler).
STEP_PARTS = {"attention": ("attention", "flash", "sdpa", "softmax"),
              "matmul": ("addmm", "::mm", "bmm", "matmul", "linear")}


def step_breakdown(model, M: int, batch: int, optimizer, bf16: bool = False) -> dict:
    """Share of one training step's CPU time in attention, the other matrix products and the rest."""
    _train_step_times(model, M, batch, 1, 1, optimizer, bf16)
    with profile(activities=[ProfilerActivity.CPU]) as prof:
        _train_step_times(model, M, batch, 2, 0, optimizer, bf16)
    parts = dict.fromkeys([*STEP_PARTS, "rest"], 0.0)
    for ev in prof.key_averages():
        name = ev.key.lower()
        part = next((k for k, keys in STEP_PARTS.items() if any(w in name for w in keys)), "rest")
        parts[part] += ev.self_cpu_time_total
    total = sum(parts.values()) or 1.0
    return {k: v / total for k, v in parts.items()}


# The fields of the cpu profile's configuration a stored training benchmark records.
PROFILE_FIELDS = ("map_size", "d_model", "heads", "layers", "ff", "attn_bias", "norm", "pos_encoding", "batch_size",
                  "optimizer", "precision", "output_scale")


def profile_config():
    """The configuration the cpu profile trains SPT with at navigation M=15, its model and its optimizer."""
    cfg = make_config("nav", 15, "cpu")
    model = build_model("spt", 15, **model_kwargs(cfg))
    return cfg, model, make_optimizer(cfg, model)


def paired_fraction(model, cfg, opt, flops_per_map: float, steps: int, repeats: int) -> dict:
    """The configuration's training GFLOP/s over the fp32 matmul peak, ``repeats`` times, each rate measured between
    two peak measurements so that both halves of a ratio see the machine at the same moment (on a shared machine
    either moves by a third within minutes). The figure is the median ratio; the spread is stored beside it."""
    bf16 = cfg.precision == "bf16"
    rates, peaks, fractions = [], [], []
    for _ in range(repeats):
        before = matmul_gflops()
        rate = train_throughput(model, cfg.map_size, cfg.batch_size, steps, optimizer=opt, bf16=bf16)
        peak = (before + matmul_gflops()) / 2
        rates.append(rate)
        peaks.append(peak)
        fractions.append(rate * flops_per_map / 1e9 / peak)
    return dict(maps_per_s=float(np.median(rates)), matmul_gflops=float(np.median(peaks)),
                fraction_of_peak=float(np.median(fractions)), fractions=fractions,
                gflops=float(np.median(rates)) * flops_per_map / 1e9)


def training_flops_per_map(cfg) -> float:
    """Training FLOPs of one map under ``cfg`` (about three forward passes)."""
    return 3 * spt_flops_per_map(cfg.map_size, cfg.d_model, cfg.layers, cfg.ff)


def bench_train(quick: bool = False, M: int = 15, batch: int = 20) -> dict:
    """Training throughput of our SPT against the reference, and of the cpu profile's configuration
    against the machine's measured fp32 matmul peak (``fraction_of_peak``: the median of paired measurements)."""
    steps = 5 if quick else 20
    ref = train_throughput(ReproSPT(M, dropout=0.1), M, batch, steps)
    ours = train_throughput(SPT(M, dropout=0.1), M, batch, steps)
    ours_nodrop = train_throughput(SPT(M, dropout=0.0), M, batch, steps)
    ref_nodrop = train_throughput(ReproSPT(M, dropout=0.0), M, batch, steps)
    flops = 3 * spt_flops_per_map(M)  # training ~ 3x forward
    cfg, model, opt = profile_config()
    prof_flops = training_flops_per_map(cfg)
    bf16 = cfg.precision == "bf16"
    prof = paired_fraction(model, cfg, opt, prof_flops, steps, 2 if quick else 7)
    breakdown = step_breakdown(model, cfg.map_size, cfg.batch_size, opt, bf16)
    peak_bf16 = matmul_gflops(dtype=torch.bfloat16)
    single = single_thread_fraction(model, cfg, opt, prof_flops, steps, 1 if quick else 3)
    levers = throughput_levers(cfg, steps) if not quick else {}
    return dict(map_size=M, batch=batch, threads=torch.get_num_threads(), matmul_gflops=prof["matmul_gflops"],
                reference_maps_per_s=ref, spt_maps_per_s=ours, ratio=ours / ref,
                reference_nodropout_maps_per_s=ref_nodrop, spt_nodropout_maps_per_s=ours_nodrop,
                ratio_nodropout_vs_reference=ours_nodrop / ref,
                ratio_nodropout_vs_reference_nodropout=ours_nodrop / ref_nodrop,
                spt_gflops=ours * flops / 1e9, spt_nodropout_gflops=ours_nodrop * flops / 1e9,
                reference_gflops=ref * flops / 1e9,
                profile_config={k: getattr(cfg, k) for k in PROFILE_FIELDS},
                bf16_matmul_gflops=peak_bf16,
                profile_maps_per_s=prof["maps_per_s"], profile_gflops=prof["gflops"],
                fraction_of_peak=prof["fraction_of_peak"], fraction_of_peak_repeats=prof["fractions"],
                step_breakdown=breakdown, single_thread=single, levers=levers)


def throughput_levers(cfg, steps: int, lever_repeats: int = 3) -> dict:
    """maps/s of the cpu profile's configuration under levers that did not become the recipe, each against a
    fresh baseline measured just before it: the math (unfused) attention kernel, ``torch.compile`` (first-call
    compile time reported apart), bfloat16 autocast, fewer heads of a larger dimension (the same FLOPs in
    fewer, larger attention matrix products; what it costs in accuracy is ``sweeps/archive/detour_heads.yaml``'s), and
    the profile without its attention bias (what the bias costs), and twice the batch (larger products; fewer
    optimiser steps per map, so it too must learn as well per map). The levers that change the model are measured
    ``lever_repeats`` times, in turn with the baseline: their speed-up is the median ratio, and they record their own
    ``fraction_of_peak``."""


    def fresh():
        model = build_model("spt", cfg.map_size, **model_kwargs(cfg))
        return model, make_optimizer(cfg, model)

    def rate(model, opt, bf16=False, batch_size=None):
        return train_throughput(model, cfg.map_size, batch_size or cfg.batch_size, steps, optimizer=opt, bf16=bf16)
    out = {}
    model, opt = fresh()
    base = rate(model, opt)
    with sdpa_kernel(SDPBackend.MATH):
        out["math_attention"] = dict(baseline_maps_per_s=base, maps_per_s=rate(model, opt))
    base = rate(model, opt)
    out["bf16_autocast"] = dict(baseline_maps_per_s=base, maps_per_s=rate(model, opt, bf16=True))
    try:
        compiled = torch.compile(model)
        t = time.perf_counter()
        rate(compiled, opt)
        compile_s = time.perf_counter() - t
        base = rate(model, opt)
        out["torch_compile"] = dict(baseline_maps_per_s=base, maps_per_s=rate(compiled, opt), compile_seconds=compile_s)
    except Exception as e:  # no C++ compiler, unsupported op: the lever is unavailable here
        out["torch_compile"] = dict(error=f"{type(e).__name__}: {str(e).splitlines()[0][:120]}")
    for name, change in (("heads_4", dict(heads=4)), ("heads_2", dict(heads=2)), ("heads_1", dict(heads=1)),
                         ("heads_1_layers", dict(heads=1, attn_bias="alibi_l1_layers")),
                         ("no_attn_bias", dict(attn_bias="none")), ("batch_64", dict(batch_size=64)),
                         ("heads_2_batch_64", dict(heads=2, batch_size=64)),
                         ("heads_2_ff_512", dict(heads=2, ff=512))):
        if all(getattr(cfg, k) == v for k, v in change.items()):
            continue  # the profile already has it
        other = cfg.replace(**change)
        m = build_model("spt", cfg.map_size, **model_kwargs(other))
        m_opt, flops = make_optimizer(other, m), training_flops_per_map(other)
        out[name] = lever_turns(lambda: rate(model, opt),
                                lambda: paired_fraction(m, other, m_opt, flops, steps, 1), lever_repeats)
    for v in out.values():
        if "maps_per_s" in v and "speedup" not in v:
            v["speedup"] = v["maps_per_s"] / v["baseline_maps_per_s"]
    return out


def lever_turns(baseline, lever, repeats: int) -> dict:
    """A lever measured ``repeats`` times in turn with the baseline (``baseline()`` gives maps/s, ``lever()`` a
    ``paired_fraction``), so that both see each phase of the machine: medians of the rates, of the per-turn speed-ups
    and of the lever's fractions of the peak."""
    bases, paired = [], []
    for _ in range(repeats):
        bases.append(baseline())
        paired.append(lever())
    return dict(baseline_maps_per_s=float(np.median(bases)),
                maps_per_s=float(np.median([p["maps_per_s"] for p in paired])),
                speedup=float(np.median([p["maps_per_s"] / b for p, b in zip(paired, bases)])),
                fraction_of_peak=float(np.median([p["fraction_of_peak"] for p in paired])), repeats=repeats)


def single_thread_fraction(model, cfg, opt, flops_per_map: float, steps: int, repeats: int = 3) -> dict:
    """The same paired measurement on one thread (how the matched-compute sweeps train: one thread per run, two
    runs on two cores): maps/s, GFLOP/s, the one-thread fp32 matmul peak and their ratio."""
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        paired = paired_fraction(model, cfg, opt, flops_per_map, steps, repeats)
    finally:
        torch.set_num_threads(before)
    return dict(maps_per_s=paired["maps_per_s"], gflops=paired["gflops"], matmul_gflops=paired["matmul_gflops"],
                fraction_of_peak=paired["fraction_of_peak"])


# The variants the cpu profile chooses between (see recipes.PROFILE_PER_SETTING).
PLANNER_VARIANTS = [("spt", {}), ("vin", {}), ("vin", {"q_channels": 10}),
                    ("gppn", {}), ("gppn", {"hidden": 64})]


def inference_throughput(model, M: int, batch: int, reps: int) -> float:
    x = (torch.rand(batch, 2, M, M) > 0.8).float()
    model.eval()
    with torch.no_grad():
        model(x)
        t = time.perf_counter()
        for _ in range(reps):
            model(x)
    return reps * batch / (time.perf_counter() - t)


def bench_planners(quick: bool = False) -> list[dict]:
    """Training and inference maps/s of every planner variant on every setting (random inputs)."""
    rows = []
    for task, M in SETTINGS:
        for name, extra in PLANNER_VARIANTS:
            kwargs = dict(extra) if name == "spt" else dict(extra, wrap=task_wraps(task))
            if name == "spt":
                kwargs["dropout"] = 0.0
            model = build_model(name, M, **kwargs)
            cost = (M / 15) ** 2 * (2 * M / 30 if name != "spt" else M / 15)  # rough relative cost
            batch = max(2, min(32, int(32 / cost)))
            steps = 1 if quick else 2
            train = train_throughput(model, M, batch, steps, warmup=1)
            infer = inference_throughput(model, M, batch, steps)
            row = dict(task=task, map_size=M, model=name, variant=extra, batch=batch,
                       train_maps_per_s=train, infer_maps_per_s=infer)
            if name in ("vin", "gppn") and (task, M) in FRACTION_SETTINGS:
                row.update(one_thread_fraction(model, M, batch, 3 * model.flops_per_map(), 1 if quick else 2,
                                               1 if quick else 3))
            rows.append(row)
    return rows


FRACTION_SETTINGS = (("nav", 15), ("nav", 30))  # where `spt bench planners` measures the baselines' fraction of peak


def one_thread_fraction(model, M: int, batch: int, flops_per_map: float, steps: int, repeats: int) -> dict:
    """A planner's training GFLOP/s on one thread (how the protocol's runs train) over the one-thread fp32 matmul
    peak, each rate between two peak measurements; the median of ``repeats`` pairs, with their spread."""
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        rates, fractions, peaks = [], [], []
        for _ in range(repeats):
            first = one_thread_gflops()
            rate = train_throughput(model, M, batch, steps, warmup=1,
                                    optimizer=torch.optim.RMSprop(model.parameters(), lr=1e-3, eps=1e-6))
            peak = (first + one_thread_gflops()) / 2
            rates.append(rate)
            peaks.append(peak)
            fractions.append(rate * flops_per_map / 1e9 / peak)
    finally:
        torch.set_num_threads(before)
    rate = float(np.median(rates))
    return dict(one_thread_maps_per_s=rate, train_gflops=rate * flops_per_map / 1e9,
                one_thread_matmul_gflops=float(np.median(peaks)), fraction_of_peak=float(np.median(fractions)),
                fraction_of_peak_repeats=fractions, training_flops_per_map=flops_per_map)


def run(what: str, quick: bool = False):
    return {"data": bench_data, "train": bench_train, "planners": bench_planners,
            "baselines": bench_baseline_levers}[what](quick)


def format_report(what: str, out) -> str:
    if what == "data":
        lines = [f"{'setting':<10}{'maps':>8}{'maps/s':>10}{'plain maps/s':>14}{'speed-up':>10}{'100k maps':>11}"]
        for r in out:
            lines.append(f"{r['task'] + str(r['map_size']):<10}{r['maps']:>8}{r['maps_per_s']:>10.0f}"
                         f"{r['plain_maps_per_s']:>14.1f}{r['speedup']:>9.0f}x{r['seconds_for_100k']:>10.1f}s")
        return "\n".join(lines)
    if what == "baselines":
        return format_baseline_levers(out)
    if what == "planners":
        lines = [f"{'setting':<9}{'planner':<16}{'batch':>6}{'train maps/s':>14}{'infer maps/s':>14}"
                 f"{'1-thread GFLOP/s':>18}{'of peak':>9}"]
        for r in out:
            label = r["model"] + "".join(f" {k}={v}" for k, v in r["variant"].items())
            frac = (f"{r['train_gflops']:>18.1f}{r['fraction_of_peak']:>9.2f}" if "fraction_of_peak" in r else "")
            lines.append(f"{r['task'] + str(r['map_size']):<9}{label:<16}{r['batch']:>6}"
                         f"{r['train_maps_per_s']:>14.2f}{r['infer_maps_per_s']:>14.2f}{frac}")
        return "\n".join(lines)
    o = out
    return "\n".join([
        f"training throughput, M={o['map_size']}, batch {o['batch']}, {o['threads']} threads "
        f"(fp32 matmul peak measured: {o['matmul_gflops']:.0f} GFLOP/s)",
        f"  reference (stock nn.TransformerEncoder, dropout 0.1): {o['reference_maps_per_s']:7.1f} maps/s "
        f"({o['reference_gflops']:.1f} GFLOP/s)",
        f"  spt (fused attention, dropout 0.1, no attention-weight dropout): {o['spt_maps_per_s']:7.1f} maps/s "
        f"({o['spt_gflops']:.1f} GFLOP/s)  ratio {o['ratio']:.1f}x",
        f"  spt, dropout 0 (the fast recipe): {o['spt_nodropout_maps_per_s']:7.1f} maps/s "
        f"({o['spt_nodropout_gflops']:.1f} GFLOP/s)  ratio {o['ratio_nodropout_vs_reference']:.1f}x vs reference",
        f"  reference, dropout 0: {o['reference_nodropout_maps_per_s']:7.1f} maps/s  "
        f"(spt dropout 0 is {o['ratio_nodropout_vs_reference_nodropout']:.2f}x this: most of the gain is dropout)",
        *profile_lines(o),
    ])


def profile_lines(o: dict) -> list[str]:
    """The cpu profile's configuration: throughput, fraction of peak, where a step's time goes."""
    if "fraction_of_peak" not in o:
        return []
    c = o["profile_config"]
    parts = ", ".join(f"{k} {v:.0%}" for k, v in o["step_breakdown"].items())
    return [f"  cpu profile (d {c['d_model']}, {c['heads']} heads, ff {c['ff']}, {c['norm']}-norm, batch "
            f"{c['batch_size']}, {c['optimizer']}, {c.get('precision', 'fp32')}): {o['profile_maps_per_s']:7.1f} maps/s "
            f"({o['profile_gflops']:.1f} GFLOP/s) = {o['fraction_of_peak']:.2f} of the fp32 matmul peak"
            f"{_spread(o.get('fraction_of_peak_repeats'))} (bf16 matmul peak: "
            f"{o.get('bf16_matmul_gflops', float('nan')):.0f} GFLOP/s)",
            f"    step time: {parts}",
            *([f"    one thread: {o['single_thread']['maps_per_s']:.1f} maps/s ({o['single_thread']['gflops']:.1f} "
               f"GFLOP/s) = {o['single_thread']['fraction_of_peak']:.2f} of the one-thread matmul peak "
               f"({o['single_thread']['matmul_gflops']:.0f} GFLOP/s)"] if "single_thread" in o else []),
            *[f"    lever {k}: {v['speedup']:.2f}x ({v['maps_per_s']:.1f} against {v['baseline_maps_per_s']:.1f} maps/s)"
              + (f", {v['fraction_of_peak']:.2f} of the peak" if "fraction_of_peak" in v else "")
              for k, v in (o.get("levers") or {}).items() if "speedup" in v]]


def _spread(fractions) -> str:
    """`` (median of n paired measurements, a to b)`` for a list of fractions; empty for none or one."""
    if not fractions or len(fractions) < 2:
        return ""
    return f" (median of {len(fractions)} paired measurements, {min(fractions):.2f} to {max(fractions):.2f})"
