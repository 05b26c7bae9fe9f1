"""Training the mapper through a frozen SPT: the run store's loop with the mapper's data, step and scores."""
from __future__ import annotations

import numpy as np
import torch
import torch.nn.functional as F

from spt.errors import SPTError
from spt.models.inference import load_run_model
from spt.models.mapper import gather_views, map_scores, planner_input, sample_positions
from spt.evaluation.metrics import evaluate
from spt.data.observations import load_or_render
from spt.store import RunStore, data_dir
from spt.data.sim import Camera
from spt.training.loop import Run
from spt.training.objectives import lr_at
from spt.data.labels import ACTIONS
from spt.data.handicaps import Handicap, Observed, observe

# Fixed view positions for scoring: the same for every mapper run of a split.
EVAL_POSITIONS_SEED = 12345


def scoring_observation(views, positions: np.ndarray, handicap: Handicap) -> Observed:
    """The handicapped observation a split is scored on: drawn once from a fixed seed, so every mapper run and
    classical mapping under the same handicap meet the same noisy depth and believed poses."""
    _, depth = gather_views(views.rgb, views.depth, positions)
    return observe(depth, positions, views.far, handicap, np.random.default_rng(EVAL_POSITIONS_SEED + 1))


def path_cells(labels: np.ndarray, goals: np.ndarray, paths: int, rng: np.random.Generator) -> np.ndarray:
    """``(N, M, M)`` bool: the cells of ``paths`` optimal paths per map, each from a random reachable start."""
    N, M, _ = labels.shape
    out = np.zeros(labels.shape, bool)
    for i in range(N):
        starts = np.flatnonzero(labels[i].ravel() >= 1)
        if not len(starts):
            continue
        for s in rng.choice(starts, size=min(paths, len(starts)), replace=False):
            r, c = divmod(int(s), M)
            while labels[i, r, c] > 0:
                out[i, r, c] = True
                for dr, dc in ACTIONS:  # the first neighbour one step closer (the optimal policy)
                    rr, cc = r + dr, c + dc
                    if 0 <= rr < M and 0 <= cc < M and labels[i, rr, cc] == labels[i, r, c] - 1:
                        r, c = rr, cc
                        break
            out[i, r, c] = True  # the goal
    return out


def frozen_planner(cfg, device):
    """The SPT run ``cfg.planner_run`` names, loaded and frozen: what a mapper plans through."""
    try:
        planner = load_run_model(RunStore().resolve(cfg.planner_run), device)
    except SPTError as e:
        raise SPTError(f"the mapper plans with run {cfg.planner_run}, which is not usable: {e}") from None
    for q in planner.parameters():
        q.requires_grad_(False)
    return planner


def mapper_loss(cfg, logits, dist, obstacles, labels, goals, rng) -> torch.Tensor:
    """The run's own supervision: the true map (``map``), or the planner's distances against dense, sparse
    (cells of a few optimal paths) or noisy labels."""
    device = logits.device
    if cfg.mapper_loss == "map":  # the upper bound: supervised on the true map
        return F.binary_cross_entropy_with_logits(logits, torch.from_numpy(obstacles).float().to(device))
    lab = torch.from_numpy(labels.astype(np.float32)).to(device)
    mask = lab >= 0
    if cfg.mapper_loss == "sparse":
        mask &= torch.from_numpy(path_cells(labels, goals, cfg.sparse_paths, rng)).to(device)
    if cfg.mapper_loss == "noisy":
        lab = lab + torch.from_numpy(rng.normal(0, cfg.label_noise, labels.shape).astype(np.float32)).to(device)
    return ((dist - lab) ** 2)[mask].mean()


def mapper_forward(model, planner, device, rgb, observed: Observed, positions, goals):
    """Obstacle logits and the frozen planner's distances for maps with gathered views ``rgb`` at ``positions`` under
    their handicapped observation, and flat ``goals``."""
    t = lambda a: torch.from_numpy(a).to(device)
    logits = model(t(rgb), t(observed.depth), t(positions), t(observed.offsets), t(observed.turns))
    return logits, planner(planner_input(torch.sigmoid(logits), t(goals.astype(np.int64))))


def score_views(cfg, model, planner, device, views, positions, observed: Observed, intervals: bool = False):
    """``(loss, metrics)`` of a mapper on one split's ``views`` seen from ``positions``: the planning metrics of the
    planner's distances, map accuracy / IoU, and the run's own loss (a sparse or noisy run is not chosen on dense,
    clean validation targets)."""
    maps = views.maps
    was = model.training
    model.eval()
    logits, dists, loss_sum = [], [], 0.0
    rng = np.random.default_rng(EVAL_POSITIONS_SEED + 2)  # the sparse and noisy losses' own draws
    with torch.no_grad():
        for s in range(0, len(views), 32):
            idx = np.arange(s, min(s + 32, len(views)))
            part = Observed(observed.depth[idx], observed.offsets[idx], observed.turns[idx])
            rgb, _ = gather_views(views.rgb[idx], views.depth[idx], positions[idx])
            lg, d = mapper_forward(model, planner, device, rgb, part, positions[idx], maps.goals[idx])
            loss = mapper_loss(cfg, lg, d, maps.obstacles[idx], maps.labels[idx], maps.goals[idx], rng)
            loss_sum += float(loss) * len(idx)
            logits.append(lg.cpu().numpy())
            dists.append(d.cpu().numpy())
    model.train(was)
    prob = torch.sigmoid(torch.from_numpy(np.concatenate(logits))).numpy()  # no overflow warning at large logits
    metrics = evaluate(np.concatenate(dists), maps.labels, maps.goals, maps.wrap, intervals=intervals)
    metrics.update(map_scores(prob, maps.obstacles))
    return loss_sum / len(views), metrics


def scoring_positions(views, cfg) -> np.ndarray:
    """The fixed view positions a split is scored from (the same for every mapper run of that split)."""
    return sample_positions(views.valid, cfg.views_per_map, np.random.default_rng(EVAL_POSITIONS_SEED))


class MapperRun(Run):
    """``model=mapper``: views at ``views_per_map`` positions -> obstacle map -> frozen SPT -> distances."""

    VAL_METRICS = ("action_accuracy", "hard_action_accuracy", "pct_opt", "map_accuracy", "obstacle_iou")

    def setup(self):
        super().setup()  # map splits capped by train_maps / val_maps, the Mapper and its optimiser
        cfg = self.cfg
        if cfg.test_maps:
            self.test_set = self.test_set.subset(slice(0, cfg.test_maps))
        camera = Camera(image_size=cfg.image_size)
        root = data_dir() / "observations"
        self.views = {name: load_or_render(split, len(split), camera, root=root, progress=self.show)
                      for name, split in (("train", self.train_set), ("val", self.val_set), ("test", self.test_set))}
        self.planner = frozen_planner(cfg, self.device)
        self.base["planner_run"] = cfg.planner_run
        self.base["observations"] = {k: dict(v.manifest) for k, v in self.views.items()}
        self.eval_positions = {k: scoring_positions(v, cfg) for k, v in self.views.items()}
        self.handicap = Handicap.of(cfg)
        self.eval_observed = {k: scoring_observation(v, self.eval_positions[k], self.handicap)
                              for k, v in self.views.items() if k != "train"}

    def step(self, step: int, order: np.ndarray, budget_used: float | None = None) -> torch.Tensor:
        cfg = self.cfg
        k = step % self.steps_per_epoch
        idx = np.sort(order[k * cfg.batch_size:(k + 1) * cfg.batch_size])
        rng = np.random.default_rng([cfg.seed, 7, step])  # depends on (seed, step) only: resuming repeats it
        views = self.views["train"]
        positions = sample_positions(views.valid[idx], cfg.views_per_map, rng)
        for group in self.opt.param_groups:
            group["lr"] = lr_at(cfg, step, self.steps_per_epoch, budget_used)
        rgb, depth = gather_views(views.rgb[idx], views.depth[idx], positions)
        observed = observe(depth, positions, views.far, self.handicap, rng)
        maps = views.maps
        logits, dist = mapper_forward(self.model, self.planner, self.device, rgb, observed, positions, maps.goals[idx])
        loss = mapper_loss(cfg, logits, dist, maps.obstacles[idx], maps.labels[idx], maps.goals[idx], rng)
        if not torch.isfinite(loss):
            return loss
        self.opt.zero_grad(set_to_none=True)
        loss.backward()
        if cfg.grad_clip > 0:
            torch.nn.utils.clip_grad_norm_(self.model.parameters(), cfg.grad_clip)
        self.opt.step()
        return loss

    def evaluate(self, split, intervals: bool = False):
        """``score_views`` on ``split``'s views from its fixed scoring positions."""
        name = "val" if split is self.val_set else "test" if split is self.test_set else "train"
        views, positions = self.views[name], self.eval_positions[name]
        observed = self.eval_observed.get(name) or scoring_observation(views, positions, self.handicap)
        return score_views(self.cfg, self.model, self.planner, self.device, views, positions, observed, intervals)


def rescore_mapper(cfg, folder, test, device: str = "cpu", progress: bool = False):
    """A stored mapper run's test score from its ``best.pt`` on ``test`` (its config's test split; what ``spt verify``
    compares with ``run.json``): the same views, fixed scoring positions and frozen planner the run was scored with,
    without its training set-up (no training views are rendered). Returns ``(test loss, metrics)`` as
    ``MapperRun.evaluate`` does."""
    device = torch.device(device)
    test = test.subset(slice(0, cfg.test_maps)) if cfg.test_maps else test
    views = load_or_render(test, len(test), Camera(image_size=cfg.image_size),
                           root=data_dir() / "observations", progress=progress)
    positions = scoring_positions(views, cfg)
    observed = scoring_observation(views, positions, Handicap.of(cfg))
    return score_views(cfg, load_run_model(folder, device), frozen_planner(cfg, device), device,
                       views, positions, observed)
