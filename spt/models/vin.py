"""Value Iteration Network (Tamar et al. 2016), as configured in the GPPN code base.

A 3x3 convolution to ``hidden`` channels and a 1x1 convolution give a reward map; K iterations of an
FxF convolution over [reward, value] to ``q_channels`` Q-maps, max over them, give the value map; a
1x1 convolution of the last Q-maps gives four action scores per cell (up, right, down, left).
On manipulation maps every convolution pads circularly, so the planner sees the torus.

``forward`` computes the same function as ``forward_reference`` (the GPPN code's, layer by layer). With many Q-maps
(``PRODUCT_FROM_Q`` or more) it does not materialise them at every iteration: each value update is one product of
the cells' FxF patches of [reward, value] with the Q weights, row block by row block, and its max
(``_MaxOfLinear``); its gradient flows only through each cell's maximising Q-map, so the backward costs as much as
one patch, not the Q-maps. With few, the convolutions are faster (the patches' copies cost more than they save).
"""
from __future__ import annotations

import torch
import torch.nn as nn
import torch.nn.functional as F


PRODUCT_FROM_Q = 32  # measured: 1.3x faster at 40 Q-maps, 4.5x at 600; 0.6x at 10 (spt bench planners)


def iterations_for(map_size: int) -> int:
    """K = 2M: the GPPN authors' best settings use K=30 at M=15 and K=56 at M=28."""
    return 2 * map_size


def pad(x: torch.Tensor, k: int, wrap: bool) -> torch.Tensor:
    p = k // 2
    return F.pad(x, (p, p, p, p), mode="circular" if wrap else "constant")


class _MaxOfLinear(torch.autograd.Function):
    """``v[n] = max_q p[n] . w[q]`` for patches ``p`` (N, D) and weights ``w`` (Q, D), in row blocks whose (rows, Q)
    scores stay in cache. Backward through the maximising ``q`` of each row (as ``torch.max`` routes it):
    ``dp[n] = dv[n] w[q_n]`` and ``dw[q] = sum over rows maximised by q of dv[n] p[n]``."""

    @staticmethod
    def forward(ctx, p, w):
        N, Q = p.shape[0], w.shape[0]
        rows = max(64, (1 << 16) // Q)  # 256 KB of scores a block
        v, idx = torch.empty(N, dtype=p.dtype), torch.empty(N, dtype=torch.long)
        wt, buf = w.t(), torch.empty(min(rows, N), Q, dtype=p.dtype)
        for s in range(0, N, rows):
            e = min(N, s + rows)
            torch.max(torch.mm(p[s:e], wt, out=buf[:e - s]), 1, out=(v[s:e], idx[s:e]))
        ctx.save_for_backward(p, w, idx)
        return v

    @staticmethod
    def backward(ctx, dv):
        p, w, idx = ctx.saved_tensors
        dv = dv[:, None]
        return dv * w[idx], torch.zeros_like(w).index_add_(0, idx, dv * p)


def _patches(x: torch.Tensor, k: int, wrap: bool) -> torch.Tensor:
    """(B, C, M, M) -> (B*M*M, C*k*k): each cell's padded k x k neighbourhood, in a convolution weight's order."""
    B, C, M = x.shape[0], x.shape[1], x.shape[-1]
    return F.unfold(pad(x, k, wrap), k).transpose(1, 2).reshape(B * M * M, C * k * k)


class VIN(nn.Module):
    output = "actions"

    def __init__(self, map_size: int, hidden: int = 150, iterations: int = 0, kernel: int = 0,
                 q_channels: int = 600, wrap: bool = False):
        super().__init__()
        self.map_size, self.wrap = map_size, wrap
        self.iterations = iterations or iterations_for(map_size)
        self.kernel = kernel or 3  # the GPPN authors' best VIN kernel at M=15 (100k) and M=28
        if self.kernel % 2 == 0:
            raise ValueError("kernel must be odd")
        self.h = nn.Conv2d(2, hidden, 3, bias=True)
        self.r = nn.Conv2d(hidden, 1, 1, bias=False)
        self.q = nn.Conv2d(1, q_channels, self.kernel, bias=False)
        self.w = nn.Parameter(torch.zeros(q_channels, 1, self.kernel, self.kernel))
        self.policy = nn.Conv2d(q_channels, 4, 1, bias=False)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """``forward_reference``'s function, each value update as ``_MaxOfLinear`` of the cells' patches."""
        if self.w.shape[0] < PRODUCT_FROM_Q:
            return self.forward_reference(x)
        B, M, k = x.shape[0], self.map_size, self.kernel
        r = self.r(self.h(pad(x, 3, self.wrap)))
        v = _MaxOfLinear.apply(_patches(r, k, self.wrap), self.q.weight.flatten(1)).view(B, 1, M, M)
        weight = torch.cat([self.q.weight, self.w], dim=1)
        flat = weight.flatten(1)
        for _ in range(self.iterations - 1):
            v = _MaxOfLinear.apply(_patches(torch.cat([r, v], 1), k, self.wrap), flat).view(B, 1, M, M)
        q = F.conv2d(pad(torch.cat([r, v], 1), k, self.wrap), weight)
        return self.policy(q)

    def forward_reference(self, x: torch.Tensor) -> torch.Tensor:
        """The GPPN code's computation: every iteration convolves the stacked [reward, value] maps. (Convolving
        the reward once and only the value map per iteration computes the same with half the FLOPs, but it
        measured no faster on a CPU core: both are bound by memory traffic over the Q-maps, not by arithmetic.)"""
        r = self.r(self.h(pad(x, 3, self.wrap)))
        q = self.q(pad(r, self.kernel, self.wrap))
        v = q.max(dim=1, keepdim=True).values
        weight = torch.cat([self.q.weight, self.w], dim=1)
        for _ in range(self.iterations - 1):
            q = F.conv2d(pad(torch.cat([r, v], 1), self.kernel, self.wrap), weight)
            v = q.max(dim=1, keepdim=True).values
        q = F.conv2d(pad(torch.cat([r, v], 1), self.kernel, self.wrap), weight)
        return self.policy(q)

    def flops_per_map(self) -> float:
        """Forward FLOPs of one map, counted as SPT's are (``spt.bench.spt_flops_per_map``): the multiply-adds of its
        convolutions, 2 each; the max over Q-maps is left out."""
        L, Q, k, hid = self.map_size ** 2, self.w.shape[0], self.kernel, self.h.out_channels
        start = 2.0 * L * (2 * 9 * hid + hid + k * k * Q)
        return start + self.iterations * L * 2.0 * 2 * k * k * Q + 2.0 * L * Q * 4
