"""Small helpers the chapters use to paste numbers into prose (myst-nb glue) and show tables."""
from __future__ import annotations

import math

from IPython.display import Markdown


def fmt(value, digits: int = 2) -> str:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return "n/a" if isinstance(value, float) and math.isnan(value) else f"{value:.{digits}f}"
    return str(value)


def glue_md(name: str, value, digits: int = 2):
    """Glue ``value`` as inline markdown, pasted in prose with {glue:md}`name`."""
    from myst_nb import glue
    glue(name, Markdown(fmt(value, digits)), display=False)


def metric_of(rec, metric: str = "action_accuracy"):
    """A run record's test metric, or what stands in for it (not run / diverged / running)."""
    if rec is None:
        return "not run"
    if rec["status"] != "complete":
        return rec["status"]
    return rec["metrics"][metric]


def show(fig):
    """Display a figure once, as an image in the notebook's output, and free it."""
    import matplotlib.pyplot as plt
    from IPython.display import display
    display(fig)
    plt.close(fig)
