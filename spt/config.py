"""The configuration type: one frozen ``TrainConfig`` per training run, its name, and type-checked overrides.

What a profile or a recipe sets, and ``make_config``, live in ``spt.recipes``."""
from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, fields

from spt.data.datasets import DataConfig, check_map_size, check_task
from spt.errors import SPTError
from spt.names import check_name
from spt.models.spt import ATTN_BIASES, NORMS, OUTPUT_SCALES, POS_ENCODINGS

from spt.names_choices import MODELS, PROFILES  # noqa: E402
MAPPER_LOSSES = ("planning", "map", "sparse", "noisy")
AUGMENTS = ("none", "d8")
PRECISIONS = ("fp32", "bf16")



# The data fields read flat on a TrainConfig, in overrides, sweep files and stored configs: flat name -> DataConfig
# field (the data's seed is ``data_seed`` beside the run's ``seed``).
DATA_KEYS = {("data_seed" if f.name == "seed" else f.name): f.name for f in fields(DataConfig)}


@dataclass(frozen=True)
class TrainConfig:
    """Task, data, model, recipe and seed: everything that determines a run's result.

    The data (``DataConfig``) is nested; its fields also read flat (``cfg.map_size`` is ``cfg.data.map_size``,
    ``cfg.data_seed`` is ``cfg.data.seed``), the vocabulary of overrides, sweep files and stored configs
    (``from_dict``, ``to_dict``, ``replace``)."""
    data: DataConfig = DataConfig()   # task, map size, obstacles, split sizes, data seed
    # model (SPT fields; the baselines use hidden/iterations/kernel)
    model: str = "spt"
    d_model: int = 64
    heads: int = 8
    layers: int = 5
    ff: int = 512
    dropout: float = 0.1
    attn_dropout: float = 0.0   # dropout on attention weights; > 0 forces the slow unfused path on CPU
    encoder_depth: int = 2
    pos_encoding: str = "repro_1d"
    attn_bias: str = "none"     # none | alibi_2d | alibi_l1 | alibi_2d_steep | alibi_l1_far | alibi_l1_mix | alibi_l1_layers: a fixed per-head penalty on the distance between two cells
    norm: str = "post"          # post: the paper's post-norm layers; pre: pre-norm (LayerNorm before each block)
    output_scale: str = "steps" # steps: the model outputs steps; map_size: steps / M; goal_l1: the detour beyond the L1 distance
    hidden: int = 150           # VIN/GPPN hidden channels
    iterations: int = 0         # VIN/GPPN K; 0 = the authors' choice for the map size
    kernel: int = 0             # VIN/GPPN F; 0 = the authors' choice for the map size
    q_channels: int = 600       # VIN Q-maps (GPPN code's l_q)
    forget_bias: float = 0.0    # GPPN: added to the LSTM's forget-gate bias at initialisation (0 = PyTorch's, the authors')
    # recipe
    recipe: str = "paper"
    optimizer: str = "sgd"      # sgd | adamw | rmsprop
    lr: float = 1.0
    lr_schedule: str = "step"   # step: x lr_decay per epoch; cosine: warmup then cosine to 0
    lr_decay: float = 0.9
    warmup_steps: int = 0
    warmup_frac: float = 0.0    # cosine only: the warmup as a share of the run (of its budget, under budget_minutes),
                                # instead of warmup_steps steps; a budget with fewer steps than warmup_steps ends in it
    weight_decay: float = 0.0
    batch_size: int = 20
    grad_accumulation: int = 1  # micro-batches of batch_size per optimiser step (the reproduction's code: 10, so 200 maps)
    epochs: int = 40
    grad_clip: float = 1.0
    loss: str = "mse_all"       # mse_all: every cell, -1 targets off the free space (the paper's); mse_free: reachable cells only; ce_action: baselines
    hard_weight: float = 0.0    # extra loss weight on hard cells (the obstacle-blind heuristic's wrong cells); 0 = off
    diff_weight: float = 0.0    # weight of a loss on the step between neighbouring cells (what the greedy action reads); 0 = off
    augment: str = "none"       # none | d8: each map drawn under one of the square's 8 symmetries (and a random shift on a torus)
    precision: str = "fp32"     # fp32 | bf16: the training forward pass under bfloat16 autocast (evaluation stays fp32)
    # the mapper (model=mapper): views -> obstacle map -> the frozen SPT of run planner_run -> distances
    mapper_loss: str = "planning"  # planning: loss on the SPT's distances only; map: supervised on the true map;
                                   # sparse: distances along sparse_paths paths per map only; noisy: distances + noise
    planner_run: str = ""       # the frozen SPT ("" = the profile's navigation M=15 run)
    views_per_map: int = 24     # positions per map whose four views the mapper sees
    image_size: int = 16        # rendered view size (pixels)
    mapper_inputs: str = "rgbd" # rgbd | rgb | depth
    mapper_pool: str = "mean"   # how a view's last feature map becomes its vector: mean (over the image) | flatten
                                # (keeps where in the image a feature is: which pixel column saw the wall)
    depth_noise: float = 0.0    # std of Gaussian noise on depth, in cells (training and evaluation)
    pose_noise: float = 0.0     # std of the believed position's error per axis, in cells (odometry; spt.data.handicaps)
    heading_noise: float = 0.0  # std of the believed heading's error, in degrees
    label_noise: float = 0.0    # std of Gaussian noise on the distance targets, in steps (mapper_loss=noisy)
    sparse_paths: int = 4       # optimal paths per map whose cells carry a target (mapper_loss=sparse)
    mapper_init: float = 0.0    # every cell's obstacle probability at initialisation (0 = PyTorch's default, about 0.5
                                # where a view reaches; spt.evaluation.landscape: where the planning loss has a gradient)
    test_maps: int = 0          # score on the first N test maps (0 = all): rendering views costs time
    evals_per_epoch: int = 1
    # a compute budget (0 = off): stop when the run has used this many CPU-minutes (process CPU time over the
    # threads torch uses, validation included); the cosine schedule then runs on that clock, and the run is
    # validated budget_evals times at even fractions of the budget instead of per epoch. With several threads a
    # busy machine inflates CPU time (threads spin while waiting for a descheduled peer): budget with threads=1.
    budget_minutes: float = 0.0
    budget_evals: int = 8
    threads: int = 0            # CPU threads torch uses for this run (0 = its default); budgeted runs use 1, so that
                                # a CPU-second is one core's work whatever else the machine runs
    # budget levers (0 / "" = off): train on the first N training maps, validate on the first N
    # validation maps, start from another stored run's best checkpoint (fine-tuning)
    train_maps: int = 0
    val_maps: int = 0
    init_from: str = ""
    # identity
    seed: int = 0
    profile: str = "paper"

    def __post_init__(self):
        check_types(self)
        check_task(self.task)
        if self.profile not in PROFILES:
            raise SPTError(f"unknown profile {self.profile!r}; choose one of {', '.join(PROFILES)}")
        check_name("recipe", self.recipe)  # a label: what the fields were written as (spt.recipes), not identity
        check_map_size(self.map_size)
        for name in ("num_train", "num_val", "num_test", "batch_size", "epochs", "evals_per_epoch",
                     "train_maps", "val_maps", "budget_evals", "grad_accumulation"):
            if getattr(self, name) < (0 if name.startswith("num") or name.endswith("_maps") else 1):
                raise SPTError(f"{name} must be positive, got {getattr(self, name)}")
        if self.optimizer not in ("sgd", "adamw", "rmsprop"):
            raise SPTError(f"unknown optimizer {self.optimizer!r}")
        if self.lr_schedule not in ("step", "cosine", "constant"):
            raise SPTError(f"unknown lr_schedule {self.lr_schedule!r}")
        if self.loss not in ("mse_all", "mse_free", "ce_action"):
            raise SPTError(f"unknown loss {self.loss!r}")
        _choice("pos_encoding", self.pos_encoding, POS_ENCODINGS)
        _choice("attn_bias", self.attn_bias, ATTN_BIASES)
        _choice("norm", self.norm, NORMS)
        _choice("output_scale", self.output_scale, OUTPUT_SCALES)
        _choice("augment", self.augment, AUGMENTS)
        _choice("precision", self.precision, PRECISIONS)
        _choice("mapper_loss", self.mapper_loss, MAPPER_LOSSES)
        _choice("mapper_inputs", self.mapper_inputs, ("rgbd", "rgb", "depth"))
        _choice("mapper_pool", self.mapper_pool, ("mean", "flatten"))
        if self.model == "mapper":
            if self.task != "nav":
                raise SPTError("the mapper works on navigation maps (first-person views need a floor plan)")
            if self.mapper_loss == "noisy" and not self.label_noise > 0:
                raise SPTError("mapper_loss=noisy needs label_noise > 0")
            if not 8 <= self.image_size <= 256:
                raise SPTError(f"image_size must be from 8 to 256 pixels, got {self.image_size}")
            if not 0.0 <= self.mapper_init < 1.0:
                raise SPTError(f"mapper_init must be in [0, 1), got {self.mapper_init}")
            if self.views_per_map < 1 or self.sparse_paths < 1:
                raise SPTError("views_per_map and sparse_paths must be >= 1")
        _choice("model", self.model, MODELS)
        for name in ("num_test", "num_val", "d_model", "heads", "layers", "ff", "encoder_depth", "hidden",
                     "q_channels"):
            if getattr(self, name) < 1:
                raise SPTError(f"{name} must be >= 1, got {getattr(self, name)}")
        if self.d_model % self.heads:
            raise SPTError(f"d_model {self.d_model} is not divisible by heads {self.heads}")
        if self.pos_encoding in ("sincos_2d", "goal_2d") and self.d_model % 4:
            raise SPTError(f"pos_encoding {self.pos_encoding} needs d_model divisible by 4, got {self.d_model}")
        if not self.lr > 0 or not math.isfinite(self.lr):
            raise SPTError(f"lr must be a positive number, got {self.lr}")
        for name in ("dropout", "attn_dropout"):
            if not 0.0 <= getattr(self, name) < 1.0:
                raise SPTError(f"{name} must be in [0, 1), got {getattr(self, name)}")
        for name in ("weight_decay", "grad_clip", "hard_weight", "diff_weight", "warmup_steps", "iterations", "kernel",
                     "depth_noise", "pose_noise", "heading_noise", "label_noise", "test_maps", "budget_minutes",
                     "threads"):
            if getattr(self, name) < 0:
                raise SPTError(f"{name} must be >= 0, got {getattr(self, name)}")
        if not 0.0 <= self.warmup_frac < 1.0:
            raise SPTError(f"warmup_frac must be in [0, 1), got {self.warmup_frac}")
        if self.warmup_frac and self.lr_schedule != "cosine":
            raise SPTError(f"warmup_frac needs lr_schedule=cosine, got {self.lr_schedule}")
        if (self.hard_weight or self.diff_weight) and self.loss != "mse_free":
            raise SPTError("hard_weight and diff_weight need loss=mse_free")
        for name in ("seed", "data_seed"):
            if getattr(self, name) < 0:
                raise SPTError(f"{name} must be >= 0, got {getattr(self, name)}")
        if self.num_train < 1:
            raise SPTError(f"num_train must be >= 1, got {self.num_train} (a run needs training maps)")
        for name in ("init_from", "planner_run"):
            if getattr(self, name):
                check_name(name, getattr(self, name))

    def __getattr__(self, name):
        if name in DATA_KEYS:  # only reached when normal lookup fails: the data fields, read flat
            return getattr(object.__getattribute__(self, "data"), DATA_KEYS[name])
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    @classmethod
    def from_dict(cls, values: dict) -> "TrainConfig":
        """A config from flat keys (a stored run's ``config``, a sweep point, overrides); an unknown key is an
        error naming it."""
        kinds = {name: kind for name, kind, _ in flat_fields()}
        unknown = sorted(set(values) - set(kinds))
        if unknown:
            raise SPTError(f"unknown config key {unknown[0]!r}; known keys: {', '.join(sorted(kinds))}")
        for key in DATA_KEYS.keys() & values.keys():  # before DataConfig's own checks read them
            check_type(key, kinds[key], values[key])
        data = DataConfig(**{DATA_KEYS[k]: v for k, v in values.items() if k in DATA_KEYS})
        return cls(data=data, **{k: v for k, v in values.items() if k not in DATA_KEYS})

    def to_dict(self) -> dict:
        """Flat: the data's fields first, then the run's."""
        return {name: getattr(self, name) for name, _, _ in flat_fields()}

    def replace(self, **changes) -> "TrainConfig":
        """This config with some flat fields changed."""
        return TrainConfig.from_dict({**self.to_dict(), **changes})

    def identity(self) -> dict:
        """What names the run: every field that differs from its declared default, with int and float fields
        normalised to their declared type (``budget_minutes`` 19 and 19.0 are one value). The recipe label is
        provenance, not identity: a recipe is only a set of field values, and the fields are here."""
        return {name: _normal(kind, getattr(self, name)) for name, kind, default in flat_fields()
                if name not in PROVENANCE and _normal(kind, getattr(self, name)) != _normal(kind, default)}

    @property
    def hash(self) -> str:
        """Twelve hex digits of the SHA-256 of ``identity()``: equal configurations, however written, hash alike."""
        return hashlib.sha256(json.dumps(self.identity(), sort_keys=True).encode()).hexdigest()[:12]

    @property
    def run_name(self) -> str:
        return f"{self.model}-{self.task}{self.map_size}-{self.profile}-{self.hash}"


# Fields that record how a configuration was written, not what trains: left out of its name.
PROVENANCE = ("recipe",)


def flat_fields() -> list[tuple[str, str, object]]:
    """(flat name, declared type, default) of every field, the data's first."""
    data = [(flat, f.type, f.default) for flat, f in zip(DATA_KEYS, fields(DataConfig))]
    return data + [(f.name, f.type, f.default) for f in fields(TrainConfig) if f.name != "data"]


def field_defaults() -> dict:
    """Each flat field's declared default (what a record that predates a field implicitly had)."""
    return {name: default for name, _, default in flat_fields()}


def _normal(kind: str, value):
    return float(value) if kind == "float" else value



def warmup_steps(cfg: TrainConfig, total_steps: int) -> int:
    """The steps of a cosine warm-up sized in steps: ``warmup_steps``, at most a tenth of the run's ``total_steps``
    (short runs, like smoke's, keep most of their steps)."""
    return min(cfg.warmup_steps, total_steps // 10)


def check_types(cfg) -> None:
    """Every field holds its declared type (an int field an int, not a bool or a float; a float field a finite
    number; a str field a str): one line naming the field otherwise. NaN and infinities are refused everywhere."""
    if not isinstance(cfg.data, DataConfig):
        raise SPTError(f"config key 'data' expects a DataConfig, got {type(cfg.data).__name__}")
    for name, kind, _ in flat_fields():
        check_type(name, kind, getattr(cfg, name))


def check_type(name: str, kind: str, value) -> None:
    """``value`` is of declared type ``kind``, or one line naming the field."""
    if (kind == "bool") != isinstance(value, bool) or (kind == "int" and not isinstance(value, int)) or (
            kind == "float" and not isinstance(value, (int, float))) or (kind == "str" and not isinstance(value, str)):
        raise SPTError(f"config key {name!r} expects {kind}, got {value!r} ({type(value).__name__})")
    if kind == "float" and not math.isfinite(value):
        raise SPTError(f"config key {name!r} must be a finite number, got {value!r}")


def _choice(name: str, value, choices) -> None:
    if value not in choices:
        raise SPTError(f"unknown {name} {value!r}; choose one of {', '.join(choices)}")


def coerce(name: str, text):
    """``text`` (a string, or a value from YAML or JSON) as the type of TrainConfig field ``name``: numbers in text
    are parsed, an int field takes an integral float, a float field an int (kept as given: see ``make_config``);
    lists, mappings, booleans for numbers, NaN and infinities are refused with one line."""
    types = {name: kind for name, kind, _ in flat_fields()}
    if name not in types:
        raise SPTError(f"unknown config key {name!r}; known keys: {', '.join(sorted(types))}")
    kind = types[name]
    if isinstance(text, (list, dict, tuple, set)) or text is None:
        raise SPTError(f"config key {name!r} expects {kind}, got {text!r}")
    if kind != "str" and isinstance(text, bool):
        raise SPTError(f"config key {name!r} expects {kind}, got {text!r}")
    if kind == "int" and isinstance(text, float):
        if not text.is_integer():
            raise SPTError(f"config key {name!r} expects int, got {text!r}")
        return int(text)
    if kind in ("int", "float") and isinstance(text, (int, float)):
        if not math.isfinite(text):
            raise SPTError(f"config key {name!r} must be a finite number, got {text!r}")
        return text
    if kind == "str" and not isinstance(text, str):
        raise SPTError(f"config key {name!r} expects str, got {text!r}")
    try:
        if kind == "int":
            return int(text)
        if kind == "float":
            value = float(text)
            if not math.isfinite(value):
                raise SPTError(f"config key {name!r} must be a finite number, got {text!r}")
            return value
        if kind == "bool":
            return {"true": True, "false": False, "1": True, "0": False}[str(text).lower()]
        return str(text)
    except (ValueError, KeyError):
        raise SPTError(f"config key {name!r} expects {kind}, got {text!r}") from None


def parse_overrides(items) -> dict:
    """``["lr=0.01", "epochs=3"]`` -> typed dict; malformed or unknown keys are errors."""
    out = {}
    for item in items or ():
        if "=" not in item:
            raise SPTError(f"override {item!r} is not key=value")
        key, value = item.split("=", 1)
        out[key.strip()] = coerce(key.strip(), value.strip())
    return out


def effective_train_maps(cfg: TrainConfig) -> int:
    """How many distinct training maps a run sees."""
    return min(cfg.num_train, cfg.train_maps) if cfg.train_maps else cfg.num_train
