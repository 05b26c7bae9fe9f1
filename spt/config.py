"""One frozen configuration per training run, the three profiles, and type-checked overrides."""
from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass, fields

from .datasets import DataConfig, check_map_size, check_task
from .errors import SPTError
from .names import check_name
from .models.spt import ATTN_BIASES, NORMS, OUTPUT_SCALES, POS_ENCODINGS

from .names_choices import MODELS, PROFILES  # noqa: E402
MAPPER_LOSSES = ("planning", "map", "sparse", "noisy")
AUGMENTS = ("none", "d8")
PRECISIONS = ("fp32", "bf16")

RECIPES = ("paper", "fast", "lean", "local", "local2", "local_l1", "detour", "detour_1head", "detour_layers", "detour_wide", "detour_2head", "native", "mapper")
BASELINES = ("vin", "gppn")  # planners that predict action scores; their own recipe is "native"
OWN_RECIPE = {"vin": "native", "gppn": "native", "mapper": "mapper"}


@dataclass(frozen=True)
class TrainConfig:
    """Task, data, model, recipe and seed: everything that determines a run's result."""
    # task and data
    task: str = "nav"
    map_size: int = 15
    max_obstacles: int = 5
    num_train: int = 100_000
    num_val: int = 5_000
    num_test: int = 5_000
    data_seed: int = 0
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
    depth_noise: float = 0.0    # std of Gaussian noise on depth, in cells (training and evaluation)
    label_noise: float = 0.0    # std of Gaussian noise on the distance targets, in steps (mapper_loss=noisy)
    sparse_paths: int = 4       # optimal paths per map whose cells carry a target (mapper_loss=sparse)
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
        if self.recipe not in RECIPES:
            raise SPTError(f"unknown recipe {self.recipe!r}; choose one of {', '.join(RECIPES)}")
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
        if self.model == "mapper":
            if self.task != "nav":
                raise SPTError("the mapper works on navigation maps (first-person views need a floor plan)")
            if self.mapper_loss == "noisy" and not self.label_noise > 0:
                raise SPTError("mapper_loss=noisy needs label_noise > 0")
            if not 8 <= self.image_size <= 256:
                raise SPTError(f"image_size must be from 8 to 256 pixels, got {self.image_size}")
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
                     "depth_noise", "label_noise", "test_maps", "budget_minutes", "threads"):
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

    @property
    def data(self) -> DataConfig:
        return DataConfig(self.task, self.map_size, self.max_obstacles, self.num_train, self.num_val,
                          self.num_test, self.data_seed)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    def identity(self) -> dict:
        """What names the run: every field that differs from its declared default, with int and float fields
        normalised to their declared type (``budget_minutes`` 19 and 19.0 are one value). The recipe label is
        provenance, not identity: a recipe is only a set of field values, and the fields are here."""
        return {f.name: _normal(f, getattr(self, f.name)) for f in fields(self)
                if f.name not in PROVENANCE and _normal(f, getattr(self, f.name)) != _normal(f, f.default)}

    @property
    def hash(self) -> str:
        """Twelve hex digits of the SHA-256 of ``identity()``: equal configurations, however written, hash alike."""
        return hashlib.sha256(json.dumps(self.identity(), sort_keys=True).encode()).hexdigest()[:12]

    @property
    def run_name(self) -> str:
        return f"{self.model}-{self.task}{self.map_size}-{self.profile}-{self.hash}"


# Fields that record how a configuration was written, not what trains: left out of its name.
PROVENANCE = ("recipe",)


def field_defaults() -> dict:
    """Each field's declared default (what a record that predates a field implicitly had)."""
    return {f.name: f.default for f in fields(TrainConfig)}


def _normal(f, value):
    return float(value) if f.type == "float" else value


# Recipes. "paper": what the reproduction reports the paper used (its code also clipped at 1.0).
# "fast": what reached accuracy fastest on a 2-core CPU in our benchmarks (see the models chapter).
RECIPE_DEFAULTS = {
    "paper": dict(optimizer="sgd", lr=1.0, lr_schedule="step", lr_decay=0.9, warmup_steps=0, weight_decay=0.0,
                  batch_size=20, grad_clip=1.0, loss="mse_all", dropout=0.1, attn_dropout=0.1),
    "fast": dict(optimizer="adamw", lr=1e-3, lr_schedule="cosine", lr_decay=1.0, warmup_steps=300,
                 weight_decay=0.0, batch_size=32, grad_clip=1.0, loss="mse_free", dropout=0.0, attn_dropout=0.0),
    # "lean": the fast recipe plus the levers that won on validation in sweeps/archive/fast_levers.yaml (the models
    # chapter's "what made it fast"): 4 heads of dimension 16, feed-forward 256, pre-norm, the goal-relative
    # 2-D encoding (size-agnostic), learning rate 2e-3, hard cells weighted 5x more in the loss.
    "lean": dict(optimizer="adamw", lr=2e-3, lr_schedule="cosine", lr_decay=1.0, warmup_steps=300,
                 weight_decay=0.0, batch_size=32, grad_clip=1.0, loss="mse_free", dropout=0.0, attn_dropout=0.0,
                 heads=4, ff=256, norm="pre", pos_encoding="goal_2d", hard_weight=5.0),
    # VIN/GPPN as in the GPPN code: cross-entropy on optimal actions, RMSprop lr 1e-3 eps 1e-6, batch 32, clip 40.
    "native": dict(optimizer="rmsprop", lr=1e-3, lr_schedule="constant", lr_decay=1.0, warmup_steps=0,
                   weight_decay=0.0, batch_size=32, grad_clip=40.0, loss="ce_action", dropout=0.0),
    # the mapper: AdamW on its own weights (the SPT it plans with stays frozen)
    "mapper": dict(optimizer="adamw", lr=1e-3, lr_schedule="cosine", lr_decay=1.0, warmup_steps=50,
                   weight_decay=0.0, batch_size=8, grad_clip=1.0, loss="mse_free", dropout=0.0),
}

# "local": the lean recipe with the fixed 2-D ALiBi attention bias (each head penalises attention by the distance
# between two cells), which won on validation in sweeps/archive/attn_bias_levers.yaml.
RECIPE_DEFAULTS["local"] = dict(RECIPE_DEFAULTS["lean"], attn_bias="alibi_2d")
# "local2": the local recipe with the two changes that beat it on validation hard-cell accuracy in
# sweeps/archive/bias_shape_levers.yaml (20 000 maps, 3 seeds): the unit-step distance in the bias, and 2 heads of dimension 32
# (ALiBi slopes 1 and 1/16; the training benchmark's fastest model lever, about 1.26x per step). sweeps/archive/fast_goal.yaml
# tests the combination at the cpu profile's budget.
RECIPE_DEFAULTS["local2"] = dict(RECIPE_DEFAULTS["local"], attn_bias="alibi_l1", heads=2)
# "local_l1": the local recipe with the unit-step (city-block) distance in its bias and nothing else changed; the
# point sweeps/archive/fast_goal.yaml chose on validation hard-cell accuracy at the cpu profile's budget (local2's 2 heads
# fell behind there), and the smoke and cpu profiles' SPT recipe until the detour recipe.
RECIPE_DEFAULTS["local_l1"] = dict(RECIPE_DEFAULTS["local"], attn_bias="alibi_l1")
# "detour": the local_l1 recipe whose decoder predicts only the detour beyond each cell's unit-step distance to the
# goal (output_scale goal_l1), the lever that carried an M=15 run to larger maps unchanged in sweeps/archive/detour_levers.yaml;
# the smoke and cpu profiles' SPT recipe after local_l1 and until detour_2head (its cells: sweeps/archive/detour_sizes.yaml and
# the 4-head manipulation cells, other runs now).
RECIPE_DEFAULTS["detour"] = dict(RECIPE_DEFAULTS["local_l1"], output_scale="goal_l1")
# "detour_1head": the detour recipe with 1 head of dimension 64 instead of 4 of dimension 16 (its unit-step bias then
# has the one slope 1). As accurate per map at M=15 and unchanged at M=30 and M=50 in sweeps/archive/detour_heads.yaml (three
# seeds), with about 1.5x the maps per CPU-second there; the head count the training benchmark measures closest to
# the fp32 matmul peak (the fused CPU attention kernel is slowest at small head dimensions).
RECIPE_DEFAULTS["detour_1head"] = dict(RECIPE_DEFAULTS["detour"], heads=1)
# "detour_layers": the one-head recipe whose head takes the slopes 1 and 1/16 in turn over the layers (attn_bias
# alibi_l1_layers), the two-head recipe's pair of slopes at one head's cost: one head alone cannot both stay local at
# M=15 and reach across M=50 (sweeps/archive/detour_1head_reach.yaml), two heads can (sweeps/archive/detour_2head_sizes.yaml) but
# train slower. sweeps/archive/detour_1head_layers.yaml trains it across sizes as the profile's cells would train; its M=15
# run lost the hard cells on validation (87.09 %, against about 91 % for one head and for two), so the chain stopped.
RECIPE_DEFAULTS["detour_layers"] = dict(RECIPE_DEFAULTS["detour_1head"], attn_bias="alibi_l1_layers")
# "detour_wide": the detour recipe with 2 heads (slopes 1 and 1/16) and a feed-forward of 512 instead of 256. Two
# heads meet every accuracy goal across sizes (sweeps/archive/detour_2head_sizes.yaml) but measure about 0.48 of the fp32
# matmul peak; the wider feed-forward adds work in larger products (the training benchmark's heads_2_ff_512 lever
# measures what it reaches), at about a third fewer maps/s at M=15 (at M=50 attention dominates and it costs less).
# sweeps/archive/detour_wide_sizes.yaml trains it across sizes as the profile's cells would train; the lever measured 0.51
# against two heads' 0.57 in the same benchmark, no gain, so the chain stopped after M=15.
RECIPE_DEFAULTS["detour_wide"] = dict(RECIPE_DEFAULTS["detour"], heads=2, ff=512)
# "detour_2head": the detour recipe with 2 heads of dimension 32 (the unit-step bias's slopes 1 and 1/16). Trained as
# the profile's cells train it meets every accuracy goal across sizes (sweeps/archive/detour_2head_sizes.yaml, under the
# detour recipe's name with heads 2); the training benchmark has measured it at 0.48 and 0.57 of the fp32 matmul peak
# (medians of 3 turns, two sittings). sweeps/archive/detour_2head_manip.yaml trains its manipulation cells and
# sweeps/archive/detour_2head_cells.yaml its navigation cells under its own name: the smoke and cpu profiles' SPT recipe since.
RECIPE_DEFAULTS["detour_2head"] = dict(RECIPE_DEFAULTS["detour"], heads=2)

# Profiles: smoke (CI, seconds to a minute), cpu (the committed results), paper (the seed's full settings).
PROFILE_DEFAULTS = {
    "smoke": dict(recipe="detour_2head", num_train=512, num_val=128, num_test=128, epochs=2, evals_per_epoch=1),
    "cpu": dict(recipe="detour_2head", num_train=100_000, num_val=2_000, num_test=5_000, epochs=6, evals_per_epoch=4),
    "paper": dict(recipe="paper", num_train=100_000, num_val=5_000, num_test=5_000, epochs=40, evals_per_epoch=1),
}


def warmup_steps(cfg: TrainConfig, total_steps: int) -> int:
    """The steps of a cosine warm-up sized in steps: ``warmup_steps``, at most a tenth of the run's ``total_steps``
    (short runs, like smoke's, keep most of their steps)."""
    return min(cfg.warmup_steps, total_steps // 10)


def profile_recipe(profile: str, model: str = "spt") -> str:
    """The recipe a profile trains ``model`` with (a cell may keep the name of an older recipe with the same fields)."""
    if profile not in PROFILE_DEFAULTS:
        raise SPTError(f"unknown profile {profile!r}; choose one of {', '.join(PROFILES)}")
    return OWN_RECIPE.get(model, PROFILE_DEFAULTS[profile]["recipe"])


def recipe_fields(recipe: str) -> dict:
    """The fields a recipe sets (what the models chapter prints)."""
    if recipe not in RECIPE_DEFAULTS:
        raise SPTError(f"unknown recipe {recipe!r}; choose one of {', '.join(RECIPES)}")
    return dict(RECIPE_DEFAULTS[recipe])


def check_types(cfg) -> None:
    """Every field holds its declared type (an int field an int, not a bool or a float; a float field a finite
    number; a str field a str): one line naming the field otherwise. NaN and infinities are refused everywhere."""
    for f in fields(cfg):
        value = getattr(cfg, f.name)
        if isinstance(value, bool) or (f.type == "int" and not isinstance(value, int)) or (
                f.type == "float" and not isinstance(value, (int, float))) or (f.type == "str" and not isinstance(value, str)):
            raise SPTError(f"config key {f.name!r} expects {f.type}, got {value!r} ({type(value).__name__})")
        if f.type == "float" and not math.isfinite(value):
            raise SPTError(f"config key {f.name!r} must be a finite number, got {value!r}")


def _choice(name: str, value, choices) -> None:
    if value not in choices:
        raise SPTError(f"unknown {name} {value!r}; choose one of {', '.join(choices)}")


def coerce(name: str, text):
    """``text`` (a string, or a value from YAML or JSON) as the type of TrainConfig field ``name``: numbers in text
    are parsed, an int field takes an integral float, a float field an int (kept as given: see ``make_config``);
    lists, mappings, booleans for numbers, NaN and infinities are refused with one line."""
    types = {f.name: f.type for f in fields(TrainConfig)}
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


def make_config(task="nav", map_size=15, profile="cpu", model="spt", seed=0, overrides=None) -> TrainConfig:
    """Defaults of the profile and its recipe, then the overrides (a dict or ``key=value`` strings)."""
    if profile not in PROFILES:
        raise SPTError(f"unknown profile {profile!r}; choose one of {', '.join(PROFILES)}")
    if not isinstance(overrides, dict):
        overrides = parse_overrides(overrides)
    # typed as the fields are declared (unknown keys fail here too); init_from may be a (task, size) pair
    overrides = {k: v if k == "init_from" and isinstance(v, tuple) else coerce(k, v) for k, v in overrides.items()}
    values = dict(PROFILE_DEFAULTS[profile])
    recipe = overrides.get("recipe", profile_recipe(profile, model))
    if recipe not in RECIPE_DEFAULTS:
        raise SPTError(f"unknown recipe {recipe!r}; choose one of {', '.join(RECIPES)}")
    values.update(RECIPE_DEFAULTS[recipe], recipe=recipe)
    if profile == "paper" and model in BASELINES:
        values["epochs"] = 30  # the GPPN code's schedule
    values.update(DATA_PER_SETTING.get((profile, task, map_size), {}))
    values.update(PROFILE_PER_SETTING.get((profile, model, task, map_size), {}))
    values.update(RECIPE_PER_SETTING.get((profile, model, task, map_size, recipe), {}))
    values.update(dict(task=task, map_size=map_size, profile=profile, model=model, seed=seed))
    if model == "mapper":
        values.update(MAPPER_PER_PROFILE[profile])
    values.update(overrides)
    if model == "mapper" and not values.get("planner_run"):
        planner = {"recipe": MAPPER_PLANNER_RECIPE[profile]} if profile in MAPPER_PLANNER_RECIPE else {}
        values["planner_run"] = make_config("nav", map_size, profile, "spt", overrides=planner).run_name
    if isinstance(values.get("init_from"), tuple):  # (task, size): this profile's run of the model there
        parent_task, parent_size = values["init_from"]  # under the same recipe, where the overrides name one
        parent = {"recipe": overrides["recipe"]} if "recipe" in overrides else None
        values["init_from"] = make_config(parent_task, parent_size, profile, model, seed, overrides=parent).run_name
    return TrainConfig(**values)


# The recipe of the frozen SPT a profile's mapper plans with, where it is not the profile's own: the cpu profile's
# mappers were trained against its lean-recipe navigation M=15 run, before the local recipe replaced it.
MAPPER_PLANNER_RECIPE = {"cpu": "lean"}

# The mapper's budget per profile: how many maps get rendered views (train / val / test) and epochs.
MAPPER_PER_PROFILE = {
    "smoke": dict(train_maps=16, val_maps=8, test_maps=8, epochs=1, evals_per_epoch=1),
    "cpu": dict(train_maps=2_000, val_maps=100, test_maps=500, epochs=4, evals_per_epoch=2),
    "paper": dict(train_maps=20_000, val_maps=500, test_maps=5_000, epochs=20, evals_per_epoch=1, image_size=64),
}


def effective_train_maps(cfg: TrainConfig) -> int:
    """How many distinct training maps a run sees."""
    return min(cfg.num_train, cfg.train_maps) if cfg.train_maps else cfg.num_train


# Per-setting data of the cpu profile, shared by every planner of the setting (so one test split
# scores a whole Table 1 column). The large settings get smaller test splits: scoring GPPN on one
# M=50 map costs ~0.35 s on 2 cores (`spt bench planners`).
DATA_PER_SETTING: dict = {
    ("cpu", "nav", 30): dict(num_test=1_000),
    ("cpu", "nav", 50): dict(num_train=20_000, num_val=500, num_test=500),
    ("cpu", "manip", 36): dict(num_train=20_000, num_val=500, num_test=500),
}

# Per-setting sizing of the cpu profile, from measured throughput (`spt bench planners`, stored in
# data/bench/planners.json; maps/s are for 2 cores). Key: (profile, model, task, map_size).
# The whole table re-trains in about four hours on a 2-core CPU; every cell is far from the paper
# profile's 100k maps x 40 (SPT) / 30 (VIN, GPPN) epochs, and the book says so per cell.
# Two levers, both stated in the book: VIN uses 10 Q channels (Tamar et al.'s grid-world VIN;
# the GPPN code's 600 cost 15x more) and GPPN 64 hidden channels (the authors' 150 cost 3x more);
# at M=50 and manipulation M=36 (and SPT and GPPN at M=30) a planner is fine-tuned from its own run one size
# down, as the paper's size-generalisation claim invites, instead of trained from scratch.
_VIN = dict(q_channels=10)
_GPPN = dict(hidden=64)
PROFILE_PER_SETTING: dict = {
    # SPT, detour_2head recipe (the detour recipe with 2 heads; the detour recipe: ~115 maps/s at M=15 and ~19 at M=30
    # on 2 cores in a fast sitting, ~1 at M=50, where the attention bias, heads x 2500 x 2500 per layer, makes a step
    # about 1.5x slower than without it). The detour output was chosen on validation in sweeps/archive/detour_levers.yaml (three
    # seeds, at M=15 and unchanged at M=30 and M=50), two heads in sweeps/archive/detour_2head_sizes.yaml; every cell is
    # trained to the budget issue 10 sets for it: nav M=15 from scratch to 19 minutes (the 20-minute goal, leaving the
    # last validation's margin), the fine-tunes at M=30 and M=50 to 29 of the 30 CPU-minutes per size, so that the
    # budget holds in a slow sitting too (sittings have differed 2x in maps per CPU-second). These are the runs of
    # sweeps/archive/detour_2head_cells.yaml and sweeps/archive/detour_2head_manip.yaml. The 4-head detour cells they replace
    # (sweeps/archive/detour_sizes.yaml) and the local_l1 cells before them (nav M=15 on 70 000 maps x 2 epochs, 40 minutes;
    # sweeps/archive/local_l1_sizes.yaml) stay in the store as other runs.
    # The detour recipe's own sizing is in RECIPE_PER_SETTING below, so that sweeps naming another recipe keep theirs.
    ("cpu", "spt", "nav", 15): dict(train_maps=70_000, epochs=2, val_maps=1_000),
    ("cpu", "spt", "nav", 30): dict(train_maps=60_000, epochs=1, val_maps=200, batch_size=16, budget_minutes=29.0,
                                    init_from=("nav", 15)),
    # M=50 trains about 1 map/s, so 29 minutes hold about 200 steps of 8 maps: its warmup is a tenth of the budget
    # (a 300-step warmup never ended: run spt-nav50-cpu-c1df1b4f2e11 spent its whole budget inside it), and it is
    # validated 4 times instead of 8 (100 maps at M=50 cost about half a CPU-minute each).
    ("cpu", "spt", "nav", 50): dict(train_maps=20_000, epochs=1, val_maps=100, batch_size=8, budget_minutes=29.0,
                                    init_from=("nav", 30), warmup_frac=0.1, budget_evals=4),
    # Manipulation, the profile's recipe (its unit-step distance the shorter way round the torus), sized in maps:
    # M=18 from scratch (the lean recipe's goal-relative encoding leaves the mean-distance solution at once; the old
    # fast recipe from scratch never did: run spt-manip18-cpu-e63b7325cf65), M=36 fine-tuned from it. The cells they replace stay in the store as other runs.
    ("cpu", "spt", "manip", 18): dict(train_maps=50_000, epochs=1, val_maps=500),
    ("cpu", "spt", "manip", 36): dict(train_maps=5_000, epochs=1, val_maps=100, batch_size=8, init_from=("manip", 18)),
    # VIN, native recipe, 10 Q channels (~1060 maps/s at M=15, ~120 at M=30, ~30 at M=50, ~430 at M=18, ~46 at M=36)
    ("cpu", "vin", "nav", 15): dict(_VIN, epochs=2, val_maps=500),
    ("cpu", "vin", "nav", 30): dict(_VIN, train_maps=30_000, epochs=1, val_maps=200),
    ("cpu", "vin", "nav", 50): dict(_VIN, train_maps=5_000, epochs=1, val_maps=100, init_from=("nav", 30)),
    ("cpu", "vin", "manip", 18): dict(_VIN, epochs=1, val_maps=500),
    ("cpu", "vin", "manip", 36): dict(_VIN, train_maps=8_000, epochs=1, val_maps=100, init_from=("manip", 18)),
    # GPPN, native recipe, 64 hidden channels (~38 maps/s at M=15, ~5 at M=30, ~1.1 at M=50, ~16 at M=18, ~2 at M=36)
    ("cpu", "gppn", "nav", 15): dict(_GPPN, train_maps=20_000, epochs=1, val_maps=500),
    ("cpu", "gppn", "nav", 30): dict(_GPPN, train_maps=2_000, epochs=1, val_maps=100, init_from=("nav", 15)),
    ("cpu", "gppn", "nav", 50): dict(_GPPN, train_maps=320, epochs=1, val_maps=50, batch_size=8,
                                     init_from=("nav", 30)),
    ("cpu", "gppn", "manip", 18): dict(_GPPN, train_maps=6_000, epochs=1, val_maps=500),
    ("cpu", "gppn", "manip", 36): dict(_GPPN, train_maps=800, epochs=1, val_maps=100, batch_size=16,
                                       init_from=("manip", 18)),
}

# Sizing of one recipe at one setting, over PROFILE_PER_SETTING's; key: (profile, model, task, map_size, recipe).
# The cpu profile's detour cells: nav M=15 from scratch to 19 minutes of the 20-minute goal, and the M=30 fine-tune's
# warm-up a tenth of its budget, as sweeps/archive/detour_sizes.yaml trained them (budget_minutes 19 is an int, as the sweep
# file gave it: the hash reads 19 and 19.0 as different runs).
# Every recipe of the detour family is sized the same way, so that its sweep's runs are the profile's cells.
DETOUR_RECIPES = ("detour", "detour_1head", "detour_layers", "detour_2head", "detour_wide")
RECIPE_PER_SETTING: dict = {}
for _recipe in DETOUR_RECIPES:
    RECIPE_PER_SETTING[("cpu", "spt", "nav", 15, _recipe)] = dict(budget_minutes=19)
    RECIPE_PER_SETTING[("cpu", "spt", "nav", 30, _recipe)] = dict(warmup_frac=0.1)
# the learning rate the one-head M=50 fine-tune chose on validation (sweeps/archive/detour_1head_m50_lr.yaml)
RECIPE_PER_SETTING[("cpu", "spt", "nav", 50, "detour_layers")] = dict(lr=0.001)
