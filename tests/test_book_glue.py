"""The book's glued numbers as data: read from executed notebooks, compared value by value."""
import json

import pytest

from spt.book_glue import differences, glued_values
from spt.errors import SPTError


def _notebook(tmp_path, values):
    outputs = [{"output_type": "display_data", "metadata": {"scrapbook": {"name": k, "mime_prefix": "application/papermill.record/"}},
                "data": {"application/papermill.record/text/plain": v}} for k, v in values.items()]
    path = tmp_path / "ch.ipynb"
    path.write_text(json.dumps({"cells": [{"cell_type": "code", "outputs": outputs}]}))
    return path


def test_glued_values_are_read_and_compared(tmp_path):
    assert glued_values(_notebook(tmp_path, {"acc": "99.72", "hard": "92.51"})) == {"acc": "99.72", "hard": "92.51"}
    before = {"results": {"acc": "99.72", "hard": "92.51"}}
    assert differences(before, before) == []
    moved = differences(before, {"results": {"acc": "99.70", "new": "1"}})
    assert moved == ["results.acc: 99.72 -> 99.70", "results.hard: 92.51 -> (absent)", "results.new: (absent) -> 1"]


def test_a_chapter_not_executed_is_a_clear_error(tmp_path):
    with pytest.raises(SPTError, match="not executed yet"):
        glued_values(tmp_path / "missing.ipynb")


def test_the_snapshot_covers_every_chapter():
    from spt.book_args import CHAPTERS
    from spt.fileio import ROOT
    snap = json.loads((ROOT / "tests" / "data" / "glued-cpu.json").read_text())
    assert set(snap) == set(CHAPTERS) and sum(map(len, snap.values())) > 100


def test_the_main_part_glues_no_project_vocabulary():
    # goals met or missed, stretch goals and issue numbers belong to the lab notebook, not to the report
    import re
    from spt.fileio import ROOT
    snap = json.loads((ROOT / "tests" / "data" / "glued-cpu.json").read_text())
    main = ("summary", "paper", "data", "models", "results", "metric", "ablations", "mapping", "discussion")
    bad = [f"{ch}.{k}" for ch in main for k, v in snap[ch].items()
           if re.search(r": met\b|\bstretch goal|[Ii]ssue \d|the goal for the|within \d+: (met|not met)", v)]
    assert not bad, bad


def test_names_are_listed_as_a_sentence_lists_them():
    from spt.report.glue import listed
    assert [listed([]), listed(["a"]), listed(["a", "b"]), listed(["a", "b", "c"], "or")] == ["", "a", "a and b",
                                                                                               "a, b or c"]
