"""What a profile and a recipe set, and ``make_config``: a profile's defaults, then its recipe's, then the sizing of
one setting (task, map size, planner), then the caller's overrides.

A recipe is a set of field values (the label is provenance, not part of a run's name); a profile sizes data and
budgets for a machine: ``smoke`` (CI, minutes), ``cpu`` (the committed results, hours on 2 cores), ``paper`` (the
report's full settings, for a GPU). To add a recipe, add its fields to ``RECIPE_DEFAULTS``; a recipe that only history
uses moves to ``HISTORY_RECIPES`` (its runs keep every field in their stored configs).
"""
from __future__ import annotations

from spt.config import TrainConfig, coerce, parse_overrides
from spt.errors import SPTError
from spt.names_choices import PROFILES

# Recipes: the field values a run is written with (the label is provenance; spt.config.TrainConfig.identity).
# "paper": what the reproduction reports the paper used (its code also clipped at 1.0).
# "fast": what reached accuracy fastest on a 2-core CPU in the first benchmarks (the lab notebook).
RECIPE_DEFAULTS = {
    "paper": dict(optimizer="sgd", lr=1.0, lr_schedule="step", lr_decay=0.9, warmup_steps=0, weight_decay=0.0,
                  batch_size=20, grad_clip=1.0, loss="mse_all", dropout=0.1, attn_dropout=0.1),
    "fast": dict(optimizer="adamw", lr=1e-3, lr_schedule="cosine", lr_decay=1.0, warmup_steps=300,
                 weight_decay=0.0, batch_size=32, grad_clip=1.0, loss="mse_free", dropout=0.0, attn_dropout=0.0),
    # "lean": the fast recipe plus the levers that won on validation in sweeps/archive/fast_levers.yaml: 4 heads of
    # dimension 16, feed-forward 256, pre-norm, the goal-relative 2-D encoding (size-agnostic), learning rate 2e-3,
    # hard cells weighted 5x more in the loss.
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
# "local": lean with the fixed 2-D ALiBi attention bias (sweeps/archive/attn_bias_levers.yaml); the ablation grid's
# and the matched sweeps' recipe of their time.
RECIPE_DEFAULTS["local"] = dict(RECIPE_DEFAULTS["lean"], attn_bias="alibi_2d")
# "local_l1": local with the unit-step (city-block) distance in its bias (sweeps/archive/fast_goal.yaml).
RECIPE_DEFAULTS["local_l1"] = dict(RECIPE_DEFAULTS["local"], attn_bias="alibi_l1")
# "detour_2head": local_l1 whose decoder predicts only the detour beyond each cell's unit-step distance to the goal
# (output_scale goal_l1, sweeps/archive/detour_levers.yaml), with 2 heads of dimension 32 (the bias's slopes 1 and
# 1/16: one stays local, one reaches across the map; sweeps/archive/detour_2head_sizes.yaml met every size goal):
# the smoke and cpu profiles' SPT recipe.
RECIPE_DEFAULTS["detour_2head"] = dict(RECIPE_DEFAULTS["local_l1"], output_scale="goal_l1", heads=2)
RECIPES = tuple(RECIPE_DEFAULTS)

# Recipes only history uses: their runs are stored, each with every field in its config, and the archived sweeps'
# CSVs name them (sweeps/archive/README.md). Kept so that a stored run's recipe label can be read back (the lab
# notebook prints what each set); make_config refuses to train under them.
HISTORY_RECIPES = {
    "local2": dict(RECIPE_DEFAULTS["local"], attn_bias="alibi_l1", heads=2),
    "detour": dict(RECIPE_DEFAULTS["local_l1"], output_scale="goal_l1"),
    "detour_1head": dict(RECIPE_DEFAULTS["local_l1"], output_scale="goal_l1", heads=1),
    "detour_layers": dict(RECIPE_DEFAULTS["local_l1"], output_scale="goal_l1", heads=1, attn_bias="alibi_l1_layers"),
    "detour_wide": dict(RECIPE_DEFAULTS["local_l1"], output_scale="goal_l1", heads=2, ff=512),
}
BASELINES = ("vin", "gppn")  # planners that predict action scores; their own recipe is "native"
OWN_RECIPE = {"vin": "native", "gppn": "native", "mapper": "mapper"}

# Profiles: smoke (CI, seconds to a minute; its 256 training and 32 test maps only exercise the code), cpu (the
# committed results), paper (the seed's full settings).
PROFILE_DEFAULTS = {
    "smoke": dict(recipe="detour_2head", num_train=256, num_val=64, num_test=32, epochs=2, evals_per_epoch=1),
    "cpu": dict(recipe="detour_2head", num_train=100_000, num_val=2_000, num_test=5_000, epochs=6, evals_per_epoch=4),
    "paper": dict(recipe="paper", num_train=100_000, num_val=5_000, num_test=5_000, epochs=40, evals_per_epoch=1),
}



def profile_recipe(profile: str, model: str = "spt") -> str:
    """The recipe a profile trains ``model`` with (a cell may keep the name of an older recipe with the same fields)."""
    if profile not in PROFILE_DEFAULTS:
        raise SPTError(f"unknown profile {profile!r}; choose one of {', '.join(PROFILES)}")
    return OWN_RECIPE.get(model, PROFILE_DEFAULTS[profile]["recipe"])


def recipe_fields(recipe: str) -> dict:
    """The fields a recipe sets (what the chapters print), a history recipe's included."""
    fields = RECIPE_DEFAULTS.get(recipe, HISTORY_RECIPES.get(recipe))
    if fields is None:
        raise SPTError(f"unknown recipe {recipe!r}; choose one of {', '.join(RECIPES)}")
    return dict(fields)


def check_recipe(recipe: str) -> None:
    """A recipe a run can be trained under now; a history recipe's refusal says where its runs are."""
    if recipe in HISTORY_RECIPES:
        raise SPTError(f"recipe {recipe!r} is history (sweeps/archive/README.md): its runs are stored with every field "
                       f"in their configs (spt runs --recipe {recipe}); train under one of {', '.join(RECIPES)}")
    if recipe not in RECIPE_DEFAULTS:
        raise SPTError(f"unknown recipe {recipe!r}; choose one of {', '.join(RECIPES)}")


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
    check_recipe(recipe)
    values.update(RECIPE_DEFAULTS[recipe], recipe=recipe)
    if profile == "paper" and model in BASELINES:
        values["epochs"] = 30  # the GPPN code's schedule
    values.update(DATA_PER_SETTING.get((profile, task, map_size), {}))
    values.update(PROFILE_PER_SETTING.get((profile, model, task, map_size), {}))
    values.update(dict(task=task, map_size=map_size, profile=profile, model=model, seed=seed))
    if model == "mapper":
        values.update(MAPPER_PER_PROFILE[profile])
    values.update(overrides)
    if model == "mapper" and not values.get("planner_run"):
        values["planner_run"] = make_config("nav", map_size, profile, "spt").run_name  # the profile's Table 1 cell
    if isinstance(values.get("init_from"), tuple):  # (task, size): this profile's run of the model there
        parent_task, parent_size = values["init_from"]  # under the same recipe, where the overrides name one
        parent = {"recipe": overrides["recipe"]} if "recipe" in overrides else None
        values["init_from"] = make_config(parent_task, parent_size, profile, model, seed, overrides=parent).run_name
    return TrainConfig.from_dict(values)



# The mapper's budget per profile: how many maps get rendered views (train / val / test) and epochs.
MAPPER_PER_PROFILE = {
    "smoke": dict(train_maps=16, val_maps=8, test_maps=8, epochs=1, evals_per_epoch=1),
    "cpu": dict(train_maps=2_000, val_maps=100, test_maps=500, epochs=4, evals_per_epoch=2),
    "paper": dict(train_maps=20_000, val_maps=500, test_maps=5_000, epochs=20, evals_per_epoch=1, image_size=64),
}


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
    ("cpu", "spt", "nav", 15): dict(train_maps=70_000, epochs=2, val_maps=1_000, budget_minutes=19.0),
    ("cpu", "spt", "nav", 30): dict(train_maps=60_000, epochs=1, val_maps=200, batch_size=16, budget_minutes=29.0,
                                    warmup_frac=0.1, init_from=("nav", 15)),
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
