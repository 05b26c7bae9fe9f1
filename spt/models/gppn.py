"""Gated Path Planning Network (Lee et al. 2018), as in the authors' code, computed fast.

3x3 convolutions give the initial LSTM state of every cell; K-1 times, an FxF convolution of the
hidden map to one channel feeds an LSTM cell shared over all cells; a 1x1 convolution of the final
hidden map gives four action scores per cell (up, right, down, left). Circular padding on the torus.

``forward`` computes the same function as ``forward_reference`` (the authors' layer by layer) in the
cells-by-channels layout the LSTM works in: one matrix product per step, of the hidden state with the
recurrent weights and the FxF kernel side by side, and the kernel's spatial sum as F*F shifted views.
``forget_bias`` is added to the LSTM's forget-gate bias at initialisation (0: PyTorch's initialisation,
as the authors ran it): with it at 0, K steps of a forget gate near 1/2 wash the map out of the state, so
the output is the same at every cell of a torus and no gradient reaches the input (``spt.training.checks``).
"""
from __future__ import annotations

import torch
import torch.nn as nn
import torch.nn.functional as F

from spt.models.vin import iterations_for, pad


def _pad_cells(t: torch.Tensor, r: int, wrap: bool) -> torch.Tensor:
    """Pad dims 1 and 2 of (B, M, M, ...) by ``r``: circularly on a torus, with zeros otherwise."""
    if not r:
        return t.contiguous()
    if wrap:
        M = t.shape[1]
        t = torch.cat([t[:, M - r:], t, t[:, :r]], dim=1)
        return torch.cat([t[:, :, M - r:], t, t[:, :, :r]], dim=2).contiguous()
    extra = (0, 0) * (t.dim() - 3)
    return F.pad(t, (*extra, r, r, r, r)).contiguous()


def _windows(t: torch.Tensor, M: int, k: int, taps: bool) -> torch.Tensor:
    """The (B, M, M, k, k) view of a padded ``t`` whose [b, i, j, a, c] is ``t[b, i + a, j + c]`` (``taps``: of
    tap (a, c) of a (B, Mp, Mp, k, k) tensor; otherwise of a (B, Mp, Mp) one)."""
    s = t.stride()
    if taps:
        return t.as_strided((t.shape[0], M, M, k, k), (s[0], s[1], s[2], s[1] + s[3], s[2] + s[4]))
    return t.as_strided((t.shape[0], M, M, k, k), (s[0], s[1], s[2], s[1], s[2]))


class _ShiftedSum(torch.autograd.Function):
    """``out[b, i, j] = sum_{a, c} p[b, i + a - k//2, j + c - k//2, a, c]`` for ``p`` of shape (B, M, M, k, k):
    the spatial half of an FxF convolution to one channel whose channel half is already done. Its gradient
    is the same sum read the other way: ``grad_p[b, y, x, a, c] = grad[b, y - a + k//2, x - c + k//2]``,
    a gathered view (no scatter)."""

    @staticmethod
    def forward(ctx, p, wrap: bool):
        M, k = p.shape[1], p.shape[3]
        ctx.wrap, ctx.k = wrap, k  # also called with an _LSTMStep's ctx
        return _windows(_pad_cells(p, k // 2, wrap), M, k, True).sum(dim=(3, 4))

    @staticmethod
    def backward(ctx, grad):
        M, k = grad.shape[1], ctx.k
        g = _windows(_pad_cells(grad, k // 2, ctx.wrap), M, k, False)  # [b, y, x, a, c] = grad[b, y + a - r, ...]
        return g.flip(3, 4), None


def shifted_sum(p: torch.Tensor, wrap: bool) -> torch.Tensor:
    """See ``_ShiftedSum``."""
    return _ShiftedSum.apply(p, wrap)


class _LSTMStep(torch.autograd.Function):
    """One GPPN step over every cell, forward and backward by hand: ``z = h W^T`` gives the recurrent gates and
    the kernel's taps at once, the taps' shifted sum is the cell's input, then the LSTM update. The backward
    reuses the saved activations and needs two products (no zero-filled slices of ``z``)."""

    @staticmethod
    def forward(ctx, h, c, w, w_in, bias, shape, wrap: bool):
        B, M, k = shape
        H = c.shape[1]
        z = h @ w.t()
        inp = _ShiftedSum.forward(ctx, z[:, 4 * H:].view(B, M, M, k, k), wrap).reshape(-1, 1)
        gates = torch.addcmul(z[:, :4 * H] + bias, inp, w_in)
        gates[:, :2 * H].sigmoid_()
        gates[:, 2 * H:3 * H].tanh_()
        gates[:, 3 * H:].sigmoid_()
        i, f, g, o = gates.chunk(4, 1)
        c_new = torch.addcmul(f * c, i, g)
        tc = torch.tanh(c_new)
        ctx.save_for_backward(h, c, w, w_in, inp, gates, tc)
        ctx.shape = shape
        return o * tc, c_new

    @staticmethod
    def backward(ctx, dh, dc):
        h, c, w, w_in, inp, gates, tc = ctx.saved_tensors
        B, M, k = ctx.shape
        H = c.shape[1]
        i, f, g, o = gates.chunk(4, 1)
        if dc is None:
            dc = torch.zeros_like(c)
        dc = dc + dh * o * (1 - tc * tc)
        dz = torch.empty(h.shape[0], 4 * H + k * k, dtype=h.dtype)
        torch.mul(dc * g, i * (1 - i), out=dz[:, :H])
        torch.mul(dc * c, f * (1 - f), out=dz[:, H:2 * H])
        torch.mul(dc * i, 1 - g * g, out=dz[:, 2 * H:3 * H])
        torch.mul(dh * tc, o * (1 - o), out=dz[:, 3 * H:4 * H])
        dgates = dz[:, :4 * H]
        d_inp = dgates @ w_in
        dz[:, 4 * H:] = _ShiftedSum.backward(ctx, d_inp.view(B, M, M))[0].reshape(-1, k * k)
        return (dz @ w, dc * f, dz.t() @ h, inp[:, 0] @ dgates, dgates.sum(0), None, None)


class GPPN(nn.Module):
    output = "actions"

    def __init__(self, map_size: int, hidden: int = 150, iterations: int = 0, kernel: int = 0,
                 q_channels: int = 0, wrap: bool = False, forget_bias: float = 0.0):
        super().__init__()
        self.map_size, self.wrap, self.hidden = map_size, wrap, hidden
        self.iterations = iterations or iterations_for(map_size)
        self.kernel = kernel or 11  # the authors' best GPPN kernel at M=15 (100k) and M=28
        if self.kernel % 2 == 0:
            raise ValueError("kernel must be odd")
        self.hid = nn.Conv2d(2, hidden, 3)
        self.h0 = nn.Conv2d(hidden, hidden, 3)
        self.c0 = nn.Conv2d(hidden, hidden, 3)
        self.conv = nn.Conv2d(hidden, 1, self.kernel)
        self.lstm = nn.LSTMCell(1, hidden)
        self.policy = nn.Conv2d(hidden, 4, 1, bias=False)
        if forget_bias:
            with torch.no_grad():
                self.lstm.bias_ih[hidden:2 * hidden] += forget_bias

    def _cells(self, t: torch.Tensor) -> torch.Tensor:  # (B, C, M, M) -> (B*M*M, C)
        return t.permute(0, 2, 3, 1).reshape(-1, t.shape[1])

    def _map(self, t: torch.Tensor, B: int) -> torch.Tensor:  # (B*M*M, C) -> (B, C, M, M)
        M = self.map_size
        return t.view(B, M, M, -1).permute(0, 3, 1, 2)

    def _start(self, x: torch.Tensor):
        hid = self.hid(pad(x, 3, self.wrap))
        return self._cells(self.h0(pad(hid, 3, self.wrap))), self._cells(self.c0(pad(hid, 3, self.wrap)))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        B, M, H, k = x.shape[0], self.map_size, self.hidden, self.kernel
        h, c = self._start(x)
        # one product per step: [gates from h | the kernel's k*k taps of h]
        w = torch.cat([self.lstm.weight_hh, self.conv.weight[0].permute(1, 2, 0).reshape(k * k, H)], 0)
        w_in = self.lstm.weight_ih[:, 0]
        bias = self.lstm.bias_ih + self.lstm.bias_hh + self.conv.bias * w_in
        for _ in range(self.iterations - 1):
            h, c = _LSTMStep.apply(h, c, w, w_in, bias, (B, M, k), self.wrap)
        return self.policy(self._map(h, B))

    def forward_reference(self, x: torch.Tensor) -> torch.Tensor:
        """The authors' computation, layer by layer (what ``forward`` must equal)."""
        B = x.shape[0]
        h, c = self._start(x)
        for _ in range(self.iterations - 1):
            inp = self._cells(self.conv(pad(self._map(h, B), self.kernel, self.wrap)))
            h, c = self.lstm(inp, (h, c))
        return self.policy(self._map(h, B))

    def flops_per_map(self) -> float:
        """Forward FLOPs of one map, counted as SPT's are (``spt.bench.spt_flops_per_map``): the multiply-adds of
        its products and convolutions, 2 each; the gates' elementwise work is left out."""
        L, H, k = self.map_size ** 2, self.hidden, self.kernel
        start = L * 9 * (2 * H + 2 * H * H)
        step = L * H * (4 * H + k * k + 1)
        return 2.0 * (start + (self.iterations - 1) * step + L * H * 4)
