"""The chapters and the options of ``spt book execute``, importable without torch (``spt --help`` stays quick)."""
import argparse
import os

CHAPTERS = ["summary", "paper", "data", "models", "results", "metric", "ablations", "mapping", "discussion",
            "reexecute", "labnotebook"]


def add_book_arguments(p) -> None:
    """The options of ``spt book execute`` (and ``python -m spt.book execute``)."""
    p.add_argument("--profile", default="cpu", choices=["smoke", "cpu", "paper"], help="the profile every chapter runs at")
    p.add_argument("--chapter", action="append", choices=CHAPTERS, help="only these chapters (repeatable)")
    p.add_argument("-p", nargs=2, action="append", metavar=("NAME", "VALUE"), help="a chapter parameter (repeatable)")
    p.add_argument("--out", help="the output notebook (one --chapter); default book/_executed/<chapter>-<profile>-"
                                 "<params>.ipynb")
    p.add_argument("--train", action="store_true", help="train what a chosen chapter needs and the store lacks "
                                                        "(refused otherwise, with the cost)")
    p.add_argument("--html", action="store_true", help="also render each executed chapter as HTML beside it")
    p.add_argument("--quiet", action="store_true", help="no progress or cell output")
    p.add_argument("--jobs", type=_positive, default=min(2, os.cpu_count() or 1),
                   help="chapters executed at once, each in its own kernel (the summary after the rest)")




def _positive(text: str) -> int:
    if not text.isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"expects a whole number >= 1, got {text!r}")
    return int(text)
