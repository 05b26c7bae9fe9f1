"""Model registry: every planner is built as ``build_model(name, map_size, **hparams)``."""
from __future__ import annotations

from spt.data.datasets import task_wraps
from spt.errors import SPTError
from spt.models.reference import ReproSPT  # noqa: F401
from spt.models.gppn import GPPN
from spt.models.spt import SPT
from spt.models.vin import VIN
from spt.models.mapper import Mapper

REGISTRY = {"spt": SPT, "repro_spt": ReproSPT, "vin": VIN, "gppn": GPPN}


def register(name: str):
    def deco(cls):
        REGISTRY[name] = cls
        return cls
    return deco


def model_kwargs(cfg) -> dict:
    """The constructor arguments a config gives its model."""
    if cfg.model == "spt":
        return dict(d_model=cfg.d_model, heads=cfg.heads, layers=cfg.layers, ff=cfg.ff, dropout=cfg.dropout,
                    attn_dropout=cfg.attn_dropout, encoder_depth=cfg.encoder_depth, pos_encoding=cfg.pos_encoding,
                    norm=cfg.norm, output_scale=cfg.output_scale, wrap=task_wraps(cfg.task),
                    attn_bias=cfg.attn_bias)
    if cfg.model == "mapper":
        return dict(inputs=cfg.mapper_inputs, init_prob=cfg.mapper_init, pool=cfg.mapper_pool, image_size=cfg.image_size)
    if cfg.model == "repro_spt":
        return dict(d_model=cfg.d_model, heads=cfg.heads, layers=cfg.layers, ff=cfg.ff, dropout=cfg.dropout)
    kwargs = dict(hidden=cfg.hidden, iterations=cfg.iterations, kernel=cfg.kernel, q_channels=cfg.q_channels,
                  wrap=task_wraps(cfg.task))
    if cfg.model == "gppn" and cfg.forget_bias:  # stored GPPN checkpoints predate the field
        kwargs["forget_bias"] = cfg.forget_bias
    return kwargs


def build_model(name: str, map_size: int, **hparams):
    if name == "mapper" and name not in REGISTRY:
        REGISTRY["mapper"] = Mapper
    if name not in REGISTRY:
        raise SPTError(f"unknown model {name!r}; choose one of {', '.join(sorted(REGISTRY))}")
    return REGISTRY[name](map_size, **hparams)
