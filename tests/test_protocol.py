"""Claim 1's protocol across Table 1: cells over seeds, the validation gate, the paper's Overall margins."""
import math

import pandas as pd

from helpers import fine_tuned_curves
from spt.report.protocol import PAPER_MARGINS, overall_margins, planner_name, protocol_table1


def _report(setting, action, seeds=3, learned=("SPT", "VIN", "GPPN")):
    """A setting's report: per planner ``action[planner]`` is the list of its seeds' test action accuracies."""
    runs = pd.DataFrame([dict(planner=p, seed=s, action_accuracy=v) for p, vals in action.items()
                         for s, v in enumerate(vals)])
    summary = pd.DataFrame([{"planner": p, "seeds": len(v), "action %": sum(v) / len(v), "action % ±": 1.0,
                             "learned?": "yes" if p in learned else "not learned at this budget"}
                            for p, v in action.items()])
    complete = all(len(v) == seeds for v in action.values()) and len(action) == 3
    return dict(available=True, complete=complete, setting=setting, planners=["SPT", "VIN", "GPPN"],
                seeds_planned=seeds, summary=summary, runs=runs)


def test_a_cell_says_its_seeds_its_gate_and_what_is_not_run():
    reports = [_report("Nav M=15", {"SPT": [99, 99, 99], "VIN": [98, 97], "GPPN": [90, 91, 92]}, learned=("SPT", "VIN")),
               dict(available=False, setting="Nav M=30", planners=["SPT", "VIN", "GPPN"], seeds_planned=3)]
    table = protocol_table1(reports, "action %").set_index("planner")
    assert table.loc["SPT", "Nav M=15"] == "99.00 ± 1.00"
    assert table.loc["VIN", "Nav M=15"] == "97.50 ± 1.00 (2 of 3 seeds)"
    assert table.loc["GPPN", "Nav M=15"].endswith("not learned")
    assert (table["Nav M=30"] == "not run").all()


def test_overall_margins_average_each_seeds_chain_over_the_settings():
    a = _report("Nav M=15", {"SPT": [99, 98, 97], "VIN": [90, 91, 92], "GPPN": [95, 95, 95]})
    b = _report("Nav M=30", {"SPT": [97, 98, 99], "VIN": [80, 81, 82], "GPPN": [93, 93, 93]})
    m = overall_margins([a, b]).set_index("comparison")
    # SPT's seeds average to 98 in both settings; VIN's Overall per seed is 85, 86, 87 (mean 86): margin 12
    assert math.isclose(m.loc["SPT − VIN", "ours"], 12.0) and math.isclose(m.loc["SPT − GPPN", "ours"], 4.0)
    assert m.loc["SPT − VIN", "paper"] == PAPER_MARGINS["VIN"]
    low, high = (float(x) for x in m.loc["SPT − VIN", "95 % interval"].split(" to "))
    assert low < 12 < high
    assert m.loc["SPT − VIN", "seeds"] == "3 and 3"


def test_a_provisional_overall_counts_only_the_seeds_whose_chain_is_whole():
    a = _report("Nav M=15", {"SPT": [99, 98, 97], "VIN": [90, 91, 92]})
    short = _report("Nav M=50", {"SPT": [90], "VIN": [70, 72]})  # SPT's seeds 1 and 2 have no M=50 run yet
    m = overall_margins([a, short]).set_index("comparison")
    # SPT's only whole chain is seed 0: (99 + 90) / 2 = 94.5; VIN's seeds 0 and 1: 80 and 81.5
    assert math.isclose(m.loc["SPT − VIN", "ours"], 94.5 - 80.75) and m.loc["SPT − VIN", "seeds"] == "1 and 2"
    assert m.loc["SPT − VIN", "95 % interval"] == "—"  # one seed a side: no interval
    assert overall_margins([a, _report("Nav M=50", {"VIN": [70]})]).empty  # no whole chain of SPT
    assert overall_margins([a, dict(available=False, setting="Nav M=30")]).empty


def test_the_points_name_their_planner_first():
    assert [planner_name(x) for x in ("SPT nav15", "VIN manip36", "GPPN nav50")] == ["SPT", "VIN", "GPPN"]
    assert round(PAPER_MARGINS["GPPN"]) == 7 and round(PAPER_MARGINS["VIN"]) == 19  # the paper's "7-19 points"


def test_the_per_cpu_minute_statement_takes_each_seeds_best_evaluation_so_far():
    from spt.report.protocol import per_cpu_minute
    curves = pd.DataFrame([dict(planner=p, seed=s, cpu_minutes=t, hard_action_accuracy=v)
                           for p, s, series in (("SPT", 0, [(5.2, 60), (15.3, 80), (40.1, 79)]),
                                                ("SPT", 1, [(5.1, 62), (15.2, 78), (40.2, 90)]),
                                                ("VIN", 0, [(10.0, 50), (40.0, 70)]))
                           for t, v in series])
    table = per_cpu_minute(curves).set_index("planner")
    assert table.loc["SPT", "at 5 CPU-minutes"].startswith("61.00 ± ")  # 60 and 62: evaluated just after 5
    assert table.loc["SPT", "full budget"].startswith("85.00 ± ")  # the best so far: 80 and 90
    assert table.loc["VIN", "at 5 CPU-minutes"] == "—" and table.loc["VIN", "full budget"] == "70.00"
    assert table.loc["SPT", "still rising"] == "1 of 2 seeds" and table.loc["VIN", "still rising"] == "1 of 1 seeds"
    assert table.loc["SPT", "last interval's gain"].startswith("5.50 ± ")  # -1 and +12


def test_the_per_setting_verdicts_say_what_is_missing():
    from spt.report.protocol import table1_verdicts
    started = _report("Nav M=15", {"VIN": [98, 97], "GPPN": [90, 91]})
    done = dict(_report("Manip M=18", {"SPT": [99] * 3, "VIN": [98] * 3, "GPPN": [90] * 3}), verdict="Manip M=18: X.")
    empty = [dict(available=False, setting=s) for s in ("Nav M=30", "Nav M=50")]
    text = table1_verdicts([started, *empty, done])
    assert text == ("Nav M=15: SPT not trained yet (4 baseline runs stored). Manip M=18: X. "
                    "Nav M=30 and Nav M=50: not run yet (`spt sweep --workers 2 sweeps/protocol_table1.yaml`).")


def test_a_setting_whose_verdict_is_shown_above_is_not_repeated():
    from spt.report.protocol import table1_verdicts
    done = dict(_report("Nav M=15", {"SPT": [99] * 3, "VIN": [98] * 3}), verdict="Nav M=15: X.")
    started = _report("Manip M=18", {"VIN": [98]})
    assert table1_verdicts([done, started], stated="Nav M=15") == ("Nav M=15: as above. "
                                                                  "Manip M=18: SPT not trained yet (1 baseline run stored).")
    assert table1_verdicts([done], stated="Manip M=18") == "Nav M=15: X."  # another setting's is read in full


def test_a_fine_tuned_setting_counts_its_minutes_within_its_own_stage():
    from spt.report.protocol import per_cpu_minute, stage_per_cpu_minute
    curves = fine_tuned_curves()
    # on the chain's clock nothing is evaluated by minute 5 or 15: the first stage took 40
    assert (per_cpu_minute(curves).iloc[0][["at 5 CPU-minutes", "at 15 CPU-minutes"]] == "—").all()
    reports = [dict(available=True, setting="Nav M=30", curves=curves), dict(available=False, setting="Nav M=50")]
    table = stage_per_cpu_minute(reports)
    assert list(table["setting"]) == ["Nav M=30"] and table.columns[0] == "setting"
    row = table.iloc[0]
    assert row["at 5 CPU-minutes"].startswith("52.00 ± ") and row["at 15 CPU-minutes"].startswith("72.00 ± ")
    assert row["full budget"].startswith("73.00 ± ") and row["still rising"] == "2 of 2 seeds"
    assert stage_per_cpu_minute([dict(available=False, setting="Nav M=50")]).empty


def test_seed_runs_give_one_run_per_planner_by_its_first_name():
    from spt.report.protocol import seed_runs
    runs = pd.DataFrame([dict(planner=p, seed=s, run=f"{p.split()[0].lower()}-{s}")
                         for p in ("SPT", "VIN q10 lr3e-3", "GPPN 64 fb1 K20 F5") for s in (0, 1) if (p, s) != ("VIN q10 lr3e-3", 1)])
    report = dict(available=True, runs=runs)
    assert seed_runs(report, seed=0) == {"SPT": "spt-0", "VIN": "vin-0", "GPPN": "gppn-0"}
    assert seed_runs(report, seed=1) == {"SPT": "spt-1", "GPPN": "gppn-1"}  # VIN's seed 1 is not stored
    assert seed_runs(report, seed=5) == {} and seed_runs(dict(available=False)) == {}


def test_the_sitting_table_counts_each_cells_code_versions_beside_its_seeds_spread():
    from types import SimpleNamespace
    from spt.report.protocol import sitting_spread, sitting_spread_md
    commits = {"s0": "aaa", "s1": "aaa", "s2": "bbb", "v0": "ccc", "v1": "", "g0": "ddd"}

    class Store:
        def run(self, name):
            return SimpleNamespace(git_commit=commits[name])
    runs = pd.DataFrame([dict(planner="SPT", seed=0, run="s0", hard_action_accuracy=90.0),
                         dict(planner="SPT", seed=1, run="s1", hard_action_accuracy=92.0),
                         dict(planner="SPT", seed=2, run="s2", hard_action_accuracy=93.5),
                         dict(planner="VIN q10", seed=0, run="v0", hard_action_accuracy=95.0),
                         dict(planner="VIN q10", seed=1, run="v1", hard_action_accuracy=96.0),
                         dict(planner="GPPN 64", seed=0, run="g0", hard_action_accuracy=80.0)])
    table = sitting_spread([dict(available=True, setting="Nav M=15", runs=runs), dict(available=False)], Store())
    t = table.set_index("planner")
    assert t.loc["SPT", "sittings"] == 2 and math.isclose(t.loc["SPT", "spread"], 3.5)
    assert t.loc["VIN", "sittings"] == 1  # a run with no recorded commit names no sitting
    assert t.loc["GPPN", "seeds"] == 1 and t.loc["GPPN", "spread"] == 0
    text = sitting_spread_md(table)
    assert text.startswith("1 of 3 cells have seeds from two or more sittings") and "3.50 to 3.50 points" in text
    assert sitting_spread_md(table[table["planner"] != "SPT"]) == "No cell's seeds span two sittings yet."


def test_one_planner_across_the_protocols_table1_in_a_clause_per_setting():
    from types import SimpleNamespace
    from spt.report.protocol import seed_metric, subject_cells_md

    def report(setting, seeds):
        summary = pd.DataFrame([{"planner": p, "seeds": seeds, "action %": 99.0, "action % ±": 0.5,
                                 "hard-cell %": 90.0, "hard-cell % ±": float("nan") if seeds == 1 else 2.0}
                                for p in ("SPT", "VIN q10")])
        runs = pd.DataFrame([dict(planner="SPT", seed=s, run=f"spt-{setting}-{s}") for s in range(seeds)])
        return dict(available=True, setting=setting, seeds_planned=3, summary=summary, runs=runs)
    reports = [report("Nav M=15", 3), report("Nav M=30", 1), dict(available=False, setting="Nav M=50")]
    text = subject_cells_md(reports)
    assert text == ("Nav M=15: 99.00 ± 0.50 % action and 90.00 ± 2.00 % on hard cells; "
                    "Nav M=30: 99.00 ± 0.50 % action and 90.00 % on hard cells (1 of 3 seeds).")
    assert subject_cells_md(reports, "VIN").startswith("Nav M=15: 99.00")
    assert subject_cells_md(reports, "GPPN") == "No GPPN run of the protocol is stored yet."

    class Store:
        def run(self, name):
            return SimpleNamespace(complete=True, metric=lambda m: {"spt-Nav M=15-0": 80.0, "spt-Nav M=15-1": 82.0,
                                                                     "spt-Nav M=15-2": 84.0}[name])
    assert seed_metric(reports[0], "SPT", "repro_accuracy", Store()).startswith("82.00 ± ")
    assert seed_metric(reports[2], "SPT", "repro_accuracy", Store()) == "not run"


def test_the_maps_table_counts_each_planners_stage_and_the_sentence_compares_them():
    from types import SimpleNamespace
    from spt.report.protocol import maps_seen_md, maps_seen_table
    seen = {"s0": (1000, 1.0), "s1": (3000, 3.0), "v0": (20000, 20.0), "s30": (100, 0.1), "v30": (5000, 5.0)}

    class Store:
        def run(self, name):
            maps, epoch = seen[name]
            return SimpleNamespace(maps_seen=maps, history=({"epoch": epoch},))
    reports = [dict(available=True, setting="Nav M=15",
                    runs=pd.DataFrame({"planner": ["SPT", "SPT", "VIN q10"], "run": ["s0", "s1", "v0"]})),
               dict(available=True, setting="Nav M=30",
                    runs=pd.DataFrame({"planner": ["SPT", "VIN q10"], "run": ["s30", "v30"]})),
               dict(available=False, setting="Nav M=50")]
    table = maps_seen_table(reports, Store()).set_index(["setting", "planner"])
    assert table.loc[("Nav M=15", "SPT"), "maps seen"] == 2000 and table.loc[("Nav M=15", "SPT"), "seeds"] == 2
    assert table.loc[("Nav M=30", "VIN"), "passes over the training maps"] == 5.0
    text = maps_seen_md(table.reset_index())
    assert "VIN 10–50× as many" in text  # 20 000 / 2 000 at M=15, 5 000 / 100 at M=30
    assert "SPT's fewest were 0.1 passes over the training maps (Nav M=30)" in text
    assert maps_seen_md(table.reset_index().query("planner != 'SPT'")) == ""


def test_the_discussions_maps_sentence_reads_the_ratio_and_the_fewest_passes():
    from spt.recipes import make_config
    from spt.report.protocol import maps_ratio_md
    table = pd.DataFrame([dict(setting="Nav M=15", planner="SPT", **{"maps seen": 1000, "passes over the training maps": 2.0}),
                          dict(setting="Nav M=15", planner="VIN", **{"maps seen": 9000, "passes over the training maps": 18.0}),
                          dict(setting="Nav M=50", planner="SPT", **{"maps seen": 100, "passes over the training maps": 0.1}),
                          dict(setting="Nav M=50", planner="VIN", **{"maps seen": 3000, "passes over the training maps": 3.0})])
    text = maps_ratio_md(table)
    assert text.startswith("in the same CPU-minutes VIN trained on 9–30 times as many maps as SPT (2 settings)")
    assert text.endswith(f"at Nav M=50 SPT made 0.1 passes over its training maps, where the paper profile trains "
                         f"{make_config('nav', 50, 'paper').epochs} epochs.")
    assert maps_ratio_md(table[table["planner"] == "SPT"]) == "the maps each planner saw are not stored yet."


def test_a_settings_standing_groups_its_baselines_by_what_the_intervals_say():
    from spt.report.protocol import setting_standing, table1_verdicts
    nan = float("nan")

    def diffs(rows):
        return pd.DataFrame([{"comparison": f"SPT − {o}", "hard-cell %": (lo + hi) / 2 if lo == lo else 1.0,
                              "_hard_action_accuracy_lo": lo, "_hard_action_accuracy_hi": hi,
                              "action %": 0.0, "_action_accuracy_lo": nan, "_action_accuracy_hi": nan,
                              "%Opt": 0.0, "_pct_opt_lo": nan, "_pct_opt_hi": nan, "counts?": counts}
                             for o, lo, hi, counts in rows])
    r = dict(setting="Nav M=30", differences=diffs([("VIN", -5, -1, "yes"), ("GPPN", 2, 9, "yes")]))
    assert setting_standing(r) == "Nav M=30, hard cells: SPT ahead of GPPN, behind VIN."
    r = dict(setting="Nav M=50", differences=diffs([("VIN", -3, 2, "yes"),
                                                     ("GPPN", 1, 2, "no: GPPN not learned at this budget")]))
    assert setting_standing(r) == "Nav M=50, hard cells: SPT not distinguishable from VIN; GPPN not learned at this budget."
    r = dict(setting="Manip M=18", differences=diffs([("VIN", nan, nan, "yes"), ("GPPN", nan, nan, "yes")]))
    assert setting_standing(r) == "Manip M=18, hard cells: SPT undecided against VIN and GPPN (one seed a side)."
    done = dict(_report("Manip M=18", {"SPT": [99], "VIN": [98]}), verdict="long sentence", differences=r["differences"])
    assert table1_verdicts([done], brief=True) == setting_standing(done)
    assert table1_verdicts([done]) == "long sentence"


def test_the_scale_question_scores_seed_0_of_each_planner_of_the_committed_protocol():
    from spt.report.analysis import scale_runs
    runs = scale_runs("cpu")
    assert set(runs) == {"SPT (protocol, seed 0)", "VIN (protocol, seed 0)", "GPPN (protocol, seed 0)"}
    assert all(rec.complete and rec.config.seed == 0 and rec.config.map_size == 15 for rec in runs.values())
