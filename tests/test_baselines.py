import numpy as np
import pytest
import torch

from spt.data.datasets import generate
from spt.models.inference import model_inputs
from spt.evaluation.metrics import evaluate
from spt.models import build_model
from spt.models.gppn import GPPN
from spt.training.loop import loss_fn

SMALL = dict(hidden=16, q_channels=16, iterations=6, kernel=3)


@pytest.mark.parametrize("name", ["vin", "gppn"])
def test_shapes_and_authors_defaults(name):
    m = build_model(name, 15)
    assert m.iterations == 30 and m.kernel == (3 if name == "vin" else 11)
    assert build_model(name, 28).iterations == 56
    out = build_model(name, 9, **SMALL)(torch.zeros(3, 2, 9, 9))
    assert out.shape == (3, 4, 9, 9)


@pytest.mark.parametrize("name", ["vin", "gppn"])
def test_wraparound_reaches_across_the_border_only_on_the_torus(name):
    M = 9
    for wrap, expect in ((True, True), (False, False)):
        torch.manual_seed(0)
        m = build_model(name, M, **dict(SMALL, iterations=1 if name == "vin" else 2), wrap=wrap)
        x = torch.rand(1, 2, M, M, requires_grad=True)
        m(x)[0, :, 0, 0].sum().backward()
        # (0, M-1) is one step from (0, 0) on the torus and eight steps away on the plain map
        assert (x.grad[0, :, 0, M - 1].abs().sum() > 0).item() is expect


@pytest.mark.parametrize("name", ["vin", "gppn"])
def test_overfits_a_tiny_batch(name):
    torch.manual_seed(0)
    d = generate("nav", 7, 4, 0, progress=False)
    m = build_model(name, 7, **SMALL)
    x, y = model_inputs(d.obstacles, d.goals), torch.from_numpy(d.labels)
    opt = torch.optim.Adam(m.parameters(), lr=1e-2)
    first = None
    for _ in range(60):
        loss = loss_fn("ce_action", m(x), y)
        first = first if first is not None else float(loss.detach())
        opt.zero_grad()
        loss.backward()
        opt.step()
    assert float(loss.detach()) < 0.5 * first
    with torch.no_grad():
        acc = evaluate(m(x).numpy(), d.labels, d.goals, False)["action_accuracy"]
    assert acc > 90


def test_cross_entropy_targets_every_optimal_action():
    d = generate("nav", 7, 2, 1, progress=False)
    from spt.evaluation.metrics import optimal_actions
    opt = torch.from_numpy(optimal_actions(d.labels, False))
    perfect = torch.where(opt, 0.0, -1e4)  # uniform over optimal actions, nothing elsewhere
    loss = loss_fn("ce_action", perfect, torch.from_numpy(d.labels))
    counted = opt.any(1)
    entropy = torch.log(opt.sum(1).float())[counted].mean()
    assert float(loss) == pytest.approx(float(entropy), abs=1e-4)
    assert np.isfinite(float(loss))


@pytest.mark.parametrize("wrap", [False, True])
@pytest.mark.parametrize("kernel", [3, 5])
def test_fast_gppn_equals_the_authors_layer_by_layer_computation(wrap, kernel):
    torch.manual_seed(0)
    net = GPPN(9, hidden=12, kernel=kernel, forget_bias=1.0, wrap=wrap)
    x = torch.rand(3, 2, 9, 9).round()
    fast, slow = net(x), net.forward_reference(x)
    assert torch.allclose(fast, slow, atol=1e-5)
    params = list(net.parameters())
    g_fast = torch.autograd.grad((fast * torch.linspace(-1, 1, fast.numel()).view_as(fast)).sum(), params)
    g_slow = torch.autograd.grad((slow * torch.linspace(-1, 1, slow.numel()).view_as(slow)).sum(), params)
    for a, b in zip(g_fast, g_slow):
        assert torch.allclose(a, b, atol=1e-5, rtol=1e-4)


@pytest.mark.parametrize("wrap", [False, True])
@pytest.mark.parametrize("kernel", [3, 5])
def test_fast_vin_equals_the_gppn_codes_layer_by_layer_computation(wrap, kernel):
    from spt.models.vin import PRODUCT_FROM_Q, VIN
    torch.manual_seed(0)
    net = VIN(9, hidden=12, q_channels=PRODUCT_FROM_Q + 3, kernel=kernel, wrap=wrap)
    with torch.no_grad():
        net.w.normal_(std=0.1)  # the value's weights start at 0: make the iterations matter
    x = torch.rand(3, 2, 9, 9).round()
    fast, slow = net(x), net.forward_reference(x)
    close = lambda a, b: float((a - b).abs().max().detach()) <= 1e-5 * float(b.abs().max().detach())  # rounding, K steps on
    assert close(fast, slow)
    params = list(net.parameters())
    g_fast = torch.autograd.grad((fast * torch.linspace(-1, 1, fast.numel()).view_as(fast)).sum(), params)
    g_slow = torch.autograd.grad((slow * torch.linspace(-1, 1, slow.numel()).view_as(slow)).sum(), params)
    assert all(close(a, b) for a, b in zip(g_fast, g_slow))


def test_forget_bias_keeps_the_map_in_the_state_on_a_torus():
    """At PyTorch's initialisation K steps wash the map out of GPPN's state on a torus (no border to tell cells
    apart): the output is the same everywhere. The forget-gate bias keeps it."""
    from spt.data.datasets import generate
    from spt.models.inference import model_inputs
    from spt.training.loop import output_spread
    d = generate("manip", 18, 4, 0, progress=False)
    x = model_inputs(d.obstacles, d.goals)
    spreads = {}
    for fb in (0.0, 3.0):
        torch.manual_seed(0)
        spreads[fb] = output_spread(GPPN(18, hidden=16, forget_bias=fb, wrap=True)(x).detach().numpy())
    assert spreads[0.0] < 1e-6 < 1e-3 < spreads[3.0]


SIZE = {"nav": 6, "manip": 6, "maze": 7}  # small maps keep the test short; a maze needs odd rooms inside a border
OVERFIT = {  # small widths of each planner; every other choice is the planner's own
    "spt": (lambda M: dict(d_model=32, heads=2, layers=3, ff=64, dropout=0.0, pos_encoding="goal_2d", norm="pre",
                           attn_bias="alibi_l1", output_scale="goal_l1"), 3e-3, "mse_free"),
    "vin": (lambda M: dict(hidden=32, q_channels=32, iterations=3 * M, kernel=5), 1e-2, "ce_action"),
    "gppn": (lambda M: dict(hidden=16, forget_bias=1.0, iterations=2 * M, kernel=5), 2e-2, "ce_action"),
}


@pytest.mark.parametrize("task", ["nav", "manip", "maze"])
@pytest.mark.parametrize("name", ["spt", "vin", "gppn"])
def test_every_planner_overfits_64_maps_of_every_task(name, task):
    """Each planner can represent the shortest paths of 64 maps: >= 99 % action accuracy on them within 300
    full-batch steps (a planner that cannot, like GPPN on the torus at PyTorch's LSTM initialisation, fails here)."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        torch.manual_seed(0)
        M = SIZE[task]
        d = generate(task, M, 64, 0, progress=False)
        kwargs, lr, loss_kind = OVERFIT[name]
        m = build_model(name, M, wrap=d.wrap, **kwargs(M))
        x, y = model_inputs(d.obstacles, d.goals), torch.from_numpy(d.labels)
        opt = torch.optim.Adam(m.parameters(), lr=lr)
        acc = 0.0
        for step in range(1, 301):
            loss = loss_fn(loss_kind, m(x), y, d.wrap)
            opt.zero_grad()
            loss.backward()
            opt.step()
            if step % 25 == 0:
                with torch.no_grad():
                    acc = evaluate(m(x).numpy(), d.labels, d.goals, d.wrap)["action_accuracy"]
                if acc >= 99:
                    break
    finally:
        torch.set_num_threads(threads)
    assert acc >= 99, f"{name} on {task}: {acc:.2f} % after {step} steps"


def test_the_trainer_reports_a_constant_policy(tmp_data, capsys):
    """GPPN at PyTorch's initialisation on the torus, with many steps and a learning rate too small to escape,
    answers every map the same: the run's history says so and the trainer warns."""
    from spt.recipes import make_config
    from spt.store import RunStore
    from spt.training.train import train
    cfg = make_config("manip", 8, "smoke", "gppn", overrides=dict(
        num_train=32, num_val=8, num_test=8, hidden=8, iterations=60, kernel=3, lr=1e-9, epochs=1,
        evals_per_epoch=1, batch_size=16))
    rec = train(cfg, RunStore(tmp_data / "runs"), progress=False)
    assert rec["history"][-1].get("constant_output") is True
    assert "same output for every map" in capsys.readouterr().err
    assert rec["metrics"]["output_spread"] < 1e-6


def test_the_washout_check_is_stored_and_read_back_for_the_same_biases(tmp_data):
    from spt.store import eval_folder
    from spt.training.checks import washout_table
    kept = {r["task"]: r for r in washout_table((3.0,))}
    assert kept["manip"]["spread"] > 1e-3 and kept["manip"]["forget_bias"] == 3.0  # the bias keeps the map
    stored = eval_folder() / "gppn-washout.json"
    stored.write_text(stored.read_text().replace('"spread"', '"spread_was"'))  # the chapter reads what is stored
    assert "spread_was" in washout_table((3.0,))[0]
    washed = {r["task"]: r for r in washout_table((0.0,))}  # other biases: computed anew
    assert washed["manip"]["spread"] < 1e-3 < kept["manip"]["spread"]
