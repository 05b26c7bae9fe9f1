"""The Spatial Planning Transformer, written for speed: fused QKV, scaled-dot-product attention.

Parameter names follow ``nn.TransformerEncoderLayer`` (``self_attn.in_proj_weight``, ``linear1``,
``norm1`` …) so the reproduction's checkpoints load with a key map, not a conversion.
"""
from __future__ import annotations

import math

import torch
import torch.nn as nn
import torch.nn.functional as F

POS_ENCODINGS = ("repro_1d", "sincos_2d", "learned", "none")


def repro_1d_encoding(d_model: int, length: int) -> torch.Tensor:
    """The reproduction's fixed sinusoid over the flattened index, ``(1, d_model, length)``.

    Its frequency base is the sequence length (M*M), not 10 000.
    """
    pe = torch.zeros(1, d_model, length)
    position = torch.arange(0, length, dtype=torch.float).unsqueeze(0)
    div_term = torch.exp(torch.arange(0, d_model, 2).float() * (-math.log(length) / d_model)).unsqueeze(1)
    pe[0, 0::2, :] = torch.sin(div_term @ position)
    pe[0, 1::2, :] = torch.cos(div_term @ position)
    return pe


def sincos_2d_encoding(d_model: int, map_size: int) -> torch.Tensor:
    """Half the channels encode the row, half the column (base 10 000), ``(1, d_model, M*M)``."""
    if d_model % 4:
        raise ValueError("sincos_2d needs d_model divisible by 4")
    quarter = d_model // 4
    freq = torch.exp(torch.arange(quarter).float() * (-math.log(10000.0) / quarter))
    idx = torch.arange(map_size).float()
    r = idx[:, None].expand(map_size, map_size).reshape(-1)
    c = idx[None, :].expand(map_size, map_size).reshape(-1)
    parts = [torch.sin(freq[:, None] * r), torch.cos(freq[:, None] * r),
             torch.sin(freq[:, None] * c), torch.cos(freq[:, None] * c)]
    return torch.cat(parts, dim=0)[None]


class SelfAttention(nn.Module):
    def __init__(self, d_model: int, heads: int, dropout: float):
        super().__init__()
        if d_model % heads:
            raise ValueError(f"d_model {d_model} is not divisible by heads {heads}")
        self.heads, self.dropout = heads, dropout
        self.in_proj_weight = nn.Parameter(torch.empty(3 * d_model, d_model))
        self.in_proj_bias = nn.Parameter(torch.zeros(3 * d_model))
        self.out_proj = nn.Linear(d_model, d_model)
        nn.init.xavier_uniform_(self.in_proj_weight)
        nn.init.zeros_(self.out_proj.bias)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        B, L, D = x.shape
        qkv = F.linear(x, self.in_proj_weight, self.in_proj_bias)
        q, k, v = qkv.view(B, L, 3, self.heads, D // self.heads).permute(2, 0, 3, 1, 4)
        y = F.scaled_dot_product_attention(q, k, v, dropout_p=self.dropout if self.training else 0.0)
        return self.out_proj(y.transpose(1, 2).reshape(B, L, D))


class EncoderLayer(nn.Module):
    """Post-norm transformer layer with ReLU feed-forward, as ``nn.TransformerEncoderLayer``."""

    def __init__(self, d_model: int, heads: int, ff: int, dropout: float, attn_dropout: float = 0.0):
        super().__init__()
        self.self_attn = SelfAttention(d_model, heads, attn_dropout)
        self.linear1 = nn.Linear(d_model, ff)
        self.linear2 = nn.Linear(ff, d_model)
        self.norm1 = nn.LayerNorm(d_model)
        self.norm2 = nn.LayerNorm(d_model)
        self.dropout = dropout

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        p = self.dropout if self.training else 0.0
        x = self.norm1(x + F.dropout(self.self_attn(x), p, self.training))
        h = F.dropout(F.relu(self.linear1(x)), p, self.training)
        return self.norm2(x + F.dropout(self.linear2(h), p, self.training))


class SPT(nn.Module):
    """Obstacle map + one-hot goal -> predicted steps to the goal at every cell, ``(B, M, M)``.

    ``dropout`` acts on the residual and feed-forward paths; ``attn_dropout`` on the attention
    weights (``nn.TransformerEncoderLayer`` uses one value for both). It defaults to 0 because on a
    CPU attention dropout forces PyTorch to materialise every attention matrix and draw a mask over
    it, which costs more than the rest of the layer (see `spt bench train`).
    """

    output = "distance"

    def __init__(self, map_size: int, d_model: int = 64, heads: int = 8, layers: int = 5, ff: int = 512,
                 dropout: float = 0.1, attn_dropout: float = 0.0, encoder_depth: int = 2,
                 pos_encoding: str = "repro_1d"):
        super().__init__()
        if pos_encoding not in POS_ENCODINGS:
            raise ValueError(f"unknown pos_encoding {pos_encoding!r}; choose one of {', '.join(POS_ENCODINGS)}")
        if encoder_depth < 1:
            raise ValueError("encoder_depth must be >= 1")
        self.map_size = map_size
        enc = [nn.Linear(2, d_model)]  # 1x1 convolutions are linear maps over the channel axis
        for _ in range(encoder_depth - 1):
            enc += [nn.ReLU(), nn.Linear(d_model, d_model)]
        self.encoder = nn.Sequential(*enc)
        L = map_size * map_size
        if pos_encoding == "repro_1d":
            self.pos_encoder = _Buffer(repro_1d_encoding(d_model, L))
        elif pos_encoding == "sincos_2d":
            self.pos_encoder = _Buffer(sincos_2d_encoding(d_model, map_size))
        elif pos_encoding == "learned":
            self.pos_encoder = _Learned(d_model, L)
        else:
            self.pos_encoder = _Buffer(torch.zeros(1, d_model, L))
        self.layers = nn.ModuleList(EncoderLayer(d_model, heads, ff, dropout, attn_dropout) for _ in range(layers))
        self.decoder = nn.Linear(d_model, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        B, C, M, _ = x.shape
        h = self.encoder(x.flatten(2).transpose(1, 2))  # (B, L, d)
        h = h + self.pos_encoder.pe.transpose(1, 2)
        for layer in self.layers:
            h = layer(h)
        return self.decoder(h).view(B, M, M)


class _Buffer(nn.Module):
    def __init__(self, pe: torch.Tensor):
        super().__init__()
        self.register_buffer("pe", pe)


class _Learned(nn.Module):
    def __init__(self, d_model: int, length: int):
        super().__init__()
        self.pe = nn.Parameter(torch.randn(1, d_model, length) * 0.02)
