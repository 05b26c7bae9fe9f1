"""A mirror of the reproduction's SPT built from stock PyTorch layers (conv encoder,
``nn.TransformerEncoder``), used as the speed reference and to check that checkpoints load exactly."""
from __future__ import annotations

import torch
import torch.nn as nn
import torch.nn.functional as F

from spt.models.spt import repro_1d_encoding


class ReproSPT(nn.Module):
    output = "distance"

    def __init__(self, map_size: int, d_model: int = 64, heads: int = 8, layers: int = 5, ff: int = 512,
                 dropout: float = 0.1):
        super().__init__()
        self.map_size = map_size
        self.conv1 = nn.Conv2d(2, d_model, 1)
        self.conv2 = nn.Conv2d(d_model, d_model, 1)
        self.register_buffer("pe", repro_1d_encoding(d_model, map_size * map_size))
        layer = nn.TransformerEncoderLayer(d_model, heads, ff, dropout, batch_first=True)
        self.transformer_encoder = nn.TransformerEncoder(layer, layers, enable_nested_tensor=False)
        self.decoder = nn.Linear(d_model, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        B, _, M, _ = x.shape
        h = self.conv2(F.relu(self.conv1(x))).flatten(2) + self.pe
        h = self.transformer_encoder(h.transpose(1, 2))
        return self.decoder(h).view(B, M, M)
