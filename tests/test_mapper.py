"""The mapper: patches land where they belong, the classical baseline sees obstacles, the frozen SPT stays
frozen, and a mapper run trains, resumes into the store and scores its map."""
import json

import numpy as np
import pytest
import torch

from spt.recipes import make_config
from spt.data.datasets import generate
from spt.models.mapper import Mapper, plan_on_map, project_depth, sample_positions
from spt.training.mapper_train import path_cells
from spt.data.sim import Camera, make_simulator
from spt.training.train import train

pytest.importorskip("pybullet")


class FakeStore:
    """A run store whose ``run(cfg)`` answers from ``scores(cfg)``: (action %, hard-cell %) of a complete run, or None."""

    def __init__(self, scores):
        self.scores = scores

    def run(self, cfg):
        from types import SimpleNamespace
        got = self.scores(cfg)
        if got is None:
            return None
        a, h = got
        return SimpleNamespace(complete=True, metric=lambda k: a if k == "action_accuracy" else h)


def _one_cell_mapper(M: int = 9, R: int = 2) -> Mapper:
    """A mapper whose every patch is 0 but 5.0 at offset (+1, 0): the cell below its position."""
    m = Mapper(M, radius=R)
    with torch.no_grad():
        for p in m.head.parameters():
            p.zero_()
        m.head[2].bias[(R + 1) * (2 * R + 1) + R] = 5.0
    return m


def test_a_patch_is_centred_on_its_position_and_uncovered_cells_get_the_prior():
    M = 9
    m = _one_cell_mapper(M)
    pos = torch.tensor([[3 * M + 4, -1]])
    out = m(torch.zeros(1, 2, 4, 8, 8, 3, dtype=torch.uint8), torch.zeros(1, 2, 4, 8, 8, dtype=torch.uint8), pos)
    assert out[0, 4, 4] == 5.0 and out[0, 3, 4] == 0.0  # covered: the patch's value; centre 0
    assert out[0, 0, 0] == m.prior  # no patch reaches the corner


def _one_obstacle_views(M: int = 9, cell=(4, 6), seed: int = 0):
    """A map with one obstacle cell, and every free cell's four rendered views."""
    obstacles = np.zeros((M, M), bool)
    obstacles[cell] = True
    with make_simulator("pybullet", Camera(image_size=16)) as sim:
        return obstacles, sim.render(obstacles, seed=seed)


def test_classical_mapping_finds_the_obstacle_and_plans_around_it():
    M = 9
    obstacles, v = _one_obstacle_views(M)
    pos = np.array([[4 * M + 4, 4 * M + 2]])
    depth = np.stack([v.depth_cells()[4, 4], v.depth_cells()[4, 2]])[None]
    est = project_depth(depth, pos, M, 90.0)
    assert est[0, 4, 6] == 1.0 and est[0, 4, 5] == 0.0 and est[0, 4, 3] == 0.0
    dist = plan_on_map(est, np.array([4 * M + 8]))
    assert np.isinf(dist[0, 4, 6]) and dist[0, 4, 8] == 0


def test_sparse_targets_lie_on_optimal_paths():
    d = generate("nav", 9, 6, seed=3, progress=False)
    cells = path_cells(d.labels, d.goals, 2, np.random.default_rng(0))
    assert cells.reshape(6, -1)[np.arange(6), d.goals].all()  # every path ends at the goal
    assert (d.labels[cells] >= 0).all() and cells.sum() < (d.labels >= 0).sum()
    pos = sample_positions(d.labels != -1, 5, np.random.default_rng(1))
    assert (pos >= 0).all() and all(len(set(row)) == 5 for row in pos)


def tiny_mapper(**overrides):
    """A tiny frozen SPT trained into the store, and a tiny mapper config planning through it."""
    tiny = dict(num_train=24, num_val=8, num_test=8, d_model=16, heads=2, layers=1, ff=32, batch_size=8, epochs=1)
    planner = train(make_config("nav", 7, "smoke", overrides=tiny), progress=False, wandb_mode="disabled")
    return planner, make_config("nav", 7, "smoke", "mapper", overrides=dict(
        num_train=24, num_val=8, num_test=8, train_maps=8, val_maps=4, test_maps=4, image_size=8, views_per_map=6,
        batch_size=4, epochs=2, planner_run=planner["name"], **overrides))


@pytest.mark.parametrize("loss", ["planning", "map"])
def test_a_mapper_run_trains_through_a_frozen_spt(tmp_data, loss):
    planner, cfg = tiny_mapper(mapper_loss=loss)
    rec = train(cfg, progress=False, wandb_mode="disabled")
    assert rec["status"] == "complete" and rec["planner_run"] == planner["name"]
    m = rec["metrics"]
    assert 0 <= m["action_accuracy"] <= 100 and 0 <= m["obstacle_iou"] <= 100 and "ci95" in m
    assert train(cfg, progress=False, wandb_mode="disabled")["name"] == rec["name"]  # stored: not retrained
    # one more step in memory: the mapper's weights move, the SPT's do not
    from spt.training.mapper_train import MapperRun
    from spt.store import RunStore
    run = MapperRun(cfg, RunStore(), tmp_data / "scratch", None, False, "disabled")
    run.setup()
    spt_before = {k: v.clone() for k, v in run.planner.state_dict().items()}
    mapper_before = {k: v.clone() for k, v in run.model.state_dict().items()}
    run.step(1, np.arange(len(run.train_set)))  # a step with a non-zero learning rate
    assert all(torch.equal(spt_before[k], v) for k, v in run.planner.state_dict().items())
    assert any(not torch.equal(mapper_before[k], v) for k, v in run.model.state_dict().items())


def test_an_interrupted_mapper_run_resumes_from_its_state_and_equals_an_uninterrupted_one(tmp_data, capsys):
    from spt.store import RunStore
    from spt.training.loop import Interrupted
    planner, cfg = tiny_mapper(evals_per_epoch=2)
    whole = train(cfg, progress=False, wandb_mode="disabled")
    store = RunStore(tmp_data / "second")
    import shutil
    shutil.copytree(RunStore().root / planner["name"], store.root / planner["name"])  # the frozen planner it reads
    with pytest.raises(Interrupted):
        train(cfg, store, progress=False, wandb_mode="disabled", stop_after_steps=3)
    record = store.folder(cfg) / "run.json"
    assert (store.folder(cfg) / "state.pt").is_file()
    record.write_text(json.dumps(dict(json.loads(record.read_text()), git_commit="e" * 40)))  # an earlier sitting
    capsys.readouterr()
    resumed = train(cfg, store, progress=False, wandb_mode="disabled")
    assert "damaged" not in capsys.readouterr().err  # its own state reads back as data (weights_only)
    assert resumed["code_segments"][1]["from_step"] > 0  # it went on from the saved step, not from 0
    assert [h["val_loss"] for h in resumed["history"]] == [h["val_loss"] for h in whole["history"]]
    assert resumed["metrics"]["action_accuracy"] == whole["metrics"]["action_accuracy"]


def test_claim3_verdict_reads_seeds_against_the_classical_baseline(monkeypatch):
    from types import SimpleNamespace

    from spt.report import mapping

    monkeypatch.setattr(mapping, "baselines", lambda profile: {"rows": {"classical": dict(
        action_accuracy=97.0, hard_action_accuracy=70.0)}})
    monkeypatch.setattr(mapping, "heuristic_bar", lambda profile: 97.5)

    class Store:
        def __init__(self, acc):
            self.acc = acc

        def run(self, cfg):
            if cfg.mapper_loss != "planning" or cfg.seed >= len(self.acc):
                return None
            a, h = self.acc[cfg.seed]
            return SimpleNamespace(complete=True, metric=lambda k: a if k == "action_accuracy" else h)
    assert "cannot be judged" in mapping.claim3_verdict("smoke", store=Store([]))
    up = mapping.claim3_verdict("smoke", store=Store([(98.0, 80.0), (98.2, 81.0), (98.1, 80.5)]))
    assert "above classical 97.00" in up and "above classical 70.00" in up and "**holds here**" in up
    mixed = mapping.claim3_verdict("smoke", store=Store([(98.0, 60.0), (98.2, 80.0), (98.1, 75.0)]))
    assert "not distinguishable from classical 70.00" in mixed and "**does not hold here**" in mixed
    low = mapping.claim3_verdict("smoke", store=Store([(97.4, 80.0), (97.3, 81.0), (97.5, 80.5)]))
    assert "**cannot be judged here**" in low and "97.40 %" in low and "97.50 %" in low  # at the heuristic: not learned


def test_robustness_compares_each_variant_with_the_clean_mapper(monkeypatch):
    from spt.report import mapping

    monkeypatch.setattr(mapping, "baselines", lambda profile: {"rows": {
        "classical": dict(action_accuracy=97.0, hard_action_accuracy=70.0),
        "classical_depth_noise": dict(action_accuracy=96.0, hard_action_accuracy=60.0)}})

    store = FakeStore(lambda cfg: None if cfg.mapper_inputs == "rgb"  # RGB-only variant not trained
                      else (95.0 if cfg.depth_noise > 0 else 98.0, 50.0))
    text = mapping.robustness_verdict("smoke", store=store)
    assert "action accuracy changes by -3.00 points" in text and "from RGB only: not run yet" in text
    assert "-1.00 (action) and -10.00 (hard cells)" in text


def test_mapper_cost_of_an_empty_store_says_so(tmp_data):
    from spt.report.mapping import mapper_cost, mapper_cost_md
    from spt.store import RunStore
    store = RunStore(tmp_data / "runs")
    assert mapper_cost("smoke", store)["runs"] == 0
    text = mapper_cost_md("smoke", store)
    assert text.startswith("No mapper run is stored") and "nan" not in text.lower()


def test_a_mapper_plans_through_the_profiles_table_1_cell_and_the_chapter_names_it(tmp_data):
    from spt.recipes import make_config
    from spt.report.mapping import planner_md
    from spt.report.tables import table1_runs
    from spt.store import RunStore
    store = RunStore(tmp_data / "runs")
    for profile in ("smoke", "cpu"):
        cfg = make_config("nav", 15, profile, "mapper")
        assert cfg.planner_run == make_config("nav", 15, profile, "spt").run_name
        assert planner_md(cfg, store) == "the Table 1 navigation M=15 model"
    assert make_config("nav", 15, "cpu", "mapper").planner_run == table1_runs("cpu")[("spt", "nav", 15)]
    older = make_config("nav", 15, "cpu", "mapper", overrides={"planner_run": "spt-nav15-cpu-58950de522e2"})
    cell = make_config("nav", 15, "cpu").run_name  # runs trained through another planner are named beside the cell
    assert planner_md(older, store) == ("the profile's navigation M=15 model under the `?` recipe, which the mappers "
                                        f"were trained against; the Table 1 cell is `{cell}`")  # not stored here


def test_classical_mapping_recovers_a_known_map_exactly_from_noise_free_depth():
    from spt.data.datasets import generate
    data = generate("nav", 15, 1, seed=0)
    obstacles = data.obstacles[0].astype(bool)
    with make_simulator("pybullet", Camera(image_size=16)) as sim:
        v = sim.render(obstacles, seed=0)
    free = np.flatnonzero(~obstacles.ravel())            # views from every free cell
    cells = v.depth_cells()
    depth = np.stack([cells[p // 15, p % 15] for p in free])[None]
    est = project_depth(depth, free[None], 15, 90.0)
    assert ((est >= 0.5) == obstacles).all()            # never-seen cells (inside obstacle blocks) count as occupied
    assert (est[0][~obstacles] == 0.0).all()              # every free cell seen free


def test_the_same_seed_renders_byte_identical_views():
    M = 7
    obstacles = np.zeros((M, M), bool)
    obstacles[2, 3] = True
    with make_simulator("pybullet", Camera(image_size=8)) as sim:
        a, b = sim.render(obstacles, seed=5), sim.render(obstacles, seed=5)
    assert np.array_equal(a.rgb, b.rgb) and np.array_equal(a.depth, b.depth)


def test_claim3_says_when_the_planner_itself_caps_the_mapper(monkeypatch):
    from spt.report import mapping
    monkeypatch.setattr(mapping, "baselines", lambda profile: {"rows": {
        "classical": dict(action_accuracy=99.0, hard_action_accuracy=95.0),
        "ceiling": dict(action_accuracy=98.5, hard_action_accuracy=60.0)}})

    store = FakeStore(lambda cfg: (98.0, 50.0) if cfg.mapper_loss == "planning" and not cfg.depth_noise
                      and cfg.mapper_inputs == "rgbd" else None)
    text = mapping.claim3_verdict("smoke", store=store)
    assert "60.00 % hard-cell accuracy (classical 95.00 %)" in text and "98.50 % action accuracy" in text
    assert "depth noise" not in text  # no noisy mapper stored: no noisy comparison


def test_pose_noise_moves_where_the_agent_believes_it_stood_not_the_map_or_the_views():
    from spt.data.handicaps import Handicap, observe
    depth = np.random.default_rng(0).integers(0, 255, (2, 3, 4, 8, 8)).astype(np.uint8)
    positions = np.array([[10, 20, -1], [5, 6, 7]])
    a = observe(depth, positions, 20.0, Handicap(pose_noise=0.5, heading_noise=5.0), np.random.default_rng(4))
    b = observe(depth, positions, 20.0, Handicap(pose_noise=0.5, heading_noise=5.0), np.random.default_rng(4))
    assert np.array_equal(a.depth, depth)                        # the views are what was rendered
    assert np.array_equal(a.offsets, b.offsets) and np.array_equal(a.turns, b.turns)  # same seed, same noise
    assert np.abs(a.offsets[0, :2]).min() > 0 and a.offsets[0, 2].tolist() == [0, 0] and a.turns[0, 2] == 0
    clean = observe(depth, positions, 20.0, Handicap(), np.random.default_rng(4))
    assert not clean.offsets.any() and not clean.turns.any()
    noisy = observe(depth, positions, 20.0, Handicap(depth_noise=1.0), np.random.default_rng(4))
    assert not np.array_equal(noisy.depth, depth) and not noisy.offsets.any()


def test_a_believed_offset_of_one_cell_lays_the_patch_one_cell_over():
    M = 9
    m = _one_cell_mapper(M)
    views = torch.zeros(1, 1, 4, 8, 8, 3, dtype=torch.uint8), torch.zeros(1, 1, 4, 8, 8, dtype=torch.uint8)
    here = m(*views, torch.tensor([[4 * M + 4]]))
    believed = m(*views, torch.tensor([[4 * M + 4]]), torch.tensor([[[1.0, 0.0]]]), torch.tensor([[0.0]]))
    below = m(*views, torch.tensor([[5 * M + 4]]))
    assert torch.allclose(believed, below) and not torch.allclose(believed, here)
    # a quarter turn of the believed heading turns the patch: (+1, 0) below becomes (0, -1), the cell to the left
    turned = m(*views, torch.tensor([[4 * M + 4]]), torch.zeros(1, 1, 2), torch.tensor([[np.pi / 2]]))
    assert float(turned[0, 4, 3].detach()) == pytest.approx(5.0, abs=1e-4) and float(turned[0, 5, 4].detach()) == pytest.approx(0.0, abs=1e-4)


def test_classical_mapping_under_a_believed_offset_shifts_its_map_and_not_the_true_one():
    M = 9
    obstacles, v = _one_obstacle_views(M)
    pos = np.array([[4 * M + 4]])
    depth = v.depth_cells()[4, 4][None, None]
    est = project_depth(depth, pos, M, 90.0)
    shifted = project_depth(depth, pos, M, 90.0, offsets=np.array([[[1.0, 0.0]]]), turns=np.zeros((1, 1)))
    assert est[0, 4, 6] == 1.0 and shifted[0, 5, 6] == 1.0 and shifted[0, 4, 6] != 1.0
    assert obstacles.sum() == 1 and obstacles[4, 6]


def test_classical_mapping_from_rgb_alone_finds_an_obstacle_where_the_floor_ends():
    from spt.models.mapper import cast_rays, floor_depth
    M = 9
    camera = Camera(image_size=16)
    _, v = _one_obstacle_views(M, (4, 7), seed=3)
    rgb = v.rgb[4, 4][None, None]                                  # the four views from cell (4, 4)
    z, hits, ends = floor_depth(rgb, camera.fov_degrees, camera.height)
    assert hits[0, 0, 1, 8] and z[0, 0, 1, 8] <= 2.5 < ends[0, 0, 1, 8] < 3.5  # looking right: the box's base, 2.5 ahead
    est = cast_rays(z, np.array([[4 * M + 4]]), M, camera.fov_degrees, hits=hits, ends=ends)
    assert est[0, 4, 7] == 1.0 and est[0, 4, 5] == 0.0 and est[0, 4, 6] == 0.0


def test_each_regime_point_is_named_by_its_handicap_and_judged_against_classical_on_the_same_views():
    from types import SimpleNamespace

    from spt.report.regimes import regime_comparison, regime_of, regime_points
    points = dict(regime_points("cpu"))
    assert len(points) == 26 and all(len(cfgs) == 3 for cfgs in points.values())
    seen = {regime_of(cfgs[0])[0] for cfgs in points.values()}
    assert seen == {"none", "depth noise", "pose noise", "positions with views", "RGB only"}
    cell = make_config("nav", 15, "cpu", "spt").run_name
    assert all(c.planner_run == cell for cfgs in points.values() for c in cfgs)  # the profile's Table 1 cell
    runs = [SimpleNamespace(metric=lambda k, v=v: v) for v in (80.0, 81.0, 82.0)]
    above = regime_comparison(runs, {"hard_action_accuracy": 70.0})
    assert above.direction == "ahead" and above.difference == pytest.approx(11.0)
    assert regime_comparison(runs, {"hard_action_accuracy": 81.0}).direction == "tied"
    assert regime_comparison([], {"hard_action_accuracy": 81.0}) is None


def test_mapper_init_starts_every_cell_at_that_obstacle_probability():
    views = torch.randint(0, 255, (2, 3, 4, 8, 8, 3), dtype=torch.uint8), torch.randint(0, 255, (2, 3, 4, 8, 8), dtype=torch.uint8)
    pos = torch.tensor([[0, 40, 80], [10, 50, -1]])
    prob = torch.sigmoid(Mapper(9, init_prob=0.3)(*views, pos))
    assert torch.allclose(prob, torch.full_like(prob, 0.3), atol=0.05)  # covered and uncovered cells alike
    assert not torch.allclose(torch.sigmoid(Mapper(9)(*views, pos)), prob, atol=0.05)  # the default starts elsewhere
    with pytest.raises(Exception, match="mapper_init must be in"):
        make_config("nav", 15, "smoke", "mapper", overrides=dict(mapper_init=1.0))
    assert make_config("nav", 15, "cpu", "mapper").run_name == "mapper-nav15-cpu-8b89296e473a"  # no stored run renamed


def test_the_planning_loss_landscape_reads_the_loss_and_its_gradient_at_obstacles_and_free_cells(tmp_data, monkeypatch):
    """A stand-in planner whose distance at a cell is the true one plus 5 x the map's error at the cell's left
    neighbour: the loss is 0 at the true map, the gradient negative at under-marked obstacles, positive at
    over-marked free cells."""
    from pathlib import Path

    import spt.evaluation.landscape as landscape
    maps = generate("nav", 7, 12, seed=3, progress=False)
    true = torch.from_numpy(maps.obstacles).float()
    labels = torch.from_numpy(maps.labels.astype(np.float32))
    monkeypatch.setattr(landscape, "RunStore", lambda: type("S", (), {"resolve": lambda self, n: Path("/x") / n})())

    class StandIn:
        def __call__(self, x):
            return labels + 5 * torch.roll(x[:, 0] - true, 1, dims=2)  # each cell reads its left neighbour's error

        def parameters(self):
            return iter(())
    monkeypatch.setattr(landscape, "load_run_model", lambda folder, device: StandIn())
    land = landscape.planning_loss_landscape("spt-fake", maps, scales=(0.0, 1.0), uniform=(0.3,))
    assert list(land["map"]) == ["true map x a", "true map x a", "uniform p"] and list(land["value"]) == [0.0, 1.0, 0.3]
    empty, at_true, uniform = (land.iloc[i] for i in range(3))
    assert at_true.loss == 0.0 and empty.loss > 0 and empty.grad_obstacles < 0
    assert uniform.grad_obstacles < 0 < uniform.grad_free and landscape.live_zone(land) == (0.3,)
    assert (tmp_data / "evals").is_dir() and landscape.planning_loss_landscape("spt-fake", maps, (0.0, 1.0), (0.3,)).equals(land)
    assert landscape.live_zone(land.assign(grad_free=-1.0)) == ()


def test_the_collapse_is_told_from_the_landscape_and_the_lever_chosen_on_validation():
    import pandas as pd

    from spt.report.collapse import chosen_init, collapse_md, init_choice_md
    rows = [("true map x a", 0.0, 2.0, 1e-5, 1e-5), ("true map x a", 0.12, 2.0, 2e-5, 1e-5),
            ("true map x a", 0.5, 0.4, -3e-3, 1e-5), ("true map x a", 1.0, 0.1, -1e-5, 0.0),
            ("uniform p", 0.25, 2.1, -1e-3, 2e-4), ("uniform p", 0.5, 300.0, 0.1, 0.3)]
    land = pd.DataFrame(rows, columns=["map", "value", "loss", "grad_obstacles", "grad_free"])
    text = collapse_md(land)
    assert "flat in between up to a = 0.12" in text and "p = 0.25." in text and "positive at obstacle and free" in text
    smooth = land.assign(grad_obstacles=-1e-3)
    assert "flat" not in collapse_md(smooth) and "No uniform map" not in collapse_md(smooth)
    assert "not in the store" in collapse_md(None)
    levers = pd.DataFrame([
        {"point": "default", "supervision": "planning", "initial obstacle probability": "PyTorch's", "lr": "0.001", "validation hard-cell %": 32.0,
         "validation obstacle IoU %": 0.0, "test action %": 95.0, "test hard-cell %": 28.5, "test obstacle IoU %": 0.0},
        {"point": "init 0.25", "supervision": "planning", "initial obstacle probability": 0.25, "lr": "0.001", "validation hard-cell %": 50.0,
         "validation obstacle IoU %": 13.0, "test action %": 96.0, "test hard-cell %": 49.0, "test obstacle IoU %": 12.0},
        {"point": "init 0.3", "supervision": "planning", "initial obstacle probability": 0.3, "lr": "0.001", "validation hard-cell %": "not run",
         "validation obstacle IoU %": "not run", "test action %": "not run", "test hard-cell %": "not run",
         "test obstacle IoU %": "not run"}])
    upper = {**levers.iloc[0].to_dict(), "point": "map", "supervision": "map", "validation hard-cell %": 80.0}
    best = chosen_init(pd.concat([levers, pd.DataFrame([upper])], ignore_index=True))
    assert best["point"] == "init 0.25"  # validation decides among planning-loss points; test columns are only reported
    said = init_choice_md(best, levers)
    assert "obstacle probability 0.25 (learning rate 0.001, view features averaged)" in said and "(PyTorch's initialisation: 32.00 % and 0.00 %)" in said
    assert "1 of the sweep's 3 points are not run yet" in said
    assert chosen_init(levers.iloc[2:]) is None and "None of its points" in init_choice_md(None, levers)


def test_flattened_view_features_keep_where_in_the_view_a_feature_is():
    from spt.models.mapper import ViewEncoder
    torch.manual_seed(0)
    flat, mean = ViewEncoder(1, width=8, pool="flatten", image_size=16), ViewEncoder(1, width=8)
    mean.load_state_dict(flat.state_dict())  # the same convolutions
    left, right = torch.zeros(1, 1, 16, 16), torch.zeros(1, 1, 16, 16)
    left[..., :8], right[..., 8:] = 1.0, 1.0  # the same wall, seen in the left or the right half of the image
    with torch.no_grad():
        a, b = flat(left), flat(right)
        assert a.shape == (1, 8 * 2 * 2) and not torch.allclose(a, b)
        # a flattened vector holds the feature at each of the 2 x 2 places; their mean is the mean-pooled vector
        assert torch.allclose(a.reshape(1, 8, 4).mean(-1), mean(left), atol=1e-6)
    with pytest.raises(Exception, match="mapper_pool"):
        make_config("nav", 15, "smoke", "mapper", overrides=dict(mapper_pool="max"))


def test_the_levers_outcome_is_judged_against_the_heuristic_and_map_supervision():
    import pandas as pd

    from spt.report.collapse import lever_outcome_md
    levers = pd.DataFrame([{"supervision": "map", "view features": "flatten", "test obstacle IoU %": 80.0},
                           {"supervision": "planning", "view features": "flatten", "test obstacle IoU %": 11.0}])
    chosen = {"view features": "flatten", "test obstacle IoU %": 11.0, "test action %": 97.3}
    assert "stays at or under" in lever_outcome_md(chosen, levers, 97.65) and "80.00 %" in lever_outcome_md(chosen, levers, 97.65)
    assert "it has learned" in lever_outcome_md(chosen, levers, 97.0) and lever_outcome_md(None, levers, 97.0) == ""


def test_the_regime_summary_judges_each_kind_and_names_where_the_upper_bound_beats_classical():
    import pandas as pd

    from spt.report.regimes import point_name, regime_summary_md
    def row(handicap, strength, mapper, hard, classical, learned, verdict):
        return {"handicap": handicap, "strength": strength, "point": point_name(handicap, strength), "mapper": mapper,
                "hard-cell %": hard, "classical hard-cell %": classical, "learned": learned, "verdict": verdict}
    rows = [row("none", "—", "planning loss", 50.0, 97.0, False, "inconclusive"),
            row("depth noise", "1 cell", "planning loss", 60.0, 50.0, True, "supported"),
            row("none", "—", "map supervision", 83.0, 97.0, True, "inconclusive"),
            row("depth noise", "1 cell", "map supervision", 81.0, 50.0, True, "inconclusive")]
    text = regime_summary_md(pd.DataFrame(rows))
    head, upper = text.split("\n- **Map-supervised mapper**")
    assert head.startswith("- **Planning-loss mapper**\n  - ")
    assert "not learned at this budget (at or below the obstacle-blind heuristic) (1): no handicap" in head
    assert "above classical mapping on hard cells (1): depth noise 1 cell" in head
    assert "above classical mapping's under depth noise 1 cell:" in upper and "under none" not in upper
    untrained = [dict(r, verdict="not trained yet", learned=None, **{"hard-cell %": float("nan")}) if r["mapper"] == "map supervision" else r for r in rows]
    upper = regime_summary_md(pd.DataFrame(untrained)).split("\n- **Map-supervised mapper**")[1]
    assert "not trained yet at this budget (2 of 2 handicaps)" in upper and "depth noise" not in upper


def test_the_regime_views_split_the_mappers_by_kind_and_format_mean_and_interval():
    import pandas as pd

    from spt.report.regimes import METRICS, regime_views
    nan = float("nan")
    rows = []
    for mapper, means in (("planning loss", (97.0, nan)), ("map supervision", (98.0, 98.5))):
        for point, mean in zip(("no handicap", "depth noise 1 cell"), means):
            row = {"point": point, "mapper": mapper, "seeds run": 0 if mean != mean else 3, "seeds planned": 3,
                   "CPU-minutes a run": 1.25, "learned": None if mean != mean else True, "verdict": "inconclusive",
                   "classical plans unseen cells as": "blocked"}
            for name in METRICS.values():
                row.update({name: mean, f"{name} ±": 0.5, f"classical {name}": 90.0})
            rows.append(row)
    planning, supervised, classical = regime_views(pd.DataFrame(rows))
    assert "mapper" not in planning.columns and list(planning["handicap"]) == ["no handicap", "depth noise 1 cell"]
    assert list(planning["action %"]) == ["97.00 ± 0.50", "not run"] and list(planning["learned?"]) == ["yes", "—"]
    assert list(planning["seeds"]) == ["3 of 3", "0 of 3"] and list(supervised["action %"])[1] == "98.50 ± 0.50"
    assert len(classical) == 2 and list(classical["action %"]) == [90.0, 90.0]


def _cast_rays_one_by_one(z, positions, M, fov_degrees, offsets=None, turns=None, hits=None, ends=None):
    """``cast_rays`` written ray by ray and sample by sample: the reference its vectorised form must equal."""
    import math

    from spt.data.sim.base import HEADINGS
    N, K, _, W = z.shape
    out = np.full((N, M, M), 0.5)
    half = math.tan(math.radians(fov_degrees) / 2)
    lateral = (np.arange(W) / W * 2 - 1) * half
    for i in range(N):
        occupied, free = np.zeros((M, M), bool), np.zeros((M, M), bool)
        for k in range(K):
            if positions[i, k] < 0:
                continue
            r0, c0 = divmod(int(positions[i, k]), M)
            origin = np.array([r0 + 0.5, c0 + 0.5]) + (offsets[i, k] if offsets is not None else 0.0)
            turn = float(turns[i, k]) if turns is not None else 0.0
            cos, sin = math.cos(turn), math.sin(turn)
            rr, cc = np.floor(origin).astype(int)
            if 0 <= rr < M and 0 <= cc < M:
                free[rr, cc] = True
            for h, (dr, dc) in enumerate(HEADINGS):
                true_fwd, true_side = np.array([dr, dc], float), np.array([dc, -dr], float)
                fwd, side = cos * true_fwd + sin * true_side, cos * true_side - sin * true_fwd
                for w in range(W):
                    length = z[i, k, h, w]
                    direction = fwd + lateral[w] * side
                    steps = max(1, int(np.ceil(length * np.linalg.norm(direction) * 2)))
                    for t in np.linspace(0, 1, steps, endpoint=False)[1:]:
                        rr, cc = np.floor(origin + t * length * direction).astype(int)
                        if 0 <= rr < M and 0 <= cc < M:
                            free[rr, cc] = True
                    if hits is not None and not hits[i, k, h, w]:
                        continue
                    end = length if ends is None else ends[i, k, h, w]
                    inner = origin + end * direction + 0.05 * direction / np.linalg.norm(direction)
                    rr, cc = np.floor(inner).astype(int)
                    if 0 <= rr < M and 0 <= cc < M:
                        occupied[rr, cc] = True
        out[i][occupied] = 1.0
        out[i][free] = 0.0
    return out


@pytest.mark.parametrize("handicap", ["none", "pose", "hits"])
def test_vectorised_ray_casting_equals_casting_ray_by_ray(handicap):
    from spt.models.mapper import cast_rays
    rng = np.random.default_rng(3)
    N, K, W, M = 3, 5, 8, 11
    z = rng.uniform(0.2, 9.0, (N, K, 4, W))
    positions = rng.integers(0, M * M, (N, K))
    positions[0, 1] = -1  # a position without a view
    kw = {}
    if handicap == "pose":
        kw = dict(offsets=rng.normal(0, 0.3, (N, K, 2)), turns=rng.normal(0, 0.1, (N, K)))
    if handicap == "hits":
        kw = dict(hits=rng.random((N, K, 4, W)) < 0.6, ends=z * rng.uniform(0.8, 1.0, z.shape))
    fast = cast_rays(z, positions, M, 90.0, **kw)
    slow = _cast_rays_one_by_one(z, positions, M, 90.0, **kw)
    assert np.array_equal(fast, slow) and (fast == 0.0).any() and (fast == 0.5).any()


def test_the_budget_levers_are_read_on_validation_then_scored_against_the_heuristic():
    import pandas as pd
    from spt.report.collapse import budget_lever_md
    chosen = {"validation hard-cell %": 40.0}

    def frame(vals, tests):
        return pd.DataFrame([{"point": f"planning loss, flattened, init 0.25, {k}", "supervision": "planning",
                              "validation hard-cell %": v, "validation obstacle IoU %": 10.0, "test action %": t}
                             for (k, v), t in zip(vals.items(), tests)])
    text = budget_lever_md(frame({"2x epochs": 45.0, "4x epochs": 50.0}, [97.0, 98.5]), chosen, 97.7)
    assert "2x epochs 45.00 %, 4x epochs 50.00 %" in text and "The best on validation (4x epochs) scores 98.50 %" in text
    assert "above the obstacle-blind heuristic's 97.70 %" in text
    text = budget_lever_md(frame({"2x epochs": 45.0, "4x epochs": 50.0}, [99.0, 97.0]), chosen, 97.7)
    assert "(4x epochs) scores 97.00 %" in text and "does not make it learn" in text  # validation chose, not test
    assert "None improves" in budget_lever_md(frame({"2x epochs": 39.0}, [99.0]), chosen, 97.7)
    partial = pd.concat([frame({"2x epochs": 45.0}, [97.0]), frame({"4x epochs": "not run"}, ["not run"])])
    assert budget_lever_md(partial, chosen, 97.7).endswith("1 of its 2 points are not run yet.")


def test_the_chapter_reads_the_longer_regime_sweep_once_every_planning_loss_seed_of_it_is_stored():
    from spt.report.regimes import REGIME_SWEEPS, regime_points, regime_sweep
    longer, first = REGIME_SWEEPS
    planning = {c.run_name for label, cfgs in regime_points("cpu", longer) if label.startswith("planning loss")
                for c in cfgs}
    assert len(planning) == 39  # 13 handicaps x 3 seeds

    def Store(names):  # complete runs of exactly these names
        return FakeStore(lambda cfg: (0.0, 0.0) if cfg.run_name in names else None)
    assert regime_sweep("cpu", Store(set())) == first
    assert regime_sweep("cpu", Store(planning - {sorted(planning)[0]})) == first  # one seed short
    assert regime_sweep("cpu", Store(planning)) == longer  # the map-supervised points need not be there yet


def test_regime_points_read_in_handicap_and_strength_order_whatever_order_the_sweep_trains_in():
    from types import SimpleNamespace

    from spt.report.regimes import mapper_kind, regime_order
    def cfg(depth=0.0, pose=0.0, heading=0.0, views=24, inputs="rgbd", loss="planning"):
        return SimpleNamespace(depth_noise=depth, pose_noise=pose, heading_noise=heading, views_per_map=views,
                               mapper_inputs=inputs, mapper_loss=loss)
    trained = [("map, none", cfg(loss="map")), ("depth 1", cfg(depth=1.0)), ("rgb", cfg(inputs="rgb")),
               ("8 views", cfg(views=8)), ("pose 0.25 5", cfg(pose=0.25, heading=5)), ("depth 0.25", cfg(depth=0.25)),
               ("pose 0 5", cfg(heading=5)), ("pose 0.1 0", cfg(pose=0.1)), ("none", cfg())]
    read = [label for label, c in sorted(trained, key=lambda p: regime_order(p[1]))]
    assert read == ["none", "depth 0.25", "depth 1", "pose 0.1 0", "pose 0 5", "pose 0.25 5", "8 views", "rgb",
                    "map, none"]
    assert mapper_kind(cfg()) == "planning loss" and mapper_kind(cfg(loss="map")) == "map supervision"


def test_the_regime_budget_names_its_epochs_and_which_budget_it_is():
    from spt.report.regimes import REGIME_SWEEPS, regime_budget_md
    assert regime_budget_md(REGIME_SWEEPS[-1], "smoke").startswith("1 epoch over ")  # smoke's mapper budget
    assert regime_budget_md(REGIME_SWEEPS[0], "cpu").startswith("16 epochs over 2,000 maps with views (the budget")


def test_the_figure_reads_each_kinds_no_handicap_point_of_the_regime_sweep():
    from spt.report.regimes import REGIME_SWEEPS, regime_of, unhandicapped
    for loss in ("planning", "map"):
        cfg = unhandicapped("cpu", REGIME_SWEEPS[0], loss, seed=1)
        assert cfg.mapper_loss == loss and cfg.seed == 1 and regime_of(cfg) == ("none", "—") and cfg.epochs == 16
    assert unhandicapped("cpu", REGIME_SWEEPS[0], "sparse") is None  # the regime sweep trains no such kind


def test_verify_re_scores_a_stored_mapper_and_catches_a_tampered_checkpoint(tmp_data):
    import torch
    from spt.runs.verify import verify_run
    from spt.store import RunStore
    _, cfg = tiny_mapper(mapper_loss="planning", depth_noise=0.5)  # a handicap: its scoring draw is fixed too
    rec = train(cfg, progress=False, wandb_mode="disabled")
    rows = verify_run(rec["name"])
    assert all(r["agrees"] for r in rows), [r for r in rows if not r["agrees"]]
    assert {"action_accuracy", "obstacle_iou", "map_accuracy", "test split sha256"} <= {r["metric"] for r in rows}
    path = RunStore().checkpoint(rec["name"])
    ckpt = torch.load(path, weights_only=True)
    for tensor in ckpt["state_dict"].values():
        if tensor.is_floating_point():
            tensor.add_(0.5)
    torch.save(ckpt, path)
    assert not all(r["agrees"] for r in verify_run(rec["name"]))
