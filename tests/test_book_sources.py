"""The chapters' contract: one `parameters` cell each, no logic of their own, and sweeps that check input."""
import re
from pathlib import Path

import pytest

from spt.book import CHAPTERS, EXECUTION_ORDER
from spt.errors import SPTError
from spt.runs.sweep import load_spec

SRC = Path(__file__).resolve().parents[1] / "book" / "src"
CELL = re.compile(r"```\{code-cell\} ipython3\n(.*?)```", re.S)


@pytest.mark.parametrize("chapter", CHAPTERS)
def test_chapter_has_one_parameters_cell_and_no_definitions(chapter):
    text = (SRC / f"{chapter}.md").read_text()
    cells = CELL.findall(text)
    params = [c for c in cells if re.search(r":tags: \[[^\]]*\bparameters\b", c)]
    assert len(params) == 1, f"{chapter}: expected one parameters cell, found {len(params)}"
    assert "PROFILE" in params[0]
    for c in cells:
        assert not re.search(r"^\s*(def|class)\s", c, re.M), f"{chapter}: logic belongs in spt, not the chapter"


def test_every_chapter_is_in_the_toc_and_executed():
    toc = (SRC.parents[1] / "_toc.yml").read_text()
    assert all(f"book/{c}" in toc for c in CHAPTERS)
    assert sorted(EXECUTION_ORDER) == sorted(CHAPTERS)


@pytest.mark.parametrize("text,needle", [
    ("points: []", "non-empty"),
    ("train: {task: nav}\nchapter: models\npoints: [{a: 1}]", "exactly one"),
    ("train: {task: nav}\npoints: [3]", "mapping"),
    ("train: {task: nav\npoints: [", "YAML"),
])
def test_bad_sweep_files(tmp_path, text, needle):
    p = tmp_path / "s.yaml"
    p.write_text(text)
    with pytest.raises(SPTError, match=needle):
        load_spec(p)


def test_sweep_rejects_unknown_override_before_training(tmp_data, tmp_path):
    from spt.runs.sweep import run_sweep
    p = tmp_path / "s.yaml"
    p.write_text("train: {task: nav, map_size: 7, profile: smoke}\npoints:\n  - {epochs: 1}\n  - {learning_rate: 1}\n")
    with pytest.raises(SPTError, match="unknown config key"):
        run_sweep(p, progress=False)
    assert not (tmp_data / "runs").exists()


def test_repo_sweep_files_parse():
    files = list((SRC.parents[1] / "sweeps").glob("*.yaml")) + list((SRC.parents[1] / "sweeps" / "archive").glob("*.yaml"))
    assert len(files) > 30
    for p in files:
        assert load_spec(p)["points"]


def test_archived_sweeps_resolve_by_name_and_each_has_a_line_in_the_archive_readme():
    from spt.runs.sweep import SWEEPS, results_path, sweep_file
    readme = (SWEEPS / "archive" / "README.md").read_text()
    for p in (SWEEPS / "archive").glob("*.yaml"):
        assert sweep_file(p.stem) == p and f"| `{p.stem}` |" in readme
        assert results_path(p, load_spec(p)).parent.name == "sweeps"  # its CSV stays in data/sweeps
    assert sweep_file("ablations") == SWEEPS / "ablations.yaml"
    with pytest.raises(SPTError, match="not a valid name"):
        sweep_file("../secrets")


def test_a_mistyped_chapter_parameter_is_an_error_listing_the_real_ones():
    from spt.book import check_parameters
    check_parameters("models", {"PROFILE": "smoke", "MAP_SIZE": 30})
    with pytest.raises(SPTError, match=r"no parameter MAPSIZE; its parameters: PROFILE .*MAP_SIZE \(default 15\)"):
        check_parameters("models", {"MAPSIZE": 30})


def test_re_executed_chapters_do_not_overwrite_the_books_notebooks():
    from spt.book import BOOK, default_output
    out = default_output("models", {"PROFILE": "smoke", "MAP_SIZE": 30})
    assert out.parent == BOOK / "_executed" and out.name == "models-smoke-map_size-30.ipynb"


def _notebook_snippet(text: str) -> str:
    start = text.index("```python\nimport spt\n")
    return text[start:text.index("```\n", start + 10) + 3]


def test_the_own_notebook_snippet_runs_and_is_the_same_in_readme_and_book():
    readme = (SRC.parents[1] / "README.md").read_text()
    book = (SRC / "reexecute.md").read_text()
    code = _notebook_snippet(readme)
    assert code == _notebook_snippet(book)
    import matplotlib
    matplotlib.use("Agg")
    namespace = {}
    exec(compile(code.strip("`").removeprefix("python\n"), "README.md", "exec"), namespace)
    assert 0 < namespace["rec"].metrics["hard_action_accuracy"] <= 100
    assert len(namespace["rec"].history_frame) > 0 and namespace["fig"] is not None


def test_the_readme_findings_are_the_stores_verdicts():
    from spt.report.verdicts import claims, readme_rows
    from spt.runs_api import load_run
    readme = (SRC.parents[1] / "README.md").read_text()
    for row in readme_rows(claims("cpu")):
        assert row in readme, f"README out of date (python -m spt.report.verdicts): {row}"
    r = load_run("spt-nav15-cpu-0960a5afcab0")
    assert f"{r.metric('action_accuracy'):.2f} % action accuracy" in readme
    assert f"{r.metric('hard_action_accuracy'):.2f} % on the cells" in readme
    assert f"{r.minutes:.1f} minutes, plans navigation M=15" in readme.replace("\n", " ")
    from spt.evaluation.scoring import score
    assert f"{score('oracle', 'nav', 15, 'cpu')['metrics']['repro_accuracy']:.2f} % on\nour maps" in readme
    gppn = next(c for c in claims("cpu")[1].comparisons if c.other == "GPPN")  # Claim 2 on mazes, in the prose
    assert (f"{abs(gppn.difference):.2f} points {'worse' if gppn.difference < 0 else 'better'} than the tuned GPPN "
            f"(95 % interval {min(abs(gppn.low), abs(gppn.high)):.2f} to {max(abs(gppn.low), abs(gppn.high)):.2f})"
            in " ".join(readme.split()))


def test_every_verdict_names_runs_that_can_be_re_scored_or_says_it_cannot():
    from spt.report.glue import NOT_RESCORABLE, missing_checkpoints
    from spt.report.verdicts import claims
    for v in claims("cpu"):
        if missing_checkpoints(v.runs):
            assert NOT_RESCORABLE in v.caveat, v.claim


def test_every_recipe_a_chapter_names_exists_and_the_profiles_recipe_is_named_right():
    import re

    from spt.config import PROFILES
    from spt.recipes import HISTORY_RECIPES, RECIPES, profile_recipe
    known = set(RECIPES) | set(HISTORY_RECIPES)  # the lab notebook tells the history recipes' story
    for path in SRC.glob("*.md"):
        text = path.read_text()
        named = set(re.findall(r"(?<![}\w])`(\w+)` recipe", text)) | set(re.findall(r"recipe `(\w+)`", text))
        named -= set(PROFILES)  # "the `smoke` and `cpu` recipe": a profile's, not a recipe's name
        assert named <= known, f"{path.name} names recipes that do not exist: {named - known}"
        for said in re.findall(r"profiles train `(\w+)`", text.replace("\n", " ")):
            assert said == profile_recipe("cpu"), f"{path.name}: the profiles train {profile_recipe('cpu')}, not {said}"


def test_a_count_of_levers_matches_its_list():
    import re
    words = {"Two": 2, "Three": 3, "Four": 4, "Five": 5}
    for path in SRC.glob("*.md"):
        text = path.read_text()
        for m in re.finditer(r"\b(Two|Three|Four|Five) levers[^\n]*\n(?:[^\n]*\n)*?\n((?:- [^\n]*\n(?:  [^\n]*\n)*)+)", text):
            bullets = len(re.findall(r"^- ", m.group(2), flags=re.M))
            assert bullets == words[m.group(1)], f"{path.name}: '{m.group(1)} levers' then {bullets} bullets"



MAIN_PART = ("summary", "paper", "data", "models", "results", "metric", "ablations", "mapping", "discussion")


def prose(text: str) -> str:
    """A chapter's Markdown outside its code cells, with each glued value replaced by GLUE."""
    return re.sub(r"\{glue:md\}`[^`]*`", "GLUE", CELL.sub("", text))


@pytest.mark.parametrize("chapter", MAIN_PART)
def test_the_main_part_types_no_result_and_no_run_status_into_prose(chapter):
    # a number with two decimals is a result (a glue gives it); "not run yet" goes stale the day the run lands
    text = prose((SRC / f"{chapter}.md").read_text())
    typed = re.findall(r"[^\n]{0,40}\b\d+\.\d\d\b[^\n]{0,20}", text)
    assert not typed, f"{chapter}: typed-in results {typed}"
    stale = re.findall(r"[^\n]{0,40}(?:not run yet|has not run)[^\n]{0,20}", text)
    assert not stale, f"{chapter}: a run's status typed into prose {stale}"


def test_the_prose_reader_sees_what_a_reader_reads():
    text = "We got {glue:md}`acc` %.\n```{code-cell} ipython3\nx = 97.73\n```\nThe heuristic: 97.73 %.\n"
    assert prose(text) == "We got GLUE %.\n\nThe heuristic: 97.73 %.\n"


def test_chapters_execute_side_by_side_with_the_summary_last(monkeypatch, tmp_path):
    import threading
    import time

    import spt.book as book
    order, running, most, started = [], [0], [0], []
    lock = threading.Lock()

    def fake(chapter, parameters, output, progress=False):
        with lock:
            running[0] += 1
            most[0] = max(most[0], running[0])
            started.append(chapter)
        time.sleep(0.2)
        with lock:
            running[0] -= 1
            order.append(chapter)
        if chapter == "metric":
            raise SPTError("chapter metric failed in cell 3: ValueError: boom")
        return output
    monkeypatch.setattr(book, "execute_chapter", fake)
    monkeypatch.setattr(book, "EXECUTED", tmp_path)
    book.execute("smoke", chapters=["summary", "paper", "data", "reexecute"], jobs=2)
    assert order[-1] == "summary" and sorted(order) == ["data", "paper", "reexecute", "summary"] and most[0] == 2
    longest = sorted(["paper", "data", "reexecute"], key=lambda c: -(SRC / f"{c}.md").stat().st_size)
    assert started[:2] == longest[:2]  # the longest sources start first (in the whole book, the lab notebook)
    order.clear()
    with pytest.raises(SPTError, match="chapter metric failed"):
        book.execute("smoke", chapters=["summary", "metric", "paper"], jobs=2)
    assert "summary" not in order  # a failed chapter stops the book before the summary reads its stores


@pytest.mark.parametrize("chapter", CHAPTERS)
def test_no_chapter_types_a_measured_ratio_or_duration_into_prose(chapter):
    # "about 2x", "about 40 minutes": measured figures that go stale; a glue gives them, or the prose does without
    text = prose((SRC / f"{chapter}.md").read_text())
    typed = re.findall(r"[^\n]{0,40}about \d+(?:\.\d+)?(?:×| minutes)[^\n]{0,20}", text)
    assert not typed, f"{chapter}: {typed}"


def test_an_out_that_is_a_folder_is_refused_before_anything_runs(tmp_path):
    import spt.book as book
    with pytest.raises(SPTError, match="is a folder; name the notebook"):
        book.execute("smoke", chapters=["paper"], output=tmp_path)
    assert not list(tmp_path.iterdir()) and not list(tmp_path.parent.glob(f"{tmp_path.name}.ipynb.tmp"))


def test_no_shown_code_line_is_wider_than_the_page():
    """A fenced block a reader sees (not a code cell) keeps its lines to 80 characters, about what the page shows at
    1400 px before a block scrolls; a file the book includes whole (literalinclude) too."""
    wide = []
    for path in sorted(SRC.glob("*.md")):
        inside = cell = False
        for n, line in enumerate(path.read_text().splitlines(), 1):
            if line.startswith("```"):
                inside, cell = (not inside), ("{code-cell}" in line or "{literalinclude}" in line) and not inside
                if "{literalinclude}" in line:
                    included = (SRC.parent / line.split("}", 1)[1].strip()).resolve()  # relative to the executed book/
                    wide += [f"{included.name}:{i}" for i, x in enumerate(included.read_text().splitlines(), 1)
                             if len(x) > 80]
                continue
            if inside and not cell and len(line) > 80:
                wide.append(f"{path.name}:{n}")
    assert not wide, f"code lines wider than the page: {wide}"
