import math

import numpy as np
import pytest

from spt.data.datasets import generate
from spt.report.strata import detour_ratio, obstacle_counts, strata_rows, strata_table
from helpers import TINY_RUN


def test_obstacle_counts_merge_touching_cells_and_wrap_on_a_torus():
    o = np.zeros((3, 6, 6), dtype=np.uint8)
    o[0, 1, 1] = o[0, 1, 2] = 1          # one region of two cells
    o[0, 4, 4] = 1                         # and another
    o[1, 2, 0] = o[1, 2, 5] = 1            # two regions on a plane, one on a torus
    assert list(obstacle_counts(o)) == [2, 2, 0]
    assert list(obstacle_counts(o, wrap=True)) == [2, 1, 0]


def test_detour_ratio_is_one_without_obstacles_and_grows_around_a_wall():
    d = generate("nav", 9, 1, seed=0, max_obstacles=0, progress=False)
    r = detour_ratio(d.labels, d.goals, d.wrap)
    assert np.nanmax(r) == pytest.approx(1.0) and np.isnan(r.reshape(-1)[d.goals[0]])
    walled = np.array([[[4, -1, 4], [3, -1, 3], [2, 1, 0]]])
    r = detour_ratio(walled, np.array([8]), wrap=False)
    assert r[0, 0, 0] == pytest.approx(1.0) and r[0, 1, 2] == pytest.approx(3.0)


def test_strata_of_the_true_distances_are_all_right():
    d = generate("nav", 11, 40, seed=1, progress=False)
    rows = strata_rows("oracle", d.labels.astype(float), d)
    assert all(r["action_accuracy"] == 100.0 for r in rows if r["cells"])
    assert sum(r["maps"] for r in rows if r["stratum"] == "obstacle regions") == 40
    counted = int((d.labels >= 1).sum())
    assert sum(r["cells"] for r in rows if r["stratum"] == "detour ratio") == counted
    table = strata_table(__import__("pandas").DataFrame(rows), "detour ratio")
    assert list(table.columns) == ["detour ratio", "maps", "cells", "oracle"]


def test_obstacle_transfer_scores_each_trained_run_on_each_test_split(tmp_data):
    import pandas as pd

    from spt.recipes import make_config
    from spt.store import RunStore
    from spt.report.strata import obstacle_transfer
    from spt.training.train import train
    cfg = make_config("nav", 15, "smoke", overrides=dict(num_train=48, num_val=16, num_test=16, d_model=16, heads=2,
                                                         layers=1, ff=32, epochs=1, batch_size=16))
    rec = train(cfg, RunStore(), progress=False)
    points = pd.DataFrame([dict(label="default", axis=None, value=None, run=rec["name"],
                                action_accuracy=rec["metrics"]["action_accuracy"])])
    t = obstacle_transfer(points, tested_on=(5, 10), profile="smoke")
    assert list(t["tested on"]) == ["<= 5 obstacles", "<= 10 obstacles", "<= 5 obstacles", "<= 10 obstacles"]
    assert list(t["seeds"]) == [1, 1, 0, 0] and t["action %"].iloc[2] == "not run"
    assert 0 < float(t["action %"].iloc[1]) <= 100
    assert list(t["not scored"]) == [0, 0, 0, 0]
    (RunStore().root / rec["name"] / "best.pt").unlink()
    again = obstacle_transfer(points, tested_on=(5, 10), profile="smoke")  # from the evaluation store
    assert again.equals(t)
    later = obstacle_transfer(points, tested_on=(5, 15), profile="smoke")  # not stored, no checkpoint to score it
    assert list(later["seeds"]) == [1, 0, 0, 0] and list(later["not scored"]) == [0, 1, 0, 0]
    assert later["action %"].iloc[1] == "no checkpoint here" and later["action %"].iloc[2] == "not run"


def test_claim2_detours_are_a_record_of_each_planners_loss():
    import pandas as pd

    from spt.report.judgements import claim2_verdict, judge_detours
    from spt.report.strata import DETOUR_LABELS
    rows = []
    for name, accs in (("SPT", (99.0, 97.0)), ("VIN", (98.0, 90.0)), ("GPPN", (99.0, 98.5)),
                       ("Euclidean heuristic", (100.0, 60.0))):
        for b, a in zip((DETOUR_LABELS[0], DETOUR_LABELS[-1]), accs):
            rows.append(dict(predictor=name, stratum="detour ratio", bin=b, action_accuracy=a))
    j = judge_detours(pd.DataFrame(rows))
    assert set(j.drops) == {"SPT", "VIN", "GPPN"}  # reference predictors are not planners
    assert j.lost == {"SPT": 2.0, "VIN": 8.0, "GPPN": 0.5}
    assert j.spt_loses_less_than == ("VIN",) and j.spt_loses_more_than == ("GPPN",)
    text = claim2_verdict(pd.DataFrame(rows), {"verdict": "Mazes: not run yet."})
    assert "less than VIN but more than GPPN" in text and text.endswith("Mazes: not run yet.")
    assert judge_detours(pd.DataFrame(rows[2:])).spt_loses_less_than == ()  # no SPT run: nothing to compare
    from spt.report.verdicts import Verdict
    word = Verdict("2.", "mazes", "", "", "inconclusive", "VIN not learned at this budget")
    assert claim2_verdict(pd.DataFrame(rows), {"verdict": "Mazes."}, word).startswith(
        "**Inconclusive** (VIN not learned at this budget). From cells with no detour")
    from spt.report.comparisons import Comparison
    decided = Verdict("2.", "mazes", "", "", "not supported", "SPT behind GPPN", comparisons=(
        Comparison("SPT", "VIN", "hard_action_accuracy", -5.2, -87.78, 77.37, True),
        Comparison("SPT", "GPPN", "hard_action_accuracy", -9.13, -15.17, -3.09, True),
        Comparison("SPT", "GPPN", "action_accuracy", -1.95, -2.47, -1.44, True)))
    text = claim2_verdict(pd.DataFrame(rows), {"verdict": "every metric", "budget": 40.0}, decided)
    assert text.endswith("On mazes (40 CPU-minutes a run), SPT minus each baseline on hard cells: VIN -5.20 "
                         "(-87.78 to +77.37), GPPN -9.13 (-15.17 to -3.09).") and "every metric" not in text


def test_the_twelve_layer_verdict_reads_a_collapse_off_the_stored_points(monkeypatch):
    import pandas as pd

    from spt.report import ablations
    monkeypatch.setattr("spt.report.ablations.score", lambda *a, **k: {"metrics": {"action_accuracy": 51.9}})
    rows = [dict(label="default", axis=None, value=None, recipe="lean", action_accuracy=a, val_loss=0.1, minutes=4.0)
            for a in (98.0, 98.2)]
    rows += [dict(label="layers 12, paper", axis="layers", value=12, recipe="paper", action_accuracy=a, val_loss=40.0,
                  minutes=9.0) for a in (52.0, 53.0)]
    text = ablations.twelve_layer_verdict(pd.DataFrame(rows))
    assert "collapse as the reproduction's run did" in text and "51.90 %" in text and "5 layers learns" not in text
    control = [dict(label="layers 5, paper", axis="layers", value=5, recipe="paper", action_accuracy=a, val_loss=1.5,
                    minutes=5.0) for a in (90.0, 91.0)]
    assert "The same recipe at 5 layers stays well above chance (90.50 %), so it is the depth" in ablations.twelve_layer_verdict(pd.DataFrame(rows + control))
    control = [dict(r, action_accuracy=52.0) for r in control]
    assert "the collapse comes from the recipe" in ablations.twelve_layer_verdict(pd.DataFrame(rows + control))
    rows[2]["action_accuracy"] = rows[3]["action_accuracy"] = 97.0
    assert "not reproduced here" in ablations.twelve_layer_verdict(pd.DataFrame(rows))
    assert ablations.twelve_layer_verdict(pd.DataFrame(rows[:2])) == "Neither 12-layer point is stored yet."


def test_axis_findings_name_only_differences_that_survive_the_correction():
    import pandas as pd

    from spt.report.ablations import axis_findings
    def pt(label, axis, value, acc, hard):
        return dict(label=label, axis=axis, value=value, recipe="lean", action_accuracy=acc, hard_action_accuracy=hard)
    rows = [pt("default", None, None, a, h) for a, h in ((97.0, 40.0), (97.2, 41.0), (97.1, 40.5))]
    rows += [pt("d_model 128", "d_model", 128, a, h) for a, h in ((98.0, 50.0), (98.1, 51.0), (98.2, 50.5))]
    rows += [pt("d_model 32", "d_model", 32, a, h) for a, h in ((96.5, 40.2), (97.6, 40.9), (97.2, 40.4))]
    rows += [pt("heads 8", "heads", 8, 97.1, 40.0)]  # one seed: undecided
    text = axis_findings(pd.DataFrame(rows))
    assert "d_model 128 raises action accuracy by 1.00 points" in text
    assert "d_model 128 raises hard-cell accuracy by 10.00 points" in text and "d_model 32 raises" not in text
    assert "d_model 32 moves neither" in text
    assert "heads 8, 16: fewer than two seeds stored, undecided." in text  # heads 4 is the lean grid's default
    from spt.report.ablations import grid_base
    assert grid_base(pd.DataFrame(rows)).heads == 4 and grid_base(pd.DataFrame(rows)).recipe == "lean"
    rows = [r for r in rows if r["label"] != "d_model 128"]
    text = axis_findings(pd.DataFrame(rows))
    assert "d_model 32 moves neither action nor hard-cell accuracy significantly from d_model 64." in text
    assert "d_model 128: fewer than two seeds stored, undecided." in text and "No tested value" not in text
    flat = [r for r in rows if r["label"] in ("default", "d_model 32")]
    flat += [pt("d_model 128", "d_model", 128, a, h) for a, h in ((97.3, 40.1), (96.9, 41.2), (97.1, 40.0))]
    assert ("No tested value of d_model (from 64) moves action or hard-cell accuracy significantly."
            in axis_findings(pd.DataFrame(flat)))
    flat += [pt("heads 8", "heads", 8, a, h) for a, h in ((97.2, 40.3), (97.0, 40.9), (97.1, 40.2))]
    flat += [pt("heads 16", "heads", 16, a, h) for a, h in ((97.1, 40.6), (97.2, 40.1), (97.0, 41.0))]
    assert ("No tested value of d_model (from 64) or heads (from 4) moves action or hard-cell accuracy significantly."
            in axis_findings(pd.DataFrame(flat)))


def test_the_fast_goal_counts_every_stage_of_a_curriculum(tmp_data):
    import pandas as pd

    from spt.recipes import make_config
    from spt.report.levers import at_size, fast_goal_choice, fast_goal_md
    from spt.store import RunStore
    from spt.training.train import train
    tiny = dict(TINY_RUN)
    store = RunStore()
    small = train(make_config("nav", 7, "smoke", overrides=tiny), store, progress=False)
    child = train(make_config("nav", 9, "smoke", overrides=dict(tiny, init_from=small["name"])), store, progress=False)
    rows = pd.DataFrame([
        dict(label="scratch", run="x", train_seconds=600.0, action_accuracy=99.5, hard_action_accuracy=91.0,
             val_action_accuracy=99.0, val_hard_action_accuracy=80.0),
        dict(label="stage 1", map_size=7, run=small["name"], train_seconds=small["train_seconds"], action_accuracy=1.0,
             hard_action_accuracy=1.0, val_action_accuracy=99.9, val_hard_action_accuracy=99.9),
        dict(label="curriculum", run=child["name"], train_seconds=1000.0, action_accuracy=99.5,
             hard_action_accuracy=92.0, val_action_accuracy=99.0, val_hard_action_accuracy=85.0)])
    shown = at_size(rows, 9)
    assert list(shown["label"]) == ["scratch", "curriculum"]  # the small-map stage is not compared
    text = fast_goal_md(shown, dict(minutes=20.0, action=99.0, hard=90.0), store)
    total = (1000.0 + small["train_seconds"]) / 60  # 16.7 minutes and the small stage's few seconds
    assert text.startswith("Chosen on validation (among the points trained within 20 minutes): curriculum")
    assert f"after {total:.1f} minutes" in text and "20 minutes: met." in text
    # minutes are part of the goal: a point over them is not chosen while one within them is stored
    tight = fast_goal_md(shown, dict(minutes=16.0, action=99.0, hard=90.0), store)
    assert tight.startswith("Chosen on validation (among the points trained within 16 minutes): scratch")
    assert "after 10.0 minutes" in tight and tight.endswith("16 minutes: met.")
    assert "not met (hard cells missed)" in fast_goal_md(shown, dict(minutes=16.0, action=99.0, hard=95.0), store)
    # where none fits, the choice is made among all, and the verdict says the minutes were missed
    late = fast_goal_md(shown, dict(minutes=5.0, action=99.0, hard=90.0), store)
    assert late.startswith("Chosen on validation (no point trained within 5 minutes, so among all): curriculum")
    assert "not met (minutes missed)" in late
    # a tie on validation hard cells goes to the higher validation action accuracy
    tie = pd.concat([shown, pd.DataFrame([dict(label="tie", run="z", train_seconds=60.0, action_accuracy=90.0,
                                              hard_action_accuracy=90.0, val_action_accuracy=99.5,
                                              val_hard_action_accuracy=85.0)])], ignore_index=True)
    assert fast_goal_choice(tie, dict(minutes=20.0, action=99.0, hard=90.0), store)["label"] == "tie"
    core = store.run(child["name"]).core_gflops  # the sitting's core speed, where the run recorded it
    assert (f"at {core:.0f} GFLOP/s" in text) == (not math.isnan(core))
    # several sweeps' points are one choice; a sweep not run yet is left out
    other = pd.DataFrame([dict(label="other sweep", run="y", train_seconds=60.0, action_accuracy=99.9,
                               hard_action_accuracy=95.0, val_action_accuracy=99.0, val_hard_action_accuracy=90.0)])
    assert fast_goal_md([shown, None, other], dict(minutes=20.0, action=99.0, hard=90.0), store).startswith(
        "Chosen on validation (among the points trained within 20 minutes): other sweep")
    assert fast_goal_md([None, None]) == "The goal has not been tested yet."


def test_the_grid_says_when_no_point_clears_the_heuristic(monkeypatch):
    import pandas as pd

    from spt.report import ablations
    monkeypatch.setattr(ablations, "bars", lambda k, profile="cpu": dict(heuristic=97.7, chance_hard=39.0))
    rows = [dict(label=l, axis=None, value=None, recipe="lean", max_obstacles=5, action_accuracy=a, hard_action_accuracy=h)
            for l, a, h in (("default", 97.6, 37.0), ("default", 97.8, 38.0), ("d_model 128", 97.9, 38.5))]
    rows.append(dict(rows[0], label="layers 12, paper", recipe="paper", action_accuracy=52.0))  # judged elsewhere
    text = ablations.grid_learned_md(pd.DataFrame(rows))
    assert text.startswith("Under our recipe, 1 of 2 stored points clear") and "-0.00 to +0.20 points" in text
    assert "No point clears it by a full point" in text and "31.78" not in text
    rows[2]["action_accuracy"] = 99.5
    assert "No point clears it" not in ablations.grid_learned_md(pd.DataFrame(rows))
    assert ablations.grid_learned_md(pd.DataFrame(rows).assign(action_accuracy=float("nan"))) == "No point of the grid is stored yet."


def test_the_size_goal_names_what_a_fine_tune_missed():
    import pandas as pd

    from spt.report.transfer import size_goal_md
    sizes = pd.DataFrame({"fine-tuned action %": [99.19, 98.49, float("nan")], "fine-tuned hard %": [81.79, 67.54, 0.0],
                          "fine-tune CPU-minutes": [28.7, 32.8, 0.0]}, index=["Nav M=30", "Nav M=50", "Manip M=36"])
    text = size_goal_md(sizes.iloc[:2])
    assert "Nav M=30: 99.19 % action, 81.79 % on hard cells after 28.7 CPU-minutes against 98.5 % and 60 % within 30: met;" in text
    assert "Nav M=50: 98.49 % action" in text and "not met (action, minutes missed)" in text
    nan_row = sizes.iloc[[0]].assign(**{"fine-tuned action %": float("nan")})
    assert size_goal_md(nan_row) == "The goal for the fine-tunes — Nav M=30: not fine-tuned yet."
    assert size_goal_md(sizes.iloc[[2]]) == ""  # a setting without a goal says nothing


def test_a_fine_tune_lever_is_chosen_on_validation_and_judged_on_test():
    import pandas as pd

    from spt.report.transfer import fine_tune_choice
    points = pd.DataFrame({"label": ["M=30", "lr 2e-3", "lr 1e-3", "lr 5e-4"], "map_size": [30, 50, 50, 50],
                           "status": ["complete", "complete", "complete", "running"], "run": ["a", "b", "c", "d"],
                           "val_action_accuracy": [99.4, 98.76, 98.93, 99.9], "val_hard_action_accuracy": [82, 66.8, 68.1, 90],
                           "val_loss": [1.7, 7.4, 6.4, 1.0], "action_accuracy": [99.0, 98.6, 98.497, 99.9],
                           "hard_action_accuracy": [79, 64.2, 65.4, 90], "cpu_seconds": [1750, 1758, 1750, 10]})
    table, text = fine_tune_choice(points, "Nav M=50")
    assert list(table["run"]) == ["b", "c"]  # the other size and the unfinished point are left out
    # the validation choice is c, whose test score misses the goal by a hair, though b's test score would meet it
    assert text.startswith("Validation chooses lr 1e-3 (98.93 % action, 68.10 % on hard cells, of 2 points)")
    assert ("98.497 % and 65.40 % after 29.2 CPU-minutes, against 98.5 % and 50 %: not met (action missed) "
            "(the table's two decimals round it up to 98.50).") in text
    assert table["maps seen"].isna().all()  # runs not in the store
    assert fine_tune_choice(None, "Nav M=50")[1] == "No fine-tune at Nav M=50 is stored yet."
    empty, none_yet = fine_tune_choice(points.iloc[:1], "Nav M=50")
    assert empty.empty and none_yet == "No fine-tune at Nav M=50 is stored yet."


def test_the_profile_cell_is_judged_against_the_goal_and_compared_with_the_chosen_point(tmp_data, monkeypatch):
    import spt.recipes as config
    from spt.recipes import make_config
    from spt.report.levers import cell_goal_md
    from spt.report.tables import recipe_label
    from spt.store import RunStore
    from spt.training.train import train
    tiny = dict(TINY_RUN)
    monkeypatch.setitem(config.PROFILE_PER_SETTING, ("smoke", "spt", "nav", 15), tiny)
    store = RunStore()
    cell_cfg = make_config("nav", 15, "smoke")
    assert cell_goal_md(None, "smoke", store=store) == (
        f"The smoke profile's navigation M=15 cell, {cell_cfg.run_name}, is not trained yet.")
    cell = train(cell_cfg, store, progress=False)
    # the same fields under another recipe name: the same configuration, trained again (a replicate, NAME.COMMIT)
    twin = _replicate(store, cell["name"], recipe="local")
    goal = dict(minutes=20.0, action=0.0, hard=0.0)
    text = cell_goal_md(twin["name"], "smoke", goal, store)
    assert text.startswith(f"The smoke profile's navigation M=15 cell, {cell['name']} (detour")
    assert "is that configuration, trained again in its own sitting: " in text and "of training: met." in text
    assert cell_goal_md(cell["name"], "smoke", goal, store) == (
        f"The smoke profile's navigation M=15 cell is that run, {cell['name']}, under the recipe name it was trained "
        f"with ({recipe_label(store.run(cell['name']))}).")
    other = train(make_config("nav", 15, "smoke", overrides=dict(tiny, lr=0.01)), store, progress=False)
    assert "differs from it in lr:" in cell_goal_md(other["name"], "smoke", goal, store)
    assert "not met (action missed)" in cell_goal_md(None, "smoke", dict(goal, action=101.0), store)


def test_accuracy_by_distance_bands_count_every_counted_cell_once():
    from spt.evaluation.metrics import heuristic_distance
    from spt.report.transfer import accuracy_by_distance
    d = generate("nav", 15, 8, seed=3, progress=False)
    bands = ((1, 5), (6, 12), (13, 28))
    exact = accuracy_by_distance(d.labels.astype(float), d, bands)
    assert all(b["accuracy"] == 100.0 for b in exact.values() if b["cells"])
    assert sum(b["cells"] for b in exact.values()) == int((d.labels >= 1).sum())
    away = accuracy_by_distance(-heuristic_distance(d.goals, 15, False, "manhattan"), d, bands)  # walks off
    assert all(b["accuracy"] < 50.0 for b in away.values() if b["cells"])
    empty = accuracy_by_distance(d.labels.astype(float), d, ((90, 99),))
    assert empty["90-99"]["cells"] == 0 and math.isnan(empty["90-99"]["accuracy"])


def test_zero_shot_findings_compare_each_point_with_the_first_per_column():
    import pandas as pd

    from spt.report.transfer import zero_shot_findings, zero_shot_table
    runs = pd.DataFrame({"label": ["steps", "steps", "detour", "detour"], "seed": [0, 1, 0, 1],
                         "M=30 action %": [90.0, 92.0, 98.0, 98.4]})
    text = zero_shot_findings(runs, "the output")
    assert text.startswith("Against steps, in points of validation accuracy: detour: M=30 action +7.20 (")
    assert list(zero_shot_table(runs)["seeds"]) == [2, 2]
    assert zero_shot_findings(None, "the output") == "The sweep on the output has not run yet."


def test_zero_shot_levers_skip_a_run_with_neither_a_cached_score_nor_a_checkpoint(tmp_data):
    import pandas as pd

    from spt.report.transfer import zero_shot_by_distance, zero_shot_levers
    levers = pd.DataFrame({"label": ["steps"], "seed": [0], "run": ["spt-nav15-cpu-000000000000"],
                           "val_action_accuracy": [98.0], "val_hard_action_accuracy": [60.0]})
    assert zero_shot_levers(levers).empty
    assert list(zero_shot_by_distance(levers)) == ["point"]


def test_a_size_chain_sweep_is_empty_until_its_first_run_is_stored(tmp_data):
    from spt.report.transfer import sweep_transfer
    assert sweep_transfer("detour_sizes").empty


def _replicate(store, name, commit="1234567", **config):
    """A copy of stored run ``name`` as a replicate of its configuration trained at code ``commit`` (``NAME.COMMIT``,
    the name the store gives a second run of one configuration), its config's fields changed by ``config``."""
    import shutil

    from spt.store import read_json, write_json
    folder = shutil.copytree(store.root / name, store.root / f"{name}.{commit}")
    rec = read_json(folder / "run.json")
    rec.update(name=folder.name, git_commit=commit + "0" * 33, config=dict(rec["config"], **config))
    write_json(folder / "run.json", rec)
    return rec


def test_repeated_sittings_group_runs_that_differ_only_in_the_recipe_name(tmp_data):
    import pandas as pd

    from spt.recipes import make_config
    from spt.report.levers import repeated_sittings, repeated_sittings_md
    from spt.store import RunStore
    from spt.training.train import train
    tiny = dict(TINY_RUN, heads=1)
    store = RunStore()
    a = train(make_config("nav", 7, "smoke", overrides=dict(tiny, recipe="local_l1")), store, progress=False)
    # one name per configuration: training it again under another recipe name finds the stored run
    assert train(make_config("nav", 7, "smoke", overrides=dict(tiny, recipe="local", attn_bias="alibi_l1")), store,
                 progress=False)["name"] == a["name"]
    b = _replicate(store, a["name"], recipe="local")  # a replicate from another sitting, as history holds
    c = train(make_config("nav", 7, "smoke", seed=1, overrides=dict(tiny, recipe="local_l1")), store, progress=False)
    assert len({a["name"], b["name"], c["name"]}) == 3
    rows = repeated_sittings([a["name"], b["name"], c["name"], "not-a-run"], store)
    assert sorted(rows["run"]) == sorted([a["name"], b["name"]]) and set(rows["configuration"]) == {1}
    assert repeated_sittings_md(rows).startswith("2 sittings of one configuration took")
    assert repeated_sittings([a["name"], c["name"]], store).empty and repeated_sittings_md(pd.DataFrame()) == ""
    from spt.report.tables import runs_side_by_side
    side = runs_side_by_side([b["name"], "not-a-run", a["name"]], store)
    assert list(side["run"]) == [b["name"], a["name"]] and list(side["heads"]) == [1, 1]
    assert list(side["recipe"]) == ["local", "local_l1"] and set(side["setting"]) == {"nav M=7"}
    tiny_changes = "batch_size=16, heads=1, ff=32"  # the tiny run's own fields, beside what tells the two apart
    assert list(side["changed"]) == [f"{tiny_changes}, attn_bias=alibi_l1", tiny_changes]
    assert side["action %"].between(0, 100).all() and list(side["ff"]) == [32, 32]
    assert list(side["val action %"]) == [store.run(n).best_point["val_action_accuracy"] for n in side["run"]]


def test_seed_means_average_each_bin_over_seeds_and_the_detour_text_says_so():
    import pandas as pd
    from spt.report.judgements import detours_md, judge_detours
    from spt.report.strata import DETOUR_LABELS, seed_means
    rows = [dict(predictor=p, seed=s, stratum="detour ratio", bin=b, maps=10, cells=100,
                 action_accuracy=base - (10 * drop * i if b != DETOUR_LABELS[0] else 0) + s)
            for p, base, drop in (("SPT", 99.0, 0.1), ("VIN", 98.0, 0.5)) for s in (0, 1, 2)
            for i, b in enumerate(DETOUR_LABELS)]
    means = seed_means(pd.DataFrame(rows)).set_index(["predictor", "bin"])
    assert means.loc[("SPT", DETOUR_LABELS[0]), "action_accuracy"] == 100.0  # 99, 100, 101
    assert means.loc[("SPT", DETOUR_LABELS[0]), "seeds"] == 3 and means["action_accuracy ±"].gt(0).all()
    j = judge_detours(means.reset_index())
    assert j.seeds == 3 and j.spt_loses_less_than == ("VIN",)
    # each seed's loss on its own run: SPT's seeds lose 3.0 each (no spread), VIN's 15.0 each
    assert j.lost == {"SPT": 3.0, "VIN": 15.0} and j.spread == {"SPT": 0.0, "VIN": 0.0}
    assert "SPT loses 3.00 ± 0.00 points on long detours (VIN 15.00 ± 0.00): less than VIN" in detours_md(j)
    assert "means over 3 seeds, ± a 95 % t-interval of each seed's loss" in detours_md(j)
    uneven = [dict(r, action_accuracy=r["action_accuracy"] - (r["seed"] if r["bin"] == DETOUR_LABELS[-1] else 0))
              for r in rows]  # seed s loses s more on the longest detours: losses 3, 4, 5 for SPT
    spread = judge_detours(seed_means(pd.DataFrame(uneven))).spread
    assert abs(spread["SPT"] - 4.303 * 1.0 / 3 ** 0.5) < 1e-2  # t(0.975, 2) x sd 1 / sqrt 3


def test_the_obstacle_transfer_loss_is_paired_per_seed_and_says_so(monkeypatch):
    import pandas as pd

    import spt.report.strata as strata
    from spt.report.judgements import claim2_verdict
    own = {"r0": 90.0, "r1": 92.0, "r2": 94.0}
    harder = {10: {"r0": 85.0, "r1": 88.0, "r2": 91.0}, 15: {"r0": 80.0, "r1": 82.0}}  # r2 not scored on <= 15

    def score(run, data_cfg):
        k = data_cfg.max_obstacles
        value = own.get(run) if k == 5 else harder[k].get(run)
        return None if value is None else {"hard_action_accuracy": value}
    monkeypatch.setattr(strata, "_transfer_score", score)
    points = pd.DataFrame([dict(label="default", run=r, action_accuracy=99.0) for r in own]
                          + [dict(label="heads 4", run="x", action_accuracy=99.0)])
    losses = strata.transfer_losses(points)
    assert losses[10][0] == pytest.approx(-4.0) and losses[10][3] == 3  # -5, -4, -3: paired, not pooled
    assert losses[10][1] < -4.0 < losses[10][2]
    assert losses[15][0] == pytest.approx(-10.0) and losses[15][3] == 2
    text = strata.transfer_md(losses)
    assert text.startswith("Trained on at most 5 obstacles, the grid's default SPT changes hard-cell accuracy by "
                           "-4.00 points on <= 10 obstacles (") and "(2 seeds, paired per seed)" in text
    assert strata.transfer_md(strata.transfer_losses(points.assign(action_accuracy=math.nan))) == ""
    verdict = claim2_verdict(pd.DataFrame(columns=["predictor", "stratum", "bin", "action_accuracy"]),
                             {"verdict": "Mazes."}, transfer=text)
    assert verdict.startswith(text + " ")


def test_a_stratum_over_seeds_reads_mean_and_half_width():
    import pandas as pd

    from spt.report.strata import seed_means
    per_seed = pd.DataFrame([dict(predictor=p, stratum="detour ratio", bin=b, maps=4, cells=9, seed=s, action_accuracy=v)
                             for p, vals in (("SPT", (98.0, 99.0, 100.0)), ("Euclidean heuristic", (90.0,)))
                             for b in ("1 (no detour)", "> 1.5") for s, v in enumerate(vals)])
    per_seed.loc[per_seed["bin"] == "1 (no detour)", "action_accuracy"] = float("nan")  # an empty bin
    table = strata_table(seed_means(per_seed), "detour ratio").set_index("detour ratio")
    assert table.loc["> 1.5", "SPT"].startswith("99.00 ± ") and table.loc["> 1.5", "Euclidean heuristic"] == "90.00"
    assert table.loc["1 (no detour)", "SPT"] == "—"
    assert list(table.columns) == ["maps", "cells", "SPT", "Euclidean heuristic"]
