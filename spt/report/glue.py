"""Small helpers the chapters use to paste numbers into prose (myst-nb glue) and show tables."""
from __future__ import annotations

import math

from IPython.display import Markdown, display
from IPython import get_ipython
from spt.evaluation.metrics import t_half_width
from spt.store import RunStore
from myst_nb import glue
import matplotlib.pyplot as plt
import pandas as pd
import numpy as np

NOT_RESCORABLE = "not re-scorable from this repository"


def fmt(value, digits: int = 2) -> str:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return "n/a" if isinstance(value, float) and math.isnan(value) else f"{value:.{digits}f}"
    return str(value)


def glue_md(name: str, value, digits: int = 2):
    """Glue ``value`` as inline markdown, pasted in prose with {glue:md}`name`."""
    glue(name, Markdown(fmt(value, digits)), display=False)


def glue_pct(name: str, value, missing: str = "not run at this profile"):
    """Glue a percentage with its unit ("99.72 %"), or ``missing`` where there is no number, so that a sentence
    reads whole either way (the prose writes {glue:md}`name` without a "%" after it)."""
    number = isinstance(value, (int, float)) and not isinstance(value, bool) and not math.isnan(value)
    glue_md(name, f"{value:.2f} %" if number else missing)


def metric_of(rec, metric: str = "action_accuracy"):
    """A run record's (``RunRecord``) test metric, or what stands in for it (not run / diverged / running)."""
    if rec is None:
        return "not run"
    if not rec.complete:
        return rec.status.value
    return rec.metric(metric)


def show(fig):
    """Display a figure once, as an image in the notebook's output, and free it."""
    display(fig)
    plt.close(fig)


def table_number(v) -> str:
    """A float as the book's tables show it: two decimals, or two significant digits below 0.1 (learning rates)."""
    if isinstance(v, float):
        if math.isnan(v):
            return "—"
        return f"{v:.2f}" if abs(v) >= 0.1 or v == 0 else f"{v:.2g}"
    return str(v)


READABLE = {"action_accuracy": "action %", "hard_action_accuracy": "hard-cell %", "pct_opt": "%Opt", "pct_suc": "%Suc",
            "repro_accuracy": "reproduction's metric %", "hard_cell_share": "hard-cell share %", "mse": "MSE",
            "train_minutes": "training minutes", "cpu_minutes": "CPU-minutes", "train_seconds": "training seconds",
            "val_action_accuracy": "val action %", "val_hard_action_accuracy": "val hard-cell %",
            "val_pct_opt": "val %Opt", "val_loss": "val loss", "test_loss": "test loss", "num_maps": "maps",
            "training_maps": "training maps", "map_size": "M", "budget_minutes": "budget (CPU-minutes)"}


def readable(label):
    """A column label as a reader reads it: the book's names for metrics, otherwise underscores as spaces."""
    return READABLE.get(label, label.replace("_", " ")) if isinstance(label, str) else label


def _breakable(v) -> str:
    """``table_number``, and a text cell may break after "_" and "/" (sweep names, file paths), so that a narrow
    column wraps instead of pushing the table past the page; <wbr> is not copied with the text."""
    text = table_number(v)
    return text.replace("_", "_<wbr>").replace("/", "/<wbr>") if isinstance(v, str) and "<" not in v else text


def table_html(df) -> str:
    """A DataFrame as the book shows it: numbers by ``table_number``, no index column when the index is only
    row numbers, inside a container that scrolls sideways instead of being cut off."""
    if not isinstance(df.columns, pd.MultiIndex) and df.columns.is_unique:
        renamed = df.rename(columns=readable)
        df = renamed if renamed.columns.is_unique else df
    styler = df.style.format(_breakable).set_table_attributes('class="dataframe"')
    counts = [c for c in df.columns if pd.api.types.is_float_dtype(df[c]) and len(df[c].dropna())
              and (df[c].dropna() % 1 == 0).all() and (df[c].dropna().abs() >= 1).all()]
    if counts:  # a column of whole numbers (counts stored as floats) reads as integers
        styler = styler.format(lambda v: "—" if v != v else f"{v:.0f}", subset=counts)
    if isinstance(df.index, pd.RangeIndex):
        styler = styler.hide(axis="index")
    return f'<div style="overflow-x:auto;max-width:100%">{styler.to_html()}</div>'


def book_display() -> None:
    """Make every DataFrame a chapter displays render through ``table_html`` (called once per chapter)."""
    shell = get_ipython()
    if shell is not None:
        shell.display_formatter.formatters["text/html"].for_type(pd.DataFrame, table_html)


def listed(names, last: str = "and") -> str:
    """Names as a sentence lists them: "a", "a and b", "a, b and c" (``last`` the word before the last one)."""
    names = [str(n) for n in names]
    return ", ".join(names[:-1]) + f" {last} " * (len(names) > 1) + (names[-1] if names else "")


def mean_pm(mean: float, half: float) -> str:
    """A mean with its interval half-width as the book writes it ("98.10 ± 0.05"; the mean alone without one)."""
    return f"{mean:.2f}" if math.isnan(half) else f"{mean:.2f} ± {half:.2f}"


def seeds_cell(values, missing: str = "not run") -> str:
    """Values over seeds as one table cell: mean ± 95 % t-interval half-width (``missing`` when there are none)."""

    v = np.asarray(values, dtype=float)
    return missing if not len(v) else mean_pm(float(v.mean()), t_half_width(v))


def missing_checkpoints(runs, store=None) -> list[str]:
    """The runs among ``runs`` whose ``best.pt`` is not in this checkout (``spt verify`` cannot re-score them)."""
    store = store or RunStore()
    return [r for r in runs if not store.checkpoint(r).is_file()]


def rescorable_note(runs, store=None) -> str:
    """A line for under a table of stored runs: how many of them have no checkpoint here (their numbers are
    not re-scorable from this repository); empty where every one has."""
    runs = list(runs)
    missing = missing_checkpoints(runs, store)
    if not missing:
        return ""
    who = ("The run in this table has" if len(runs) == 1 else
           f"{'All' if len(missing) == len(runs) else f'{len(missing)} of'} {len(runs)} runs in this table have")
    return (f"*{who} no checkpoint in this repository (trained before checkpoints were committed): "
            f"{'its' if len(runs) == 1 else 'their'} numbers are {NOT_RESCORABLE}.*")
