"""The report layer: what the book's chapters show, computed from the stores.

``tables`` (Table 1, budgets, intervals), ``curves`` (typed learning-curve trends), ``analysis`` (claims and
the numbers chapters glue), ``matched`` (Claim 1 at matched compute), ``strata`` and ``ablations`` (Claim 2),
``mapping`` (Claim 3), ``verdicts`` (each claim's verdict as a record), ``effort`` (tuning effort),
``splits`` (the test splits), ``figures``; ``glue`` pastes numbers into prose and sets how tables render.
"""
from spt.report.glue import book_display, fmt, glue_md, glue_pct, metric_of, show, table_html, table_number  # noqa: F401
