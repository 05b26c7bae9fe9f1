"""Executes every chapter at the smoke profile with papermill and reads the values and verdicts it glues."""
import json
import re

import pytest

from spt.book import CHAPTERS, execute_chapter, shared_kernel
from spt.report.verdicts import WORDS

SRC = __import__("pathlib").Path(__file__).resolve().parents[1] / "book" / "src"


def _glued(nb: dict) -> dict:
    """{name: markdown text} of every myst-nb glue output in an executed notebook."""
    out = {}
    for cell in nb["cells"]:
        for o in cell.get("outputs", []):
            book = (o.get("metadata") or {}).get("scrapbook", {})
            if book.get("name"):
                prefix = book.get("mime_prefix", "")
                text = o["data"].get(prefix + "text/markdown") or o["data"].get(prefix + "text/plain")
                out[book["name"]] = "".join(text) if isinstance(text, list) else text
    return out


_EXECUTED = {}


@pytest.fixture(scope="module")
def kernel():
    """One kernel for every chapter of this file, each from a reset namespace (``spt.book.shared_kernel``):
    the chapters' own work is what a test then takes, not a kernel's start and torch's import."""
    with shared_kernel() as km:
        yield km


def executed(chapter: str, tmp_path_factory, kernel) -> dict:
    """The chapter executed at the smoke profile (once per test session)."""
    if chapter not in _EXECUTED:
        path = execute_chapter(chapter, {"PROFILE": "smoke"}, tmp_path_factory.mktemp("nb") / f"{chapter}.ipynb",
                               kernel=kernel)
        _EXECUTED[chapter] = json.loads(path.read_text())
    return _EXECUTED[chapter]


@pytest.fixture(scope="module")
def results_notebook(tmp_path_factory, kernel):
    return executed("results", tmp_path_factory, kernel)


# the verdict words each chapter glues (the summary all four; each claim's chapter its own)
VERDICTS = {"summary": ("verdict1_word", "verdict2_word", "verdict3_word", "verdict4_word"),
            "results": ("claim1_word",), "ablations": ("claim2_word",), "mapping": ("claim3_word",)}


@pytest.mark.parametrize("chapter", CHAPTERS)
def test_every_chapter_executes_at_smoke_and_glues_what_its_prose_reads(chapter, tmp_path_factory, kernel):
    glued = _glued(executed(chapter, tmp_path_factory, kernel))
    wanted = set(re.findall(r"\{glue:md\}`([^`]+)`", (SRC / f"{chapter}.md").read_text()))
    assert wanted <= set(glued), f"{chapter}: prose reads values nothing glued: {sorted(wanted - set(glued))}"
    broken = {k: v for k, v in glued.items() if not (v or "").strip() or re.search(r"\bnan\b|\bNone\b", v)}
    assert not broken, f"{chapter}: glued values that do not read as text: {broken}"
    if chapter not in ("reexecute", "labnotebook"):  # the main part labels rows by planner; run IDs are the appendix's
        cells = executed(chapter, tmp_path_factory, kernel)["cells"]
        html = "".join("".join(o.get("data", {}).get("text/html", "")) for c in cells
                       for o in c.get("outputs", []))
        ids = re.findall(r"<t[dh][^>]*>\s*((?:spt|vin|gppn|mapper)-[a-z]+\d+-\w+-[0-9a-f]{12})", html)
        assert not ids, f"{chapter}: run IDs as table cells {ids[:3]}"
    words = [glued[name] for name in VERDICTS.get(chapter, ())]
    assert set(words) <= set(WORDS), f"{chapter}: verdict words {words}"


def test_the_smoke_summary_calls_every_claim_inconclusive_or_answers_it_from_what_smoke_stores(tmp_path_factory,
                                                                                               kernel):
    glued = _glued(executed("summary", tmp_path_factory, kernel))
    for n, chapter in ((1, "results"), (2, "ablations"), (3, "mapping")):  # one verdict, wherever it is shown
        assert _glued(executed(chapter, tmp_path_factory, kernel))[f"claim{n}_word"] == glued[f"verdict{n}_word"]
    # claims 1-3 rest on cpu-profile experiments: at smoke they are not run, so they cannot be judged; the reproduction's
    # 84 % is re-scored at any profile, and its metric fails a perfect planner there too
    assert [glued[f"verdict{n}_word"] for n in (1, 2, 3)] == ["inconclusive"] * 3
    assert glued["verdict4_word"] == "not supported"


def test_results_chapter_glues_a_verdict_and_the_lab_notebook_the_first_rounds_details(results_notebook, tmp_path_factory,
                                                                               kernel):
    glued = _glued(results_notebook)
    assert "nan" not in glued["total_hours"].lower()
    assert glued["matched_word"].rsplit(": ", 1)[1] in WORDS
    appendix = _glued(executed("labnotebook", tmp_path_factory, kernel))  # the first round's details live there
    assert "Claim 1" in appendix["first_round_verdict"]
    assert appendix["matched_verdict"].strip()
    value, lo, hi = map(float, re.fullmatch(r"([\d.]+) \[([\d.]+), ([\d.]+)\]", appendix["euclid_interval"]).groups())
    assert lo <= value <= hi and hi - lo < 20


def test_the_injected_parameters_cell_is_kept_but_not_rendered(results_notebook):
    injected = [c for c in results_notebook["cells"] if "injected-parameters" in c["metadata"].get("tags", [])]
    assert len(injected) == 1 and "remove-cell" in injected[0]["metadata"]["tags"]
    assert "smoke" in "".join(injected[0]["source"])
