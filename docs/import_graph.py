"""Draw the import graph of a checkout's ``spt/`` package, modules placed on their floors (docs/DESIGN.md).

    python docs/import_graph.py . docs/import-graph-after.png
    git worktree add /tmp/old 52946bd && python docs/import_graph.py /tmp/old docs/import-graph-before.png

Every import between two spt modules is an arrow (function-level ones included); an arrow that runs up a floor is
red, one on a circle of imports orange and thick. The flat layout before the redesign is placed by the
floor each module moved to, so the two pictures compare like for like.
"""
from __future__ import annotations

import ast
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

FLOORS = ["base", "data", "models", "config", "store", "evaluation", "training", "runs", "report", "tools"]
PLACE = {  # module prefix -> floor, for the layout after the redesign and the flat one before it
    "spt": "base", "spt.errors": "base", "spt.names": "base", "spt.names_choices": "base", "spt.fileio": "base",
    "spt.paper": "base", "spt.machine": "base", "spt.book_args": "base", "spt.kernel_quiet": "base",
    "spt.data": "data", "spt.maps": "data", "spt.labels": "data", "spt.datasets": "data", "spt.observations": "data",
    "spt.augment": "data", "spt.sim": "data",
    "spt.models": "models", "spt.mapper": "models", "spt.inference": "models",
    "spt.config": "config", "spt.recipes": "config", "spt.store": "store",
    "spt.evaluation": "evaluation", "spt.metrics": "evaluation", "spt.predictors": "evaluation",
    "spt.evaluation_splits": "evaluation",
    "spt.training": "training", "spt.loop": "training", "spt.train": "training", "spt.mapper_train": "training",
    "spt.models.checks": "training",
    "spt.runs": "runs", "spt.sweep": "runs", "spt.executor": "runs", "spt.plan": "runs", "spt.verify": "runs",
    "spt.bench": "runs",
    "spt.report": "report", "spt.runs_api": "report",
    "spt.cli": "tools", "spt.commands": "tools", "spt.book": "tools", "spt.book_glue": "tools", "spt.__main__": "tools",
}


def floor(module: str) -> int:
    best = max((p for p in PLACE if module == p or module.startswith(p + ".")), key=len)
    return FLOORS.index(PLACE[best])


def graph(root: Path):
    """``{module: path}`` and ``{(importer, imported): module-level?}`` of ``root/spt``."""
    files = {}
    for path in (root / "spt").rglob("*.py"):
        parts = path.relative_to(root).with_suffix("").parts
        files[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    edges = {}
    for module, path in files.items():
        tree = ast.parse(path.read_text())
        package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
        top = {id(n) for n in tree.body}
        for node in ast.walk(tree):
            targets = []
            if isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:  # relative: resolve against the importer's package
                    up = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                    base = ".".join(up + ([base] if base else []))
                if base.startswith("spt"):
                    targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in files else base for a in node.names]
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names if a.name.startswith("spt")]
            for t in targets:
                if t in files and t != module:
                    edges[(module, t)] = edges.get((module, t), False) or id(node) in top
    return files, edges


def circles(edges) -> set:
    """The edges that lie on a circle of imports (function-level ones included; ``spt`` itself, whose API loads on
    first use, left out)."""
    adj = {}
    for (a, b), _ in edges.items():
        if a != "spt" and b != "spt":
            adj.setdefault(a, set()).add(b)

    def reaches(src, dst, seen):
        return src == dst or any(n not in seen and not seen.add(n) and reaches(n, dst, seen) for n in adj.get(src, ()))

    return {(a, b) for a, nbrs in adj.items() for b in nbrs if reaches(b, a, {b})}


def draw(root: Path, out: Path, title: str) -> dict:
    files, edges = graph(root)
    columns = {}
    for m in sorted(files):
        columns.setdefault(floor(m), []).append(m)
    pos = {m: (f, -i) for f, ms in columns.items() for i, m in enumerate(ms)}
    loops = circles(edges)
    height = max(len(ms) for ms in columns.values())
    fig, ax = plt.subplots(figsize=(22, max(8, 0.32 * height + 2)))
    upward = 0
    for (a, b), _ in sorted(edges.items()):
        (x0, y0), (x1, y1) = pos[a], pos[b]
        up = floor(b) > floor(a)
        upward += up
        ax.annotate("", xy=(x1, y1), xytext=(x0, y0), arrowprops=dict(
            arrowstyle="-|>", lw=2.5 if (a, b) in loops else (1.4 if up else 0.4), alpha=0.9 if up else 0.25,
            color="crimson" if up else ("darkorange" if (a, b) in loops else "grey"),
            connectionstyle="arc3,rad=0.15", shrinkA=8, shrinkB=8))
    for m, (x, y) in pos.items():
        ax.text(x, y, m.replace("spt.", "", 1) if m != "spt" else "spt", ha="center", va="center", fontsize=9,
                bbox=dict(boxstyle="round,pad=0.25", fc="white", ec="steelblue", lw=0.8))
    for f in range(len(FLOORS)):
        ax.text(f, 1.3, FLOORS[f], ha="center", fontsize=13, weight="bold")
    ax.set_xlim(-0.7, len(FLOORS) - 0.3)
    ax.set_ylim(-height - 0.5, 2)
    ax.axis("off")
    stats = dict(modules=len(files), imports=len(edges), upward=upward, on_circles=len(loops))
    ax.set_title(f"{title}: {stats['modules']} modules, {stats['imports']} imports between them, "
                 f"{stats['upward']} running up a floor (red), {stats['on_circles']} on a circle (orange)", fontsize=14)
    fig.savefig(out, dpi=80, bbox_inches="tight")
    return stats


if __name__ == "__main__":
    root, out = Path(sys.argv[1]), Path(sys.argv[2])
    print(draw(root, out, sys.argv[3] if len(sys.argv) > 3 else str(root)))
