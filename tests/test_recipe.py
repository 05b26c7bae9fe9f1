"""The levers of the fast recipe: augmentation, size-agnostic position, pre-norm, scaled targets, fine-tuning."""
import math

import numpy as np
import pytest
import torch

from spt.data.augment import augment_batch
from spt.recipes import make_config
from spt.data.datasets import generate
from spt.data.labels import distance_labels
from spt.models import build_model
from spt.errors import SPTError
from spt.models.inference import load_weights
from spt.evaluation.metrics import evaluate
from spt.models.spt import SPT, alibi_2d_bias, alibi_slopes, goal_l1_distance, goal_offset_encoding
from spt.store import RunStore
from spt.training.loop import init_weights
from spt.training.train import train
from helpers import TINY_RUN


@pytest.mark.parametrize("task,M", [("nav", 9), ("manip", 10)])
def test_augmentation_moves_labels_with_the_map(task, M):
    d = generate(task, M, 64, seed=5, progress=False)
    obs, goals, lab = augment_batch(d.obstacles, d.goals, d.labels, np.random.default_rng(0), wrap=d.wrap)
    assert obs.shape == d.obstacles.shape and not np.array_equal(obs, d.obstacles)
    assert (obs.reshape(len(goals), -1)[np.arange(len(goals)), goals] == 0).all()  # goals stay on free cells
    assert np.array_equal(distance_labels(obs.astype(bool), goals, wrap=d.wrap), lab)  # still shortest paths
    assert sorted(np.bincount(lab.ravel() + 2)) == sorted(np.bincount(d.labels.ravel() + 2))  # same values, moved


def test_goal_offset_encoding_is_the_same_at_the_same_offset_in_a_larger_map():
    small, large = 9, 20
    r0, c0 = 4, 7  # where the small map sits inside the large one
    g_small = torch.tensor([3 * small + 5])
    g_large = torch.tensor([(3 + r0) * large + (5 + c0)])
    a = goal_offset_encoding(32, g_small, small, wrap=False).view(small, small, 32)
    b = goal_offset_encoding(32, g_large, large, wrap=False).view(large, large, 32)
    torch.testing.assert_close(a, b[r0:r0 + small, c0:c0 + small])


def test_token_embedding_away_from_edges_does_not_depend_on_map_size():
    torch.manual_seed(0)
    m9 = SPT(9, d_model=16, heads=4, layers=1, ff=32, pos_encoding="goal_2d")
    torch.nn.init.normal_(m9.edges.table)
    m20 = SPT(20, d_model=16, heads=4, layers=1, ff=32, pos_encoding="goal_2d")
    m20.load_state_dict(m9.state_dict())
    captured = {}
    for name, m in (("small", m9), ("large", m20)):
        m.layers[0].register_forward_pre_hook(lambda mod, inp, name=name: captured.__setitem__(name, inp[0]))
    x9, x20 = torch.zeros(1, 2, 9, 9), torch.zeros(1, 2, 20, 20)
    x9[0, 1, 4, 4], x20[0, 1, 10, 10] = 1, 1  # the goal at the centre of each map's middle
    with torch.no_grad():
        m9(x9), m20(x20)
    reach = m9.edges.reach  # cells at least `reach` from every edge of both maps
    a = captured["small"].view(9, 9, 16)[reach:9 - reach, reach:9 - reach]
    b = captured["large"].view(20, 20, 16)[10 - 4 + reach:10 - 4 + 9 - reach, 10 - 4 + reach:10 - 4 + 9 - reach]
    torch.testing.assert_close(a, b)


def test_alibi_2d_bias_penalises_distance_per_head_and_wraps_on_a_torus():
    M, heads = 6, 4
    bias = alibi_2d_bias(heads, M, wrap=False)[0]
    assert bias.shape == (heads, M * M, M * M)
    torch.testing.assert_close(bias, bias.transpose(1, 2))
    assert torch.all(bias.diagonal(dim1=1, dim2=2) == 0)
    a, b = 0 * M + 0, 3 * M + 4  # cells (0, 0) and (3, 4): 5 apart
    torch.testing.assert_close(bias[:, a, b], -5.0 * alibi_slopes(heads))
    torus = alibi_2d_bias(heads, M, wrap=True)[0]
    far = 0 * M + 5  # (0, 5) is one step from (0, 0) round the torus, five without it
    torch.testing.assert_close(torus[:, a, far], -1.0 * alibi_slopes(heads))
    torch.testing.assert_close(bias[:, a, far], -5.0 * alibi_slopes(heads))
    # the same pair of cells gets the same bias in a larger map: no table tied to M
    big = alibi_2d_bias(heads, 10, wrap=False)[0]
    torch.testing.assert_close(big[:, 0, 3 * 10 + 4], bias[:, a, b])


def test_bias_shapes_count_unit_steps_or_halve_their_slopes():
    M, heads = 6, 4
    a, b = 0, 3 * M + 4  # cells (0, 0) and (3, 4): 7 unit steps, 5 apart in a straight line
    l1 = alibi_2d_bias(heads, M, wrap=False, shape="alibi_l1")[0]
    torch.testing.assert_close(l1[:, a, b], -7.0 * alibi_slopes(heads))
    torus_l1 = alibi_2d_bias(heads, M, wrap=True, shape="alibi_l1")[0]
    torch.testing.assert_close(torus_l1[:, a, b], -5.0 * alibi_slopes(heads))  # 3 rows + 2 columns round the torus
    steep = alibi_2d_bias(heads, M, wrap=False, shape="alibi_2d_steep")[0]
    torch.testing.assert_close(steep[:, a, b], -5.0 * torch.tensor([1.0, 0.5, 0.25, 0.125]))
    torch.testing.assert_close(alibi_slopes(heads), torch.tensor([1.0, 0.25, 0.0625, 0.015625]))
    far = alibi_2d_bias(1, M, wrap=False, shape="alibi_l1_far")[0]  # one head, slope 1/8 per unit step
    torch.testing.assert_close(far[:, a, b], torch.tensor([-7.0 / 8]))
    far4 = alibi_2d_bias(heads, M, wrap=False, shape="alibi_l1_far")[0]
    torch.testing.assert_close(far4[:, a, b], -7.0 / 8 * torch.tensor([1.0, 0.25, 0.0625, 0.015625]))
    mix = alibi_2d_bias(1, M, wrap=False, shape="alibi_l1_mix")[0, 0]  # 0.999 exp(-d) + 0.001 exp(-d/64)
    torch.testing.assert_close(mix[a, b], torch.tensor(0.999 * math.exp(-7.0) + 0.001 * math.exp(-7.0 / 64)).log())
    assert abs(float(mix[a, a])) < 1e-6  # a cell keeps its full weight on itself
    assert bool((mix >= l1[0] + math.log(0.999) - 1e-6).all())  # the far kernel only adds weight
    corner = M * M - 1  # 10 unit steps from cell 0: the far kernel's exp(-10/64) / 1000 outweighs exp(-10)
    assert float(mix[a, corner]) > float(l1[0, a, corner]) + 2
    model = SPT(M, d_model=16, heads=heads, layers=1, ff=32, dropout=0.0, pos_encoding="goal_2d", norm="pre",
                attn_bias="alibi_l1")
    torch.testing.assert_close(model.attention_bias(M, "cpu")[0], l1)


def test_layered_bias_gives_the_layers_their_slopes_in_turn():
    M, a, b = 5, 0, 2 * 5 + 3  # cell (0, 0) to cell (2, 3): 5 unit steps
    one = [alibi_2d_bias(1, M, wrap=False, shape="alibi_l1_layers", layer=i)[0, :, a, b] for i in range(3)]
    for got, slope in zip(one, (1.0, 1 / 16, 1.0)):  # one head: the two-head recipe's slopes, layer by layer
        torch.testing.assert_close(got, torch.tensor([-5.0 * slope]))
    two = [alibi_2d_bias(2, M, wrap=False, shape="alibi_l1_layers", layer=i)[0, :, a, b] for i in range(2)]
    torch.testing.assert_close(two[0], -5.0 * torch.tensor([1.0, 1 / 16]))  # of the slopes 1, 1/4, 1/16, 1/64
    torch.testing.assert_close(two[1], -5.0 * torch.tensor([1 / 4, 1 / 64]))
    torch.manual_seed(0)
    x = (torch.rand(2, 2, M, M) > 0.8).float()
    x[:, 1] = 0
    x[:, 1, 2, 2] = 1
    kw = dict(d_model=16, heads=1, ff=32, dropout=0.0, pos_encoding="goal_2d", norm="pre")
    flat, layered = SPT(M, layers=2, attn_bias="alibi_l1", **kw), SPT(M, layers=2, attn_bias="alibi_l1_layers", **kw)
    layered.load_state_dict(flat.state_dict())
    torch.testing.assert_close(layered.attention_bias(M, "cpu", 2), flat.attention_bias(M, "cpu", 2))
    assert not torch.allclose(layered(x), flat(x))  # the second layer's gentler slope changes the output
    first_only = [SPT(M, layers=1, attn_bias=bias, **kw) for bias in ("alibi_l1", "alibi_l1_layers")]
    first_only[1].load_state_dict(first_only[0].state_dict())
    torch.testing.assert_close(first_only[0](x), first_only[1](x))  # with one layer they agree


def test_attention_bias_changes_the_output_and_keeps_every_weight():
    torch.manual_seed(0)
    x = (torch.rand(2, 2, 7, 7) > 0.8).float()
    x[:, 1] = 0
    x[:, 1, 3, 3] = 1
    plain = SPT(7, d_model=16, heads=4, layers=2, ff=32, dropout=0.0, pos_encoding="goal_2d", norm="pre")
    biased = SPT(7, d_model=16, heads=4, layers=2, ff=32, dropout=0.0, pos_encoding="goal_2d", norm="pre",
                 attn_bias="alibi_2d")
    assert biased.load_state_dict(plain.state_dict()) is not None  # the bias adds no parameter
    assert not torch.allclose(plain(x), biased(x))
    with pytest.raises(ValueError, match="attn_bias"):
        SPT(7, attn_bias="rotary")
    assert make_config("nav", 15, "cpu", overrides={"attn_bias": "none"}).hash != make_config("nav", 15, "cpu").hash


def test_pre_norm_and_scaled_output_build_and_differ():
    torch.manual_seed(0)
    x = (torch.rand(2, 2, 7, 7) > 0.8).float()
    post = SPT(7, d_model=16, heads=4, layers=2, ff=32, dropout=0.0)
    pre = SPT(7, d_model=16, heads=4, layers=2, ff=32, dropout=0.0, norm="pre")
    pre.load_state_dict(post.state_dict(), strict=False)
    assert not torch.allclose(pre(x), post(x))
    scaled = SPT(7, d_model=16, heads=4, layers=2, ff=32, dropout=0.0, output_scale="map_size")
    scaled.load_state_dict(post.state_dict())
    torch.testing.assert_close(scaled(x), 7 * post(x))


@pytest.mark.parametrize("wrap", [False, True])
def test_goal_l1_output_adds_the_empty_map_distance_to_the_decoder(wrap):
    torch.manual_seed(0)
    M = 8
    x = (torch.rand(3, 2, M, M) > 0.8).float()
    x[:, 1] = 0
    goals = torch.tensor([0, 27, 63])
    x[:, 1].view(3, -1)[torch.arange(3), goals] = 1
    plain = SPT(M, d_model=16, heads=4, layers=1, ff=32, dropout=0.0, pos_encoding="goal_2d", wrap=wrap)
    detour = SPT(M, d_model=16, heads=4, layers=1, ff=32, dropout=0.0, pos_encoding="goal_2d", wrap=wrap,
                 output_scale="goal_l1")
    detour.load_state_dict(plain.state_dict())
    l1 = goal_l1_distance(goals, M, wrap)
    torch.testing.assert_close(detour(x), plain(x) + l1)
    labels = distance_labels(np.zeros((3, M, M), bool), goals.numpy(), wrap=wrap)  # an empty map: L1 is exact
    assert np.array_equal(l1.numpy(), labels)


def test_goal_l1_output_is_optimal_on_empty_maps_of_any_size_before_training():
    for M in (15, 50):
        goals = np.array([0, M * M // 2 + 3, M * M - 1])
        obs = np.zeros((3, M, M), np.uint8)
        labels = distance_labels(obs.astype(bool), goals, wrap=False)
        model = SPT(M, d_model=16, heads=4, layers=1, ff=32, dropout=0.0, pos_encoding="goal_2d",
                    output_scale="goal_l1")
        torch.nn.init.zeros_(model.decoder.weight), torch.nn.init.zeros_(model.decoder.bias)
        x = torch.zeros(3, 2, M, M)
        x[:, 1].view(3, -1)[torch.arange(3), torch.from_numpy(goals)] = 1
        pred = model(x).detach().numpy()
        assert evaluate(pred, labels, goals, False, intervals=False)["action_accuracy"] == pytest.approx(100.0)


def test_a_checkpoint_with_another_output_scale_does_not_load():
    steps = SPT(7, d_model=16, heads=4, layers=1, ff=32, pos_encoding="goal_2d")
    detour = SPT(7, d_model=16, heads=4, layers=1, ff=32, pos_encoding="goal_2d", output_scale="goal_l1")
    ckpt = dict(model_name="spt", state_dict=steps.state_dict(), model_kwargs=dict(output_scale="steps"))
    with pytest.raises(SPTError, match="outputs distances as 'steps'"):
        load_weights(detour, ckpt, "run parent")
    load_weights(steps, ckpt, "run parent")  # the same scale loads


def test_fine_tune_across_sizes_loads_every_learned_weight(tmp_data):
    store = RunStore(tmp_data / "runs")
    over = dict(num_train=32, num_val=8, num_test=8, d_model=16, heads=4, layers=1, ff=32, batch_size=16, epochs=1,
                pos_encoding="goal_2d", norm="pre")
    parent = make_config("nav", 7, "smoke", overrides=over)
    train(parent, store, progress=False)
    child_cfg = make_config("nav", 11, "smoke", overrides=dict(over, init_from=parent.run_name))
    child = build_model("spt", 11, d_model=16, heads=4, layers=1, ff=32, pos_encoding="goal_2d", norm="pre",
                        output_scale=parent.output_scale)
    init_weights(child, store, child_cfg.init_from)
    saved = torch.load(store.folder(parent) / "best.pt", weights_only=False)["state_dict"]
    for k, v in child.state_dict().items():
        torch.testing.assert_close(v, saved[k])


def test_hard_weighted_loss_and_augmented_run_resume_identically(tmp_data):
    from spt.training.loop import Interrupted
    cfg = make_config("nav", 7, "smoke", overrides=dict(num_train=48, num_val=16, num_test=16, d_model=16, heads=4,
                                                         layers=1, ff=32, batch_size=16, epochs=2, evals_per_epoch=2,
                                                         augment="d8", hard_weight=4.0, pos_encoding="goal_2d"))
    whole = train(cfg, RunStore(tmp_data / "a"), progress=False)
    store = RunStore(tmp_data / "b")
    with pytest.raises(Interrupted):
        train(cfg, store, progress=False, stop_after_steps=4)
    assert train(cfg, store, progress=False)["metrics"] == whole["metrics"]


def test_a_run_evaluated_zero_shot_at_another_size(tmp_data):
    from spt.errors import SPTError
    from spt.evaluation.scoring import load_predictor
    tiny = dict(TINY_RUN)
    rec = train(make_config("nav", 7, "smoke", overrides=dict(tiny, pos_encoding="goal_2d", norm="pre")),
                progress=False, wandb_mode="disabled")
    big = generate("nav", 11, 4, seed=2, progress=False)
    pred = load_predictor(f"transfer:{rec['name']}")(big)
    assert pred.shape == (4, 11, 11) and np.isfinite(pred).all()
    with pytest.raises(SPTError, match="built for M=7"):
        load_predictor(f"run:{rec['name']}")(big)
    learned = train(make_config("nav", 7, "smoke", overrides=dict(tiny, pos_encoding="learned")),
                    progress=False, wandb_mode="disabled")
    with pytest.raises(SPTError, match="does not fit"):
        load_predictor(f"transfer:{learned['name']}")(big)


def test_bf16_training_keeps_fp32_distances_and_learns(tmp_data):
    tiny = dict(num_train=64, num_val=16, num_test=16, d_model=16, heads=2, layers=1, ff=32, batch_size=16, epochs=2)
    cfg = make_config("nav", 7, "smoke", overrides=dict(tiny, precision="bf16"))
    rec = train(cfg, progress=False, wandb_mode="disabled")
    assert rec["status"] == "complete" and rec["history"][-1]["train_loss"] < rec["history"][0]["train_loss"] * 1.5
    model = build_model("spt", 7, d_model=16, heads=2, layers=1, ff=32)
    with torch.autocast("cpu", dtype=torch.bfloat16):
        out = model(torch.zeros(2, 2, 7, 7))
    assert out.dtype == torch.float32  # the decoder runs outside autocast
    assert make_config("nav", 7, "smoke", overrides=tiny).run_name != cfg.run_name
