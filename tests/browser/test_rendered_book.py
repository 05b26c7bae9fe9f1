"""Opens the built book in a real headless Chromium (Debian's package) and checks what a reader sees.

Run after `make book` (CI: `make book PROFILE=smoke`). Skips when the book or Chromium is absent,
unless SPT_REQUIRE_BOOK=1, which turns a skip into a failure.
"""
import os
import re
import shutil
from pathlib import Path

import pytest

HTML = Path(__file__).resolve().parents[2] / os.environ.get("SPT_BOOK_HTML", "_build/html") / "book"
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-quic"]


def _missing(reason):
    if os.environ.get("SPT_REQUIRE_BOOK") == "1":
        pytest.fail(reason)
    pytest.skip(reason)


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    if not (HTML / "results.html").is_file():
        _missing("book not built (run `make book`)")
    if not Path(CHROMIUM).exists():
        _missing("chromium not installed (apt-get install chromium)")
    sync_api = pytest.importorskip("playwright.sync_api")
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS[1:],
                              headless=True)
        ctx = b.new_context()
        yield ctx
        ctx.close()
        b.close()


def _open(browser, page_name):
    page = browser.new_page()
    page.goto((HTML / page_name).as_uri())
    page.wait_for_load_state("load")
    return page


def test_results_page_shows_table1_with_numbers(browser):
    page = _open(browser, "results.html")
    assert "Table 1" in page.title() or "Table 1" in page.inner_text("h1")
    tables = page.query_selector_all("table")
    assert tables, "no table rendered"
    texts = [t.inner_text() for t in tables]
    # the protocol's Table 1 comes first (cells "not run" until its runs exist), the first round's below it
    assert any(t.startswith("planner") and "Nav M=15" in t and "GPPN" in t for t in texts), \
        "the protocol's Table 1 is not rendered"
    first_round = [i for i, t in enumerate(texts) if "SPT (paper)" in t]
    assert first_round, "no table holds the paper's row beside ours"
    text, table = texts[first_round[0]], tables[first_round[0]]
    for row in ("SPT (paper)", "SPT (ours", "Oracle"):
        assert row in text
    assert "99.07" in text  # the paper's value beside ours
    numbers = re.findall(r"\b\d{1,3}\.\d{1,2}\b", text)
    assert len(numbers) > 20
    oracle_row = next(r for r in table.query_selector_all("tr") if "Oracle" in r.inner_text())
    assert "100.0" in oracle_row.inner_text()


@pytest.mark.parametrize("page_name", ["data.html", "models.html"])
def test_figures_load(browser, page_name):
    page = _open(browser, page_name)
    images = page.query_selector_all("main img")
    assert images, f"no figures on {page_name}"
    loaded = page.evaluate("Array.from(document.querySelectorAll('main img')).map(i => i.complete && i.naturalWidth > 0)")
    assert all(loaded), f"{loaded.count(False)} of {len(loaded)} figures failed to load on {page_name}"


def test_summary_pastes_numbers(browser):
    text = _open(browser, "summary.html").inner_text("main")
    assert "What we found" in text
    assert re.search(r"returns \d+\.\d\d %", text), "the oracle's reproduction-metric score is not pasted"


MAIN_PART = ["summary", "paper", "data", "models", "results", "metric", "ablations", "mapping", "discussion"]


@pytest.mark.parametrize("name", MAIN_PART)
def test_no_table_or_code_block_of_the_main_part_is_wider_than_the_page_at_1400_px(browser, name):
    page = browser.new_page()
    page.set_viewport_size({"width": 1400, "height": 900})
    page.goto((HTML / f"{name}.html").as_uri())
    page.wait_for_load_state("load")
    # a shown table or code block that scrolls sideways in its own box (a folded code cell is not shown)
    wide = page.evaluate("""() => {
        const main = document.querySelector('main');
        return Array.from(main.querySelectorAll('table, pre'))
            .filter(e => e.offsetParent !== null && (e.innerText || '').trim())
            .map(e => [e, e.tagName === 'TABLE' ? e.parentElement : e])
            .filter(([, box]) => box.scrollWidth > box.clientWidth + 2)
            .map(([e, box]) => [e.tagName, box.scrollWidth, box.clientWidth, e.innerText.slice(0, 40)]);
    }""")
    assert not wide, f"{name}: wider than the text column (tag, width, start): {wide[:4]}"
