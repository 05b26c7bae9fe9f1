"""Each claim's verdict as a record: the fields are asserted, not the sentences that render them."""
import pandas as pd

from spt.report.comparisons import Comparison
from spt.report.verdicts import WORDS, claim1, claims, decide, table1_md


def _c(other, low, high, counts=True):
    return Comparison("SPT", other, "hard_action_accuracy", (low + high) / 2, low, high, counts)


def test_the_verdict_word_follows_the_intervals_that_count():
    assert decide([_c("VIN", 1, 3), _c("GPPN", 0.5, 2)]) == "supported"
    assert decide([_c("VIN", -3, -1), _c("GPPN", -2, -0.5)]) == "not supported"
    assert decide([_c("VIN", 1, 3), _c("GPPN", -1, 2)]) == "partly supported"
    assert decide([_c("VIN", 1, 3, counts=False)]) == "inconclusive"  # a baseline that did not learn: no comparison
    assert decide([_c("VIN", -1, 2), _c("GPPN", -3, 5)]) == "inconclusive"  # no difference resolved at these seeds
    assert decide([_c("VIN", -3, -1), _c("GPPN", -1, 2)]) == "not supported"  # behind one, level with the other
    assert decide([]) == "inconclusive"


def _report(learned, diffs):
    summary = pd.DataFrame({"planner": ["SPT", "VIN", "GPPN"], "learned?": ["yes" if p in learned else "no" for p in
                                                                           ("SPT", "VIN", "GPPN")],
                            "hard-cell %": [90.0, 80.0, 70.0], "hard-cell % ±": [1.0, 2.0, 3.0]})
    rows = [{"comparison": f"SPT − {o}", "hard-cell %": (lo + hi) / 2, "_hard_action_accuracy_lo": lo,
             "_hard_action_accuracy_hi": hi, "counts?": "yes" if o in learned and "SPT" in learned else "no"}
            for o, (lo, hi) in diffs.items()]
    return dict(available=True, summary=summary, differences=pd.DataFrame(rows), budget=40.0,
                runs=pd.DataFrame({"run": ["a", "b", "c"]}))


def test_claim1_reads_the_matched_report_into_fields():
    v = claim1(report=_report({"SPT", "VIN", "GPPN"}, {"VIN": (5, 15), "GPPN": (10, 30)}))
    assert v.word == "supported" and set(v.learned) == {"SPT", "VIN", "GPPN"}
    assert [(c.other, c.low, c.high, c.counts) for c in v.comparisons] == [("VIN", 5, 15, True), ("GPPN", 10, 30, True)]
    v = claim1(report=_report({"SPT"}, {"VIN": (5, 15), "GPPN": (10, 30)}))
    assert v.word == "inconclusive" and v.learned == ("SPT",) and not any(c.counts for c in v.comparisons)


def _protocol(final: bool, complete: bool = True):
    r = _report({"SPT", "VIN", "GPPN"}, {"VIN": (-4, -1), "GPPN": (-3, -2)})
    names = {"SPT": "SPT", "VIN": "VIN q10", "GPPN": "GPPN 64 fb1 K20 F5"}
    r["summary"]["planner"] = r["summary"]["planner"].map(names)
    r["differences"]["comparison"] = [f"SPT − {names[o]}" for o in ("VIN", "GPPN")]
    return dict(r, final=final, complete=complete, choice={"vin": "VIN q10", "gppn": "GPPN 64 fb1 K20 F5"})


def test_claim1_reads_the_protocol_once_its_sweep_has_finished():
    matched = _report({"SPT", "VIN", "GPPN"}, {"VIN": (5, 15), "GPPN": (10, 30)})
    v = claim1(report=matched, protocol=_protocol(final=True))
    assert v.word == "not supported" and "from scratch" in v.test
    assert v.learned == ("SPT", "VIN q10", "GPPN 64 fb1 K20 F5") and "VIN 80.00 ± 2.00" in v.ours
    assert {c.other for c in v.comparisons} == {"VIN q10", "GPPN 64 fb1 K20 F5"}
    assert "still rising" not in v.caveat  # no curves in this report
    curves = pd.DataFrame([dict(planner=p, seed=s, cpu_minutes=t, hard_action_accuracy=a + (gain * t if t > 30 else 0))
                           for p, gain in (("SPT", 0.0), ("GPPN 64 fb1 K20 F5", 0.2)) for s, a in ((0, 80), (1, 82))
                           for t in (20, 40)])
    v = claim1(report=matched, protocol=dict(_protocol(final=True), curves=curves))
    assert "; GPPN 64 fb1 K20 F5 still rising at the end of the budget" in v.caveat and "SPT still" not in v.caveat
    # a protocol whose arms may still change (a point unfinished), or whose chosen arms lack seeds: the matched report
    for unfinished in (_protocol(final=False), _protocol(final=True, complete=False)):
        v = claim1(report=matched, protocol=unfinished)
        assert v.word == "supported" and "same CPU-minutes" in v.test


def test_the_committed_claims_are_records_with_their_runs():
    for v in claims("cpu"):
        assert v.word in WORDS and v.claim and v.test
    c1 = claims("cpu")[0]
    assert c1.runs and all(isinstance(r, str) for r in c1.runs)
    assert all(c.other.split()[0] in {"VIN", "GPPN"} for c in c1.comparisons)
    assert c1.word == decide(c1.comparisons) or "SPT" not in c1.learned


def test_claim2_decides_like_claim1_once_every_planner_learned():
    from spt.report.verdicts import claim2
    v = claim2(report=_report({"SPT", "VIN", "GPPN"}, {"VIN": (5, 15), "GPPN": (-1, 3)}))
    assert v.word == "partly supported" and "random valid action" not in v.caveat
    v = claim2(report=_report({"SPT", "GPPN"}, {"VIN": (5, 15), "GPPN": (1, 3)}))
    assert v.word == "inconclusive" and v.caveat.startswith("VIN not learned")
    weak = _report({"SPT", "VIN", "GPPN"}, {"VIN": (5, 15), "GPPN": (1, 3)})
    weak["summary"].loc[0, "hard-cell %"] = 10.0  # below a random valid action on mazes
    assert "at or below a random valid action" in claim2(report=weak).caveat
    protocol = dict(_report({"SPT", "VIN", "GPPN"}, {"VIN": (5, 15), "GPPN": (1, 3)}), name="protocol_maze15",
                    seeds_planned=3)
    assert "CPU-minutes of one core a run from scratch, tuned baselines, 3 seeds" in claim2(report=protocol).test


def _chains(spt=99.0, vin=98.0, gppn=97.0):
    """One setting's runs: each planner's test action accuracy, seed 0 at the value given and seed 1 a point above."""
    return pd.DataFrame([{"run": f"{p}{s}", "planner": p, "seed": s, "action_accuracy": a + s}
                         for p, a in (("SPT", spt), ("VIN", vin), ("GPPN", gppn)) for s in (0, 1)])


def test_claim1_reads_every_table1_setting_once_each_holds_its_seeds():
    ahead = _report({"SPT", "VIN", "GPPN"}, {"VIN": (1, 3), "GPPN": (2, 9)})
    behind_vin = _report({"SPT", "VIN", "GPPN"}, {"VIN": (-5, -1), "GPPN": (2, 9)})
    gppn_unlearned = _report({"SPT", "VIN"}, {"VIN": (1, 4), "GPPN": (20, 30)})
    reports = [dict(r, complete=True, setting=f"S{i}", runs=_chains())
               for i, r in enumerate((ahead, behind_vin, gppn_unlearned))]
    v = claim1(table1=reports)
    assert v.word == "partly supported" and "3 settings" in v.test
    assert "ahead of VIN in 2, behind in 1 of 3 settings" in v.ours
    assert "ahead of GPPN in 2, behind in 0 of 3 settings" in v.ours  # the unlearned comparison does not count
    assert v.caveat.startswith("5 of 6 comparisons count") and len(v.comparisons) == 6
    assert "; GPPN not learned at S2" in v.caveat and "still rising" not in v.caveat  # no curves in these reports
    curves = pd.DataFrame([dict(planner=p, seed=s, hard_action_accuracy=80 + gain * t) for p, gain in
                           (("SPT", 0.0), ("VIN", 0.1)) for s in (0, 1) for t in (20, 40)])
    reports[1] = dict(reports[1], curves=curves)
    assert "; VIN still rising at the end of the budget at S1" in claim1(table1=reports).caveat
    # one setting short of its seeds: the nav M=15 protocol or the first round decides instead
    reports[2] = dict(reports[2], complete=False)
    assert "settings" not in claim1(table1=reports, report=ahead).test


def test_the_first_rounds_caveat_says_how_far_the_protocol_has_come():
    first_round = _report({"SPT"}, {"VIN": (5, 15), "GPPN": (10, 30)})
    started = dict(_protocol(final=False), planners=["SPT", "VIN q10", "GPPN 64 fb1 K20 F5"], seeds_planned=3)
    v = claim1(report=first_round, protocol=started)
    assert v.word == "inconclusive" and "has 3 of its chosen arms' 9 runs stored" in v.caveat
    assert "runs under way" in claim1(report=first_round).caveat


def test_claim3_across_regimes_counts_handicaps_and_says_which_points_lack_seeds():
    import pandas as pd
    from spt.report.verdicts import _claim3_regimes

    def row(point, handicap, verdict, learned=True, seeds=3):
        return {"mapper": "planning loss", "point": point, "handicap": handicap, "verdict": verdict,
                "hard-cell %": 80.0, "hard-cell % ±": 2.0, "seeds run": seeds, "seeds planned": 3,
                "classical hard-cell %": 75.0, "learned": learned, "obstacle IoU %": 40.0}
    table = pd.DataFrame([row("none", "none", "supported"), row("depth 1", "depth noise", "not supported"),
                          row("rgb", "RGB only", "inconclusive", learned=False, seeds=1)])
    v = _claim3_regimes(table, table)
    assert v.word == "partly supported"
    assert "above classical in 1 of 3 handicaps (none), below in 1, not learned in 1" in v.ours
    assert "has not learned for rgb (" in v.caveat and "below classical in 1 of 3;" in v.caveat
    plain = table.assign(verdict=["not supported", "supported", "inconclusive"])
    assert "below classical in 1 of 3, with no handicap among them" in _claim3_regimes(plain, plain).caveat
    assert "1 of 3 handicaps with fewer seeds than planned" in v.caveat and "not trained yet" not in v.caveat
    assert _claim3_regimes(table.iloc[:1], table.iloc[:1]).word == "supported"
    upper = table.assign(mapper="map supervision", verdict="not trained yet", learned=None, **{"seeds run": 0})
    with_upper = _claim3_regimes(table, pd.concat([table, upper]))  # the upper bound not yet run at this budget
    assert with_upper.word == "partly supported" and "1 of 3 handicaps with fewer seeds" in with_upper.caveat
    assert with_upper.caveat.endswith("the map-supervised upper bound not trained yet at this budget in 3 of 3")


def test_the_summary_sentences_read_whole_with_and_without_their_numbers():
    from spt.report.verdicts import peer_finding_md
    assert peer_finding_md(None, 99.07).startswith("Its released checkpoint is not re-scored at this profile")
    text = peer_finding_md({"action_accuracy": 98.37, "repro_accuracy": 82.61, "hard_action_accuracy": 59.03}, 99.07)
    assert "98.37 % (the paper reports 99.07 %" in text and text.endswith("it reaches 59.03 %.")


def test_the_standing_names_each_baseline_ahead_behind_or_level():
    from spt.report.verdicts import standing_md
    text = standing_md([_c("GPPN", 2, 23), _c("VIN", -4.5, -1.6), _c("X", -1, 1), _c("Y", 1, 2, counts=False)])
    assert text == "SPT ahead of GPPN, behind VIN, level with X on hard cells; "
    assert standing_md([]) == ""


def test_a_table_of_runs_says_which_of_them_cannot_be_re_scored(tmp_data):
    from spt.fileio import write_json
    from spt.report.glue import NOT_RESCORABLE, rescorable_note
    from spt.store import RunStore
    store = RunStore()
    for name, weights in (("spt-nav15-cpu-000000000001", True), ("spt-nav15-cpu-000000000002", False)):
        (store.root / name).mkdir(parents=True)
        write_json(store.root / name / "run.json", dict(name=name, status="complete"))
        if weights:
            (store.root / name / "best.pt").write_bytes(b"weights")
    assert rescorable_note(["spt-nav15-cpu-000000000001"]) == ""  # every checkpoint here: nothing to say
    note = rescorable_note(["spt-nav15-cpu-000000000001", "spt-nav15-cpu-000000000002"])
    assert note.startswith("*1 of 2 runs in this table have no checkpoint") and NOT_RESCORABLE in note
    assert rescorable_note(["spt-nav15-cpu-000000000002"]).startswith("*The run in this table has no")


def test_the_protocols_caveat_tallies_table1_so_far_until_every_setting_holds_its_seeds():
    from spt.report.table1_words import table1_so_far_md
    two_seeds = dict(_report({"SPT", "VIN", "GPPN"}, {"VIN": (-5, -1), "GPPN": (2, 9)}), complete=False,
                     planners=["SPT", "VIN", "GPPN"], seeds_planned=3)
    two_seeds["summary"]["seeds"] = [2, 2, 2]
    one_seed = dict(_report({"SPT", "VIN", "GPPN"}, {"VIN": (float("nan"), float("nan")), "GPPN": (float("nan"),) * 2}),
                    complete=False, planners=["SPT", "VIN", "GPPN"], seeds_planned=3)
    one_seed["summary"]["seeds"] = [1, 1, 1]
    waiting = dict(available=False, planners=["SPT", "VIN", "GPPN"], seeds_planned=3)
    text = table1_so_far_md([two_seeds, one_seed, waiting])
    assert text.startswith("; Table 1 under the protocol so far (6 of 27 runs, provisional)")
    assert "ahead of VIN in 0, behind in 1 of 2 settings with runs" in text
    assert "ahead of GPPN in 1, behind in 0 of 2 settings with runs" in text
    assert "(1 of them with one seed a side" in text
    assert table1_so_far_md([waiting]) == ""  # nothing stored yet
    assert table1_so_far_md([dict(two_seeds, complete=True)]) == ""  # the whole table decides instead


def test_the_final_claim1_states_the_papers_overall_margins_from_whole_chains():
    def setting(name, spt, vin, gppn):
        r = _report({"SPT", "VIN", "GPPN"}, {"VIN": (1, 3), "GPPN": (2, 9)})
        return dict(r, complete=True, setting=name, runs=_chains(spt, vin, gppn))
    v = claim1(table1=[setting("Nav M=15", 99, 90, 95), setting("Nav M=30", 97, 80, 95)])
    # SPT's Overall per seed is 98 and 99, VIN's 85 and 86, GPPN's 95 and 96: margins +13 and +3
    assert "SPT − VIN +13.00 (" in v.ours and "paper +19.41)" in v.ours
    assert "SPT − GPPN +3.00 (" in v.ours and "paper +7.10)" in v.ours
    assert v.ours.index("Overall") < v.ours.index("hard cells")
    reports = [setting("Nav M=15", 99, 90, 95), setting("Nav M=30", 97, 80, 95)]
    assert table1_md(reports) == f"Across Table 1 under the protocol, Claim 1 reads *{v.word}*: {v.ours}."
    reports = [dict(r, planners=["SPT", "VIN", "GPPN"], seeds_planned=3) for r in reports]
    reports[1] = dict(reports[1], complete=False)  # a third seed still to come
    assert table1_md(reports).startswith("Across Table 1 so far (12 of 18 runs stored, provisional): Overall action")
    reports[1]["runs"] = reports[1]["runs"][reports[1]["runs"]["planner"] != "SPT"]  # SPT has no whole chain
    assert table1_md(reports) == ""
