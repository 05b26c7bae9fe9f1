"""The training benchmark for reading: the stored benchmark's levers, fractions of the matmul peak and the
configuration it measured, as the lab notebook's throughput section shows them."""
from __future__ import annotations

import pandas as pd
from spt.config import field_defaults
from spt.bench import PROFILE_FIELDS
from spt.store import load_bench


LEVER_LABELS = {"math_attention": "the unfused (math) attention kernel", "bf16_autocast": "bfloat16 autocast",
                "torch_compile": "`torch.compile`", "heads_4": "4 heads of dimension 16", "heads_2": "2 heads of dimension 32",
                "heads_1": "1 head of dimension 64", "heads_1_layers": "1 head with the slopes over the layers",
                "no_attn_bias": "no attention bias",
                "batch_64": "a batch of 64 maps", "heads_2_batch_64": "2 heads and a batch of 64 maps",
                "heads_2_ff_512": "2 heads and a feed-forward of 512"}


# these change the model or its training: faster is not enough, it must learn as well per map
MODEL_LEVERS = ("heads_4", "heads_2", "heads_1", "heads_1_layers", "no_attn_bias", "batch_64", "heads_2_batch_64",
                "heads_2_ff_512")


def lever_fraction_md(bench: dict | None, lever: str, fields: dict | None = None) -> str:
    """A model lever's stored ``fraction_of_peak`` as a phrase: "0.48 (the median of 3 turns)". A benchmark of a
    profile that already has the lever's ``fields`` measured it as the profile's configuration, and says so."""
    v = ((bench or {}).get("levers") or {}).get(lever) or {}
    measured = (bench or {}).get("profile_config") or {}
    if not v and fields and measured and all(measured.get(k) == x for k, x in fields.items()):
        repeats = len(bench.get("fraction_of_peak_repeats") or [])
        return (f"{bench['fraction_of_peak']:.2f} (as the profile's configuration"
                + (f", the median of {repeats} paired measurements)" if repeats > 1 else ")"))
    if "fraction_of_peak" not in v:
        return "a fraction not measured yet (`spt bench train --save`)"
    return f"{v['fraction_of_peak']:.2f}" + (f" (the median of {v['repeats']} turns)" if v.get("repeats", 1) > 1 else "")


def bench_config_md(bench: dict | None, cfg) -> str:
    """The configuration the stored training benchmark measured, and whether it is still the profile's ``cfg``."""
    measured = (bench or {}).get("profile_config")
    if not measured:
        return "the cpu profile's configuration (not measured yet)"
    text = "the configuration " + ", ".join(f"`{k}={v}`" for k, v in measured.items())
    # a field an older benchmark did not record had the value every run had before the field existed
    changed = {k: getattr(cfg, k) for k in PROFILE_FIELDS
               if measured.get(k, field_defaults().get(k)) != getattr(cfg, k)}
    if changed:
        text += (" — measured before the profile changed to " + ", ".join(f"`{k}={v}`" for k, v in changed.items())
                 + "; `spt bench train --save` measures the profile as it is")
    return text


def throughput_single_thread(bench: dict | None) -> str:
    """The stored training benchmark's one-thread measurement as a sentence (empty when it has none)."""
    one = (bench or {}).get("single_thread")
    if not one:
        return ""
    return (f"On one thread, as the matched-compute sweeps train, it runs at {one['maps_per_s']:.1f} maps/s, "
            f"{one['fraction_of_peak']:.2f} of the one-thread matmul peak ({one['matmul_gflops']:.0f} GFLOP/s).")


def fraction_spread_md(bench: dict | None) -> str:
    """How repeatable the stored ``fraction_of_peak`` is: its paired measurements' count and range (empty for a
    benchmark that measured it once)."""
    repeats = (bench or {}).get("fraction_of_peak_repeats") or []
    if len(repeats) < 2:
        return ""
    return (f" (the median of {len(repeats)} measurements, each the training rate between two peak measurements; "
            f"they ranged from {min(repeats):.2f} to {max(repeats):.2f})")


def bf16_md(bench: dict | None) -> str:
    """What the benchmark measured of bfloat16: its matmul peak against fp32's, and autocast's training speed."""
    bench = bench or {}
    peak, bf16 = bench.get("matmul_gflops"), bench.get("bf16_matmul_gflops")
    auto = ((bench.get("levers") or {}).get("bf16_autocast") or {}).get("speedup")
    if not peak or not bf16:
        return "not measured yet"
    text = f"the benchmark's machine multiplies bf16 matrices at {bf16:.0f} GFLOP/s against {peak:.0f} fp32"
    text += (" (slower: PyTorch finds no fast bf16 matrix unit on this CPU)" if bf16 < peak else
             " (faster, but the casts around every small product cost more than they save)")
    return text + (f"; autocast trained at {auto:.2f}× the maps/s" if auto else "")


def throughput_levers_md(bench: dict | None) -> str:
    """The benchmark's throughput levers (each against a baseline measured just before it) as a sentence."""
    levers = (bench or {}).get("levers") or {}
    parts = [f"{LEVER_LABELS.get(k, k)} {v['speedup']:.2f}×" + (f" (after {v['compile_seconds']:.0f} s of compiling)"
                                                              if "compile_seconds" in v else "")
             + (f" ({v['fraction_of_peak']:.2f} of the peak)" if "fraction_of_peak" in v else "")
             for k, v in levers.items() if "speedup" in v]
    if not parts:
        return ""
    faster = [LEVER_LABELS.get(k, k) for k, v in levers.items() if v.get("speedup", 0) > 1.05 and k not in MODEL_LEVERS]
    model = [LEVER_LABELS.get(k, k) for k, v in levers.items() if v.get("speedup", 0) > 1.05 and k in MODEL_LEVERS]
    turns = max((v.get("repeats", 1) for v in levers.values()), default=1)
    return ("Levers the benchmark measures against the plain configuration (maps/s relative to a baseline measured "
            "just before each" + (f"; the model levers the median of {turns} turns with it" if turns > 1 else "") + "): " + "; ".join(parts) + ". "
            + (f"Faster by more than 5 %: {', '.join(faster)} — a candidate for the recipe." if faster else
               "No lever that keeps the model is faster, so none is the recipe.")
            + (f" Faster, but a different model: {', '.join(model)} — a candidate only if it learns as well per "
               "map, which the heads, attention-bias and bias-shape lever sweeps measure." if model else ""))


def bench_frame(bench: dict) -> pd.DataFrame:
    """A stored benchmark for reading: one row per measured figure (nested results flattened as
    ``levers / heads_1 / speedup``), numbers at two decimals, the machine and code last."""
    rows = []

    def walk(prefix, value):
        if isinstance(value, dict):
            for k, v in value.items():
                walk(f"{prefix} / {k}" if prefix else k, v)
        else:
            shown = f"{value:.2f}" if isinstance(value, float) else str(value)
            rows.append(dict(figure=prefix, value=shown))
    walk("", bench)
    return pd.DataFrame(rows)



def width_speedup(model: str, variant: dict, task: str = "nav", map_size: int = 15, planners=None) -> float:
    """How many times more maps per second ``model`` trains at ``variant`` (e.g. ``{"q_channels": 10}``) than at its
    authors' widths, in the stored planner benchmark (``spt bench planners --save``); NaN where not measured."""
    rows = (planners or load_bench("planners") or {}).get("rows") or ()

    def rate(v):
        match = [r for r in rows if (r["model"], r["task"], r["map_size"]) == (model, task, map_size)
                 and r.get("variant", {}) == v]
        return match[0]["train_maps_per_s"] if match else float("nan")
    return rate(variant) / rate({})


PEAK_GOAL = 0.4  # the baselines' fraction of the peak the baselines issue asks for
BASELINE_LEVER_LABELS = {"torch_compile": "`torch.compile` of the model",
                         "vin_shifted_compiled": "the value update as F² shifted multiply-adds, compiled"}


def baseline_levers_md(bench: dict | None) -> str:
    """The stored baseline-lever benchmark (``load_bench("baselines")``, from ``spt bench baselines --save``) as a
    sentence: per planner, each lever's speed-up, compile time and fraction of the peak against the plain step's."""
    rows = (bench or {}).get("rows")
    if not rows:
        return "The baselines' levers are not measured yet (`spt bench baselines --save`)."
    by_planner = {}
    for r in rows:
        label = r["model"].upper() + (f" with {r['variant']['q_channels']} Q-maps" if r["model"] == "vin" else
                                      f" with {r['variant']['hidden']} hidden channels")
        if "error" in r:
            part = f"{BASELINE_LEVER_LABELS.get(r['lever'], r['lever'])} unavailable here ({r['error']})"
        else:
            part = (f"{BASELINE_LEVER_LABELS.get(r['lever'], r['lever'])} {r['speedup']:.2f}× "
                    f"(after {r['compile_seconds']:.0f} s of compiling; {r['plain_fraction_of_peak']:.2f} → "
                    f"{r['lever_fraction_of_peak']:.2f} of the peak)")
        by_planner.setdefault(label, []).append(part)
    first, best = rows[0], max((r.get("lever_fraction_of_peak", 0.0) for r in rows), default=0.0)
    return (f"Measured at the profile's widths (navigation M={first['map_size']}, batch {first['batch']}, one "
            "thread, each lever in turns with the plain step, FLOPs counted as each form performs them): "
            + "; ".join(f"{planner}: {', '.join(parts)}" for planner, parts in by_planner.items()) + ". "
            + (f"No lever brings either baseline to {PEAK_GOAL} of the peak at these widths (the best: {best:.2f})."
               if best < PEAK_GOAL else f"A lever reaches {best:.2f} of the peak."))


def authors_width_fractions_md(planners: dict | None) -> str:
    """The baselines' one-thread fractions of the peak at their authors' widths, from ``load_bench("planners")``:
    "VIN 0.42 and GPPN 0.40 at navigation M=15, 0.44 and 0.45 at M=30"."""
    rows = [r for r in (planners or {}).get("rows", []) if r["model"] in ("vin", "gppn") and not r["variant"]
            and "fraction_of_peak" in r]
    sizes = sorted({r["map_size"] for r in rows})
    if not sizes:
        return "not measured yet (`spt bench planners --save`)"
    parts = []
    for M in sizes:
        at = {r["model"]: r["fraction_of_peak"] for r in rows if r["map_size"] == M}
        pair = " and ".join(f"{name} {at[key]:.2f}" if M == sizes[0] else f"{at[key]:.2f}"
                            for key, name in (("vin", "VIN"), ("gppn", "GPPN")) if key in at)
        parts.append(f"{pair} at {'navigation ' if M == sizes[0] else ''}M={M}")
    return ", ".join(parts)
