"""The training benchmark's fraction of peak: paired measurements, their median, and what it stores."""

import torch

from spt.bench import paired_fraction, training_flops_per_map


def test_the_fraction_of_peak_is_the_median_of_its_paired_measurements(monkeypatch):
    import spt.bench as bench
    from spt.recipes import make_config
    from spt.training.loop import make_optimizer
    from spt.models import build_model, model_kwargs
    cfg = make_config("nav", 15, "smoke").replace(map_size=5, batch_size=2)
    model = build_model("spt", 5, **model_kwargs(cfg))
    peaks = iter([100.0, 100.0, 50.0, 50.0, 200.0, 200.0])  # the machine's peak moves between measurements
    monkeypatch.setattr(bench, "matmul_gflops", lambda *a, **k: next(peaks))
    rates = iter([10.0, 10.0, 10.0])
    monkeypatch.setattr(bench, "train_throughput", lambda *a, **k: next(rates))
    flops = training_flops_per_map(cfg)
    out = paired_fraction(model, cfg, make_optimizer(cfg, model), flops, steps=1, repeats=3)
    each = [10.0 * flops / 1e9 / p for p in (100.0, 50.0, 200.0)]
    assert out["fractions"] == each  # each rate over the peak measured around it, not over one global peak
    assert out["fraction_of_peak"] == sorted(each)[1] and out["matmul_gflops"] == 100.0


def test_a_real_paired_measurement_runs_and_stays_inside_its_range():
    from spt.recipes import make_config
    from spt.training.loop import make_optimizer
    from spt.models import build_model, model_kwargs
    cfg = make_config("nav", 15, "smoke").replace(map_size=5, batch_size=2)
    torch.manual_seed(0)
    model = build_model("spt", 5, **model_kwargs(cfg))
    out = paired_fraction(model, cfg, make_optimizer(cfg, model), training_flops_per_map(cfg), steps=1, repeats=2)
    assert len(out["fractions"]) == 2 and min(out["fractions"]) <= out["fraction_of_peak"] <= max(out["fractions"])
    assert out["maps_per_s"] > 0


def test_a_lever_is_timed_in_turns_with_its_baseline_and_its_speedup_is_the_median_ratio():
    from spt.bench import lever_turns
    bases = iter([100.0, 50.0, 100.0])  # the machine halves its speed during the second turn
    levers = iter([dict(maps_per_s=150.0, fraction_of_peak=0.6), dict(maps_per_s=75.0, fraction_of_peak=0.5),
                   dict(maps_per_s=120.0, fraction_of_peak=0.55)])
    out = lever_turns(lambda: next(bases), lambda: next(levers), 3)
    assert out["speedup"] == 1.5  # per-turn ratios 1.5, 1.5, 1.2: a slow phase seen by both does not count
    assert out["maps_per_s"] == 120.0 and out["baseline_maps_per_s"] == 100.0 and out["fraction_of_peak"] == 0.55
    assert out["repeats"] == 3


def test_vin_written_as_shifted_multiply_adds_computes_vin_and_its_gradients_on_both_borders():
    from spt.bench_baselines import vin_shifted, vin_shifted_flops
    from spt.models import build_model
    for wrap in (False, True):
        torch.manual_seed(0)
        net = build_model("vin", 7, q_channels=4, hidden=8, wrap=wrap).double()
        for p in net.parameters():
            torch.nn.init.normal_(p, std=0.3)  # the value weights start at zero: move them, or half is untested
        x = (torch.rand(3, 2, 7, 7) > 0.7).double()
        fast, slow = vin_shifted(net)(x), net.forward_reference(x)
        assert torch.allclose(fast, slow, atol=1e-10)
        g_fast = torch.autograd.grad(fast.square().sum(), net.w)[0]
        g_slow = torch.autograd.grad(slow.square().sum(), net.w)[0]
        assert torch.allclose(g_fast, g_slow, atol=1e-8) and g_slow.abs().max() > 0
    assert vin_shifted_flops(net) < net.flops_per_map()  # the reward's part once: fewer FLOPs, counted as performed
