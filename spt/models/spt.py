"""The Spatial Planning Transformer, written for speed: fused QKV, scaled-dot-product attention.

Parameter names follow ``nn.TransformerEncoderLayer`` (``self_attn.in_proj_weight``, ``linear1``,
``norm1`` …) so the reproduction's checkpoints load with a key map, not a conversion.
"""
from __future__ import annotations

import math

import torch
import torch.nn as nn
import torch.nn.functional as F

POS_ENCODINGS = ("repro_1d", "sincos_2d", "learned", "none", "goal_2d")
# The fixed attention biases: (distance between two cells, ALiBi slope base). "alibi_2d" is Euclidean with ALiBi's
# slopes (1, 1/4, 1/16, 1/64 with 4 heads); "alibi_l1" counts unit steps (the 4-connected moves' distance on an
# empty map); "alibi_2d_steep" halves the slope per head instead (1, 1/2, 1/4, 1/8), so more heads stay local.
# "alibi_l1_far" is alibi_l1 with every slope 8x gentler (1/8 with one head; 1/8 ... 1/512 with 4), so that a single
# head still reaches across a large map. "alibi_l1_mix" keeps alibi_l1's slopes and mixes a far kernel into every
# head: its weight falls as 0.999 exp(-d s) + 0.001 exp(-d/64) with distance d and slope s, so near cells keep the
# unit-step fall-off and the whole map keeps a share of the weight before the content logits (one head: about 5 %
# at M=15, 13 % at M=30, 25 % at M=50). "alibi_l1_layers" spreads alibi_l1's slopes over the layers instead of the
# heads: the slopes of twice the heads, layers taking them in turn (one head: slope 1 in layers 1, 3, 5 and 1/16 in
# layers 2 and 4, the two-head recipe's pair at one head's cost). Each entry: (distance, slope base, the first head's
# slope exponent, the far kernel's weight, the layer groups the slopes are spread over).
BIAS_SHAPES = {"alibi_2d": ("euclidean", 8.0, 0.0, 0.0, 1), "alibi_l1": ("manhattan", 8.0, 0.0, 0.0, 1),
               "alibi_2d_steep": ("euclidean", 4.0, 0.0, 0.0, 1), "alibi_l1_far": ("manhattan", 8.0, 3.0, 0.0, 1),
               "alibi_l1_mix": ("manhattan", 8.0, 0.0, 1e-3, 1), "alibi_l1_layers": ("manhattan", 8.0, 0.0, 0.0, 2)}
FAR_SLOPE = 1 / 64  # the far kernel's slope: the 4-head recipe's gentlest head
ATTN_BIASES = ("none", *BIAS_SHAPES)
NORMS = ("post", "pre")
# How the decoder's output becomes a distance: "steps" as it is; "map_size" times M (targets scaled by M);
# "goal_l1" added to each cell's unit-step distance to the goal (the shortest path on an empty map, the shorter
# way round on a torus), so the network predicts only the detour obstacles add, at any map size.
OUTPUT_SCALES = ("steps", "map_size", "goal_l1")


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


def goal_offsets(goals: torch.Tensor, map_size: int, wrap: bool) -> tuple[torch.Tensor, torch.Tensor]:
    """Each row's and each column's offset from the goal, ``(B, M)`` each (on a torus the shorter way round)."""
    idx = torch.arange(map_size, device=goals.device)
    gr, gc = torch.div(goals, map_size, rounding_mode="floor"), goals % map_size
    dr, dc = idx[None, :] - gr[:, None], idx[None, :] - gc[:, None]
    if wrap:
        dr = (dr + map_size // 2) % map_size - map_size // 2
        dc = (dc + map_size // 2) % map_size - map_size // 2
    return dr, dc


def goal_l1_distance(goals: torch.Tensor, map_size: int, wrap: bool) -> torch.Tensor:
    """Every cell's unit-step (city-block) distance to the goal, ``(B, M, M)``."""
    dr, dc = goal_offsets(goals, map_size, wrap)
    return (dr.abs()[:, :, None] + dc.abs()[:, None, :]).float()


def goal_offset_encoding(d_model: int, goals: torch.Tensor, map_size: int, wrap: bool) -> torch.Tensor:
    """Sinusoids of every cell's (row, column) offset from the goal, ``(B, M*M, d_model)``.

    Size-agnostic: frequencies are fixed in radians per cell (1 down to 1/100), so a cell at the same
    offset from the goal gets the same vector at any map size. On a torus the offsets wrap to the
    shorter way round.
    """
    if d_model % 4:
        raise ValueError("goal_2d needs d_model divisible by 4")
    quarter = d_model // 4
    freq = torch.exp(torch.arange(quarter, device=goals.device).float() * (-math.log(100.0) / max(1, quarter - 1)))
    dr, dc = goal_offsets(goals, map_size, wrap)
    ar, ac = dr.float()[..., None] * freq, dc.float()[..., None] * freq   # (B, M, quarter)
    rows = torch.cat([ar.sin(), ar.cos()], -1)[:, :, None, :].expand(-1, -1, map_size, -1)
    cols = torch.cat([ac.sin(), ac.cos()], -1)[:, None, :, :].expand(-1, map_size, -1, -1)
    return torch.cat([rows, cols], -1).reshape(len(goals), map_size * map_size, d_model)


class EdgeEmbedding(nn.Module):
    """A learned vector for each cell's distance to each of the four map edges, clipped at ``reach``.

    Tells a goal-relative encoding where the map ends, with no table tied to the map size.
    """

    def __init__(self, d_model: int, reach: int = 4):
        super().__init__()
        self.reach = reach
        self.table = nn.Parameter(torch.zeros(4, reach + 1, d_model))

    def forward(self, map_size: int) -> torch.Tensor:
        idx = torch.arange(map_size, device=self.table.device)
        near = idx.clamp(max=self.reach)
        far = (map_size - 1 - idx).clamp(max=self.reach)
        top, bottom = self.table[0, near], self.table[2, far]          # (M, d) by row
        left, right = self.table[3, near], self.table[1, far]          # (M, d) by column
        return ((top + bottom)[:, None, :] + (left + right)[None, :, :]).reshape(map_size * map_size, -1)


def alibi_slopes(heads: int, base: float = 8.0, first: float = 0.0) -> torch.Tensor:
    """ALiBi's geometric head slopes, from 2^-first down: head h penalises distance by 2^(-first-base*h/H) per cell."""
    return torch.tensor([2.0 ** (-first - base * h / heads) for h in range(heads)])


def alibi_2d_bias(heads: int, map_size: int, wrap: bool, shape: str = "alibi_2d", layer: int = 0) -> torch.Tensor:
    """A fixed attention bias, ``(1, heads, M*M, M*M)``: minus each head's slope times the distance between the
    two cells (the shorter way round on a torus); ``shape`` names the distance and slopes (``BIAS_SHAPES``). A shape
    with G layer groups draws ``heads * G`` slopes, and the layer numbered ``layer`` (from 0) takes every G-th of them
    from the ``layer % G``-th on.

    Size-agnostic and learned-free: each head attends within its own radius at any map size, from
    near-neighbours (slope 1) to almost the whole map. Being a constant, it keeps the fused CPU attention
    kernel (a learned bias needs the gradient of the mask, which only the slow unfused path computes).
    """
    idx = torch.arange(map_size)
    r, c = idx.repeat_interleave(map_size), idx.repeat(map_size)
    dr, dc = (r[:, None] - r[None, :]).abs(), (c[:, None] - c[None, :]).abs()
    if wrap:
        dr, dc = torch.minimum(dr, map_size - dr), torch.minimum(dc, map_size - dc)
    metric, base, first, far, groups = BIAS_SHAPES[shape]
    dist = (dr + dc).float() if metric == "manhattan" else torch.sqrt((dr ** 2 + dc ** 2).float())
    slopes = alibi_slopes(heads * groups, base, first)[layer % groups::groups]
    bias = -slopes[:, None, None] * dist
    if far:  # log((1 - far) exp(bias) + far exp(-FAR_SLOPE d)): the far kernel mixed into every head
        bias = torch.logaddexp(bias + math.log1p(-far), math.log(far) - FAR_SLOPE * dist)
    return bias[None]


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

    def forward(self, x: torch.Tensor, bias: torch.Tensor | None = None) -> torch.Tensor:
        B, L, D = x.shape
        qkv = F.linear(x, self.in_proj_weight, self.in_proj_bias)
        q, k, v = qkv.view(B, L, 3, self.heads, D // self.heads).permute(2, 0, 3, 1, 4)
        if bias is not None:
            bias = bias.to(q.dtype)
        y = F.scaled_dot_product_attention(q, k, v, attn_mask=bias, dropout_p=self.dropout if self.training else 0.0)
        return self.out_proj(y.transpose(1, 2).reshape(B, L, D))


class EncoderLayer(nn.Module):
    """Transformer layer with ReLU feed-forward, as ``nn.TransformerEncoderLayer``: post-norm (the
    paper's) or pre-norm (``norm_first``)."""

    def __init__(self, d_model: int, heads: int, ff: int, dropout: float, attn_dropout: float = 0.0,
                 norm: str = "post"):
        super().__init__()
        self.pre_norm = norm == "pre"
        self.self_attn = SelfAttention(d_model, heads, attn_dropout)
        self.linear1 = nn.Linear(d_model, ff)
        self.linear2 = nn.Linear(ff, d_model)
        self.norm1 = nn.LayerNorm(d_model)
        self.norm2 = nn.LayerNorm(d_model)
        self.dropout = dropout

    def forward(self, x: torch.Tensor, bias: torch.Tensor | None = None) -> torch.Tensor:
        p = self.dropout if self.training else 0.0
        if self.pre_norm:
            x = x + F.dropout(self.self_attn(self.norm1(x), bias), p, self.training)
            h = F.dropout(F.relu(self.linear1(self.norm2(x))), p, self.training)
            return x + F.dropout(self.linear2(h), p, self.training)
        x = self.norm1(x + F.dropout(self.self_attn(x, bias), p, self.training))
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
                 pos_encoding: str = "repro_1d", norm: str = "post", output_scale: str = "steps",
                 wrap: bool = False, attn_bias: str = "none"):
        super().__init__()
        if norm not in NORMS:
            raise ValueError(f"unknown norm {norm!r}; choose one of {', '.join(NORMS)}")
        if output_scale not in OUTPUT_SCALES:
            raise ValueError(f"unknown output_scale {output_scale!r}; choose one of {', '.join(OUTPUT_SCALES)}")
        if pos_encoding not in POS_ENCODINGS:
            raise ValueError(f"unknown pos_encoding {pos_encoding!r}; choose one of {', '.join(POS_ENCODINGS)}")
        if attn_bias not in ATTN_BIASES:
            raise ValueError(f"unknown attn_bias {attn_bias!r}; choose one of {', '.join(ATTN_BIASES)}")
        if encoder_depth < 1:
            raise ValueError("encoder_depth must be >= 1")
        self.map_size, self.d_model, self.wrap = map_size, d_model, wrap
        self.pos_encoding, self.output_scale, self.attn_bias, self.heads = pos_encoding, output_scale, attn_bias, heads
        self._bias_cache: dict = {}
        enc = [nn.Linear(2, d_model)]  # 1x1 convolutions are linear maps over the channel axis
        for _ in range(encoder_depth - 1):
            enc += [nn.ReLU(), nn.Linear(d_model, d_model)]
        self.encoder = nn.Sequential(*enc)
        L = map_size * map_size
        if pos_encoding == "repro_1d":
            self.pos_encoder = _Buffer(repro_1d_encoding(d_model, L))
        elif pos_encoding == "sincos_2d":
            self.pos_encoder = _Buffer(sincos_2d_encoding(d_model, map_size))
        elif pos_encoding == "goal_2d":
            if d_model % 4:
                raise ValueError("goal_2d needs d_model divisible by 4")
            self.edges = None if wrap else EdgeEmbedding(d_model)
        elif pos_encoding == "learned":
            self.pos_encoder = _Learned(d_model, L)
        else:
            self.pos_encoder = _Buffer(torch.zeros(1, d_model, L))
        self.layers = nn.ModuleList(EncoderLayer(d_model, heads, ff, dropout, attn_dropout, norm)
                                    for _ in range(layers))
        self.final_norm = nn.LayerNorm(d_model) if norm == "pre" else None
        self.decoder = nn.Linear(d_model, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        B, C, M, _ = x.shape
        h = self.encoder(x.flatten(2).transpose(1, 2))  # (B, L, d)
        goals = x[:, 1].flatten(1).argmax(1) if self.pos_encoding == "goal_2d" or self.output_scale == "goal_l1" else None
        if self.pos_encoding == "goal_2d":
            h = h + goal_offset_encoding(self.d_model, goals, M, self.wrap)
            if self.edges is not None:
                h = h + self.edges(M)
        else:
            h = h + self.pos_encoder.pe.transpose(1, 2)
        for i, layer in enumerate(self.layers):
            h = layer(h, self.attention_bias(M, h.device, i))
        if self.final_norm is not None:
            h = self.final_norm(h)
        with torch.autocast(h.device.type, enabled=False):  # distances keep fp32 resolution under bf16 autocast
            out = self.decoder(h.float()).view(B, M, M)
            if self.output_scale == "map_size":
                return out * M
            if self.output_scale == "goal_l1":
                return out + goal_l1_distance(goals, M, self.wrap)
        return out

    def attention_bias(self, map_size: int, device, layer: int = 0) -> torch.Tensor | None:
        """The fixed attention bias of a layer for this map size (``None`` without one), built once per size, device
        and layer group."""
        if self.attn_bias == "none":
            return None
        group = layer % BIAS_SHAPES[self.attn_bias][4]
        key = (map_size, str(device), group)
        if key not in self._bias_cache:
            self._bias_cache[key] = alibi_2d_bias(self.heads, map_size, self.wrap, self.attn_bias, group).to(device)
        return self._bias_cache[key]


class _Buffer(nn.Module):
    def __init__(self, pe: torch.Tensor):
        super().__init__()
        self.register_buffer("pe", pe)


class _Learned(nn.Module):
    def __init__(self, d_model: int, length: int):
        super().__init__()
        self.pe = nn.Parameter(torch.randn(1, d_model, length) * 0.02)
