"""The mapper of Claim 3: first-person views at a few positions -> an obstacle map -> a frozen SPT -> distances.

Each sampled position's four views (RGB-D, absolute headings up/right/down/left) are encoded by a
small CNN shared by all views; their features predict the obstacle logits of the (2R+1)^2 cells
around the position, and the map is the mean of every patch that covers a cell (a learned prior where
none does). The positions are a random subset of the free cells, so where views exist does not give
the map away. The classical baseline projects the same depth views into an occupancy grid.
"""
from __future__ import annotations

import math

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

from spt.data.labels import distance_labels
from spt.data.sim.base import HEADINGS

MAPPER_INPUTS = ("rgbd", "rgb", "depth")


class ViewEncoder(nn.Module):
    """One view ``(C, H, W)`` -> a feature vector: three stride-2 convolutions, then the mean over the image
    (``pool="mean"``) or the whole last feature map (``"flatten"``: where in the view each feature is)."""

    def __init__(self, channels: int, width: int = 32, pool: str = "mean", image_size: int = 16):
        super().__init__()
        self.net = nn.Sequential(nn.Conv2d(channels, width // 2, 3, 2, 1), nn.ReLU(),
                                 nn.Conv2d(width // 2, width, 3, 2, 1), nn.ReLU(),
                                 nn.Conv2d(width, width, 3, 2, 1), nn.ReLU())
        side = -(-image_size // 8)  # three stride-2 convolutions with padding 1
        self.pool = pool
        self.out_features = width if pool == "mean" else width * side * side

    def forward(self, x):
        y = self.net(x)
        return y.mean(dim=(2, 3)) if self.pool == "mean" else y.flatten(1)


class Mapper(nn.Module):
    """Views at K positions of a map -> obstacle logits ``(B, M, M)``."""

    def __init__(self, map_size: int, inputs: str = "rgbd", radius: int = 4, width: int = 32, init_prob: float = 0.0,
                 pool: str = "mean", image_size: int = 16):
        super().__init__()
        if inputs not in MAPPER_INPUTS:
            raise ValueError(f"unknown mapper inputs {inputs!r}; choose one of {', '.join(MAPPER_INPUTS)}")
        self.map_size, self.inputs, self.radius = map_size, inputs, radius
        channels = {"rgbd": 4, "rgb": 3, "depth": 1}[inputs]
        self.encoder = ViewEncoder(channels, width, pool, image_size)
        side = 2 * radius + 1
        self.head = nn.Sequential(nn.Linear(4 * self.encoder.out_features, 128), nn.ReLU(), nn.Linear(128, side * side))
        self.prior = nn.Parameter(torch.tensor(-2.0))  # logit of a cell no patch covers
        if init_prob > 0:  # start every cell at init_prob: the patch head's output small around its logit
            logit = math.log(init_prob / (1 - init_prob))
            with torch.no_grad():
                self.head[-1].weight.mul_(0.1)
                self.head[-1].bias.fill_(logit)
                self.prior.fill_(logit)

    def view_channels(self, rgb: torch.Tensor, depth: torch.Tensor) -> torch.Tensor:
        """uint8 views ``(..., H, W, 3)`` and ``(..., H, W)`` -> float ``(..., C, H, W)`` in [0, 1]."""
        parts = []
        if self.inputs in ("rgbd", "rgb"):
            parts.append(rgb.permute(*range(rgb.dim() - 3), -1, -3, -2).float() / 255.0)
        if self.inputs in ("rgbd", "depth"):
            parts.append(depth.unsqueeze(-3).float() / 255.0)
        return torch.cat(parts, dim=-3)

    def forward(self, rgb, depth, positions, offsets=None, turns=None):
        """``rgb`` ``(B, K, 4, H, W, 3)``, ``depth`` ``(B, K, 4, H, W)`` uint8; ``positions`` ``(B, K)`` flat
        cell indices (-1 = padding) -> obstacle logits ``(B, M, M)``. ``offsets`` ``(B, K, 2)`` (cells) and ``turns``
        ``(B, K)`` (radians) are the believed pose's error (``spt.data.handicaps``): each patch is laid where the
        agent believes it stood, turned the way it believes it looked."""
        B, K = positions.shape
        M, side = self.map_size, 2 * self.radius + 1
        x = self.view_channels(rgb, depth)
        feats = self.encoder(x.reshape(B * K * 4, *x.shape[-3:])).reshape(B, K, -1)
        patches = self.head(feats)                                   # (B, K, side^2)
        ok = (positions >= 0).float()
        weight = ok[..., None].expand(-1, -1, side * side)
        if offsets is not None and (bool(offsets.abs().max() > 0) or bool(turns.abs().max() > 0)):
            positions, patches, weight = self._believed(positions, patches, weight, offsets, turns)
        canvas = patches.new_zeros(B, side * side, M * M)
        count = patches.new_zeros(B, side * side, M * M)
        idx = positions.clamp(min=0)[:, None, :].expand(-1, side * side, -1)
        canvas.scatter_add_(2, idx, (patches * weight).transpose(1, 2))
        count.scatter_add_(2, idx, weight.transpose(1, 2).contiguous())
        # fold places the patch centred on each cell and sums where patches overlap
        total = F.fold(canvas, (M, M), side, padding=self.radius)[:, 0]
        n = F.fold(count, (M, M), side, padding=self.radius)[:, 0]
        return torch.where(n > 0, total / n.clamp(min=1e-6), self.prior.expand_as(total))

    def _believed(self, positions, patches, weight, offsets, turns):
        """Each patch resampled (bilinear) onto the cells around the believed position: the cell holding the
        believed centre, and the patch turned by the believed heading's error about it."""
        B, K = positions.shape
        M, R, side = self.map_size, self.radius, 2 * self.radius + 1
        p = positions.clamp(min=0)
        centre = torch.stack([p // M, p % M], -1).float() + 0.5 + offsets          # believed (row, col)
        cell = centre.floor().clamp(0, M - 1)
        d = centre - (cell + 0.5)                                                 # the centre within its cell
        grid_r, grid_c = torch.meshgrid(torch.arange(-R, R + 1.0), torch.arange(-R, R + 1.0), indexing="ij")
        rel = torch.stack([grid_r, grid_c], -1).to(patches)[None, None] - d[:, :, None, None, :]
        cos, sin = torch.cos(-turns)[..., None, None], torch.sin(-turns)[..., None, None]
        # turn(v) = cos v + sin perp(v), perp((r, c)) = (c, -r): the camera's right of a heading (as classical mapping)
        u_r = cos * rel[..., 0] + sin * rel[..., 1]
        u_c = cos * rel[..., 1] - sin * rel[..., 0]
        grid = torch.stack([u_c, u_r], -1).reshape(B * K, side, side, 2) / R        # (x = col, y = row) in [-1, 1]
        stacked = torch.stack([patches, weight], 2).reshape(B * K, 2, side, side)
        sampled = F.grid_sample(stacked, grid, mode="bilinear", padding_mode="zeros", align_corners=True)
        sampled = sampled.reshape(B, K, 2, side * side)
        w = sampled[:, :, 1]
        value = torch.where(w > 0, sampled[:, :, 0] / w.clamp(min=1e-6), torch.zeros_like(w))
        believed = (cell[..., 0] * M + cell[..., 1]).long()
        return torch.where(positions >= 0, believed, positions), value, w


def sample_positions(valid: np.ndarray, k: int, rng: np.random.Generator) -> np.ndarray:
    """``(N, k)`` flat indices of k distinct free cells per map (-1 padding where a map has fewer)."""
    N = len(valid)
    flat = valid.reshape(N, -1)
    out = np.full((N, k), -1, np.int64)
    for i in range(N):
        free = np.flatnonzero(flat[i])
        pick = rng.choice(free, size=min(k, len(free)), replace=False)
        out[i, :len(pick)] = pick
    return out


def gather_views(rgb: np.ndarray, depth: np.ndarray, positions: np.ndarray):
    """The views at ``positions`` ``(N, K)`` of observation arrays ``(N, M, M, 4, ...)`` -> ``(N, K, 4, ...)``."""
    N, K = positions.shape
    M = rgb.shape[1]
    rows = np.arange(N)[:, None]
    p = np.maximum(positions, 0)
    r, c = p // M, p % M
    g_rgb, g_depth = rgb[rows, r, c], depth[rows, r, c]
    g_rgb[positions < 0] = 0
    g_depth[positions < 0] = 0
    return g_rgb, g_depth


def planner_input(obstacle_prob: torch.Tensor, goals: torch.Tensor) -> torch.Tensor:
    """The SPT's two input channels from a soft obstacle map ``(B, M, M)`` and flat goals ``(B,)``."""
    B, M, _ = obstacle_prob.shape
    goal = torch.zeros(B, M * M, device=obstacle_prob.device)
    goal[torch.arange(B), goals] = 1.0
    return torch.stack([obstacle_prob, goal.view(B, M, M)], dim=1)


def map_scores(prob: np.ndarray, obstacles: np.ndarray) -> dict:
    """Map accuracy (all cells) and IoU of the obstacle cells, thresholding probabilities at 0.5."""
    pred, true = prob > 0.5, obstacles.astype(bool)
    inter, union = (pred & true).sum(), (pred | true).sum()
    return dict(map_accuracy=float(100.0 * (pred == true).mean()),  # plain floats: they go into state.pt, which
                obstacle_iou=float(100.0 * inter / union) if union else 100.0)  # is read with weights_only


# Bumped when classical mapping changes what it returns, so cached baseline scores are recomputed
# (2: rays through pixel corners, as the renderer samples them; 1 cast them through pixel centres, half a pixel
# off, which let rays that grazed an obstacle mark it free).
PROJECTION_VERSION = 2


def project_depth(depth_cells: np.ndarray, positions: np.ndarray, map_size: int, fov_degrees: float,
                  rows: slice | None = None, offsets: np.ndarray | None = None,
                  turns: np.ndarray | None = None) -> np.ndarray:
    """Classical mapping: cast each view's middle-row depths into an occupancy grid.

    ``depth_cells`` ``(N, K, 4, H, W)`` z-depths in cells at ``positions`` ``(N, K)``. Along every pixel
    column's ray, cells before the hit are seen free and the hit cell occupied (free wins, as each free
    cell was seen through). ``offsets`` ``(N, K, 2)`` and ``turns`` ``(N, K)`` are the believed pose's error
    (``spt.data.handicaps``): rays start where the agent believes it stood, turned as it believes it looked.
    Returns ``(N, M, M)``: 1 occupied, 0 free, 0.5 never seen."""
    H = depth_cells.shape[-2]
    mid = depth_cells[..., H // 2 - 1:H // 2 + 1, :].min(axis=-2) if rows is None else depth_cells[..., rows, :].min(-2)
    return cast_rays(mid, positions, map_size, fov_degrees, offsets, turns)


def cast_rays(z: np.ndarray, positions: np.ndarray, map_size: int, fov_degrees: float, offsets=None, turns=None,
              hits: np.ndarray | None = None, ends: np.ndarray | None = None) -> np.ndarray:
    """The occupancy grid of rays of length ``z`` ``(N, K, 4, W)`` (cells, one per pixel column) from ``positions``:
    cells before each ray's end free, and where ``hits`` (default: every ray) says the ray ended on a surface, the
    cell just past ``ends`` (default ``z``) occupied. See ``project_depth``. Every ray of a map at once: each is
    sampled at ``j / steps`` of its length (``j = 1 .. steps - 1``, ``steps`` two per cell it spans), as
    ``tests/test_mapper.py``'s ray-by-ray reference does."""
    N, K, _, W = z.shape
    M = map_size
    out = np.full((N, M, M), 0.5)
    half = math.tan(math.radians(fov_degrees) / 2)
    lateral = (np.arange(W) / W * 2 - 1) * half  # tan of each column's ray angle (the renderer samples pixel corners)
    true_fwd = np.array(HEADINGS, float)                               # (4, 2) in (row, col)
    true_side = np.stack([true_fwd[:, 1], -true_fwd[:, 0]], 1)          # the camera's right
    for i in range(N):
        seen = positions[i] >= 0
        if not seen.any():
            continue
        pos = positions[i][seen].astype(int)
        origin = np.stack([pos // M + 0.5, pos % M + 0.5], 1) + (offsets[i][seen] if offsets is not None else 0.0)
        turn = turns[i][seen].astype(float) if turns is not None else np.zeros(len(pos))
        cos, sin = np.cos(turn)[:, None, None], np.sin(turn)[:, None, None]
        fwd, side = cos * true_fwd + sin * true_side, cos * true_side - sin * true_fwd   # (V, 4, 2)
        direction = fwd[:, :, None] + lateral[None, None, :, None] * side[:, :, None]    # (V, 4, W, 2)
        length = z[i][seen]                                                            # (V, 4, W)
        norm = np.sqrt((direction ** 2).sum(-1))
        steps = np.maximum(1, np.ceil(length * norm * 2).astype(int))
        j = np.arange(1, steps.max())
        t = j * (1.0 / steps[..., None])                                               # (V, 4, W, S)
        inside = j < steps[..., None]
        points = (t * length[..., None])[..., None] * direction[..., None, :] + origin[:, None, None, None]
        free = np.zeros((M, M), bool)
        _mark(free, np.floor(origin).astype(int))                       # where it believes it stood
        _mark(free, np.floor(points[inside]).astype(int))
        occupied = np.zeros((M, M), bool)
        end = length if ends is None else ends[i][seen]
        inner = origin[:, None, None] + end[..., None] * direction + 0.05 * direction / norm[..., None]
        ended = np.ones(length.shape, bool) if hits is None else hits[i][seen]
        _mark(occupied, np.floor(inner[ended]).astype(int))
        out[i][occupied] = 1.0
        out[i][free] = 0.0
    return out


def _mark(grid: np.ndarray, cells: np.ndarray) -> None:
    """Set ``grid`` at the (row, col) ``cells`` ``(n, 2)`` that fall inside it."""
    M = grid.shape[0]
    ok = (cells >= 0).all(1) & (cells < M).all(1)
    grid[cells[ok, 0], cells[ok, 1]] = True


def floor_depth(rgb: np.ndarray, fov_degrees: float, camera_height: float, tolerance: int = 8):
    """Classical mapping without depth: in each pixel column, where the floor's colour ends. The floor's colour is a
    map's bottom-row colour (the bottom row sees the floor inside the camera's own cell); scanning up from the
    bottom, the first pixel of another colour is the base of an obstacle or wall, and on the ground plane a row
    gives a distance (``camera_height`` over the tangent of the row's angle below the horizon, rows sampled at their
    lower edge as the renderer does). The base lies between the last floor row's distance and the next row's: the
    ray is free as far as the first and its surface half-way. Returns ``(z, hits, ends)`` ``(N, K, 4, W)`` for
    ``cast_rays``: where the floor reaches the horizon, free as far as the last floor row, no surface seen.

    ``rgb`` ``(N, K, 4, H, W, 3)`` uint8, the views at each map's K positions."""
    N, K, _, H, W, _ = rgb.shape
    half = math.tan(math.radians(fov_degrees) / 2)
    rows = np.arange(H)
    below = ((rows + 1) / H * 2 - 1) * half                # tan of the angle below the horizon of each row's sample
    ground = np.where(below > 0, camera_height / np.where(below > 0, below, 1), np.inf)
    colour = np.median(rgb[:, :, :, -1].reshape(N, -1, 3), axis=1)                # (N, 3) each map's floor
    floor = (np.abs(rgb.astype(np.int16) - colour[:, None, None, None, None]).max(-1) <= tolerance)  # (N,K,4,H,W)
    visible = [y for y in range(H - 1, -1, -1) if below[y] > 0]               # bottom up to the horizon
    z, ends = np.zeros((N, K, 4, W)), np.zeros((N, K, 4, W))
    hits = np.zeros((N, K, 4, W), bool)
    for idx in np.ndindex(N, K, 4, W):
        i, k, h, w = idx
        column = floor[i, k, h, :, w]
        last = None
        for y in visible:
            if not column[y]:
                break
            last = y
        else:  # floor up to the horizon: free as far as the last floor row, no surface seen
            z[idx] = ground[last] if last is not None else 0.0
            continue
        near = ground[last] if last is not None else 0.0
        far = ground[y] if np.isfinite(ground[y]) else 2 * near
        z[idx], ends[idx], hits[idx] = near, (near + far) / 2, True
    return z, hits, ends


def plan_on_map(estimated: np.ndarray, goals: np.ndarray, unknown_free: bool = True) -> np.ndarray:
    """Exact shortest paths on an estimated map (unknown cells free when ``unknown_free``): distances
    ``(N, M, M)`` with +inf where the estimate blocks a cell or cuts it off from the goal."""
    blocked = estimated > 0.5 if unknown_free else estimated >= 0.5
    blocked = blocked.copy()
    blocked.reshape(len(goals), -1)[np.arange(len(goals)), goals] = False  # the goal is known to be free
    lab = distance_labels(blocked, goals).astype(np.float32)
    lab[lab < 0] = np.inf
    return lab
