"""Gated Path Planning Network (Lee et al. 2018), as in the authors' code.

3x3 convolutions give the initial LSTM state of every cell; K-1 times, an FxF convolution of the
hidden map to one channel feeds an LSTM cell shared over all cells; a 1x1 convolution of the final
hidden map gives four action scores per cell (up, right, down, left). Circular padding on the torus.
"""
from __future__ import annotations

import torch
import torch.nn as nn

from .vin import iterations_for, pad


class GPPN(nn.Module):
    output = "actions"

    def __init__(self, map_size: int, hidden: int = 150, iterations: int = 0, kernel: int = 0,
                 q_channels: int = 0, wrap: bool = False):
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

    def _cells(self, t: torch.Tensor) -> torch.Tensor:  # (B, C, M, M) -> (B*M*M, C)
        return t.permute(0, 2, 3, 1).reshape(-1, t.shape[1])

    def _map(self, t: torch.Tensor, B: int) -> torch.Tensor:  # (B*M*M, C) -> (B, C, M, M)
        M = self.map_size
        return t.view(B, M, M, -1).permute(0, 3, 1, 2)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        B = x.shape[0]
        hid = self.hid(pad(x, 3, self.wrap))
        h = self._cells(self.h0(pad(hid, 3, self.wrap)))
        c = self._cells(self.c0(pad(hid, 3, self.wrap)))
        for _ in range(self.iterations - 1):
            inp = self._cells(self.conv(pad(self._map(h, B), self.kernel, self.wrap)))
            h, c = self.lstm(inp, (h, c))
        return self.policy(self._map(h, B))
