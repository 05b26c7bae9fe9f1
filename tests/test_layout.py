"""The package's floors: every import runs down (or sideways within a floor), never up; no circle; the public API
resolves. The floors are the pipeline a newcomer reads (docs/DESIGN.md)."""
import ast
import importlib
import importlib.util
import pkgutil
from pathlib import Path

import spt

PACKAGE = Path(spt.__file__).parent
# lowest first; a module's floor is that of the longest prefix listed
FLOORS = [
    ("base", ("spt", "spt.errors", "spt.names", "spt.names_choices", "spt.fileio", "spt.paper", "spt.machine",
              "spt.book_args", "spt.kernel_quiet")),
    ("data", ("spt.data",)),
    ("models", ("spt.models",)),
    ("config", ("spt.config", "spt.recipes")),
    ("store", ("spt.store",)),
    ("evaluation", ("spt.evaluation",)),
    ("training", ("spt.training",)),
    ("runs", ("spt.runs", "spt.bench", "spt.bench_baselines")),  # experiments and the benchmarks that size them
    ("report", ("spt.report", "spt.runs_api")),
    ("tools", ("spt.cli", "spt.commands", "spt.book", "spt.book_glue", "spt.__main__")),
]
# imports that run up a floor, each on purpose (function-level, named here with the reason)
UPWARD_ON_PURPOSE: dict = {}  # (importer, imported) -> reason; none today


def floor_of(module: str) -> int:
    best, floor = -1, None
    for i, (_, prefixes) in enumerate(FLOORS):
        for p in prefixes:
            if (module == p or module.startswith(p + ".")) and len(p) > best:
                best, floor = len(p), i
    assert floor is not None, f"{module} is on no floor: add it to FLOORS and docs/DESIGN.md"
    return floor


def modules():
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        yield ".".join(parts[:-1] if parts[-1] == "__init__" else parts), path


def imports_of(path):
    """(imported module, whether inside a function) for every spt import of a file."""
    tree = ast.parse(path.read_text())
    inside = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            inside |= {id(n) for n in ast.walk(node) if n is not node}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("spt"):
            for alias in node.names:  # `from spt.x import y` may import the module spt.x.y
                sub = f"{node.module}.{alias.name}"
                is_module = _is_pkg(node.module) and importlib.util.find_spec(sub) is not None
                yield (sub if is_module else node.module), id(node) in inside
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("spt"):
                    yield alias.name, id(node) in inside


def _is_pkg(name):
    spec = importlib.util.find_spec(name)
    return spec is not None and spec.submodule_search_locations is not None


def test_every_import_runs_down_a_floor():
    upward = []
    for module, path in modules():
        for target, _ in imports_of(path):
            if floor_of(target) > floor_of(module) and (module, target) not in UPWARD_ON_PURPOSE:
                upward.append(f"{module} -> {target}")
    assert not upward, "imports running up a floor: " + "; ".join(sorted(set(upward)))


def test_no_module_level_import_circle():
    graph = {}
    for module, path in modules():
        graph[module] = {t for t, in_function in imports_of(path) if not in_function and t != module}
    seen, stack = set(), []

    def visit(node):
        if node in stack:
            raise AssertionError("import circle: " + " -> ".join(stack[stack.index(node):] + [node]))
        if node in seen:
            return
        stack.append(node)
        for nxt in graph.get(node, ()):
            if not (node == "spt" or nxt == "spt"):  # spt/__init__ imports nothing at module level
                visit(nxt)
        stack.pop()
        seen.add(node)

    for m in graph:
        visit(m)


def test_the_public_api_resolves_and_every_module_imports():
    for name in spt.__all__:
        assert getattr(spt, name) is not None, name
    for info in pkgutil.walk_packages(spt.__path__, "spt."):
        if info.name not in ("spt.__main__", "spt.data.sim.habitat_backend"):  # habitat-sim is optional
            importlib.import_module(info.name)


def test_the_parser_and_the_commands_agree():
    from spt import cli, commands
    assert set(cli.RUN_SORT_KEYS) == set(commands.RUN_SORTS)
    def handlers(parser):
        for action in parser._actions:
            if action.__class__.__name__ == "_SubParsersAction":
                for name, sub in action.choices.items():
                    func = sub.get_default("func")
                    yield from ([(name, func)] if func else handlers(sub))

    found = list(handlers(cli.build_parser()))
    assert len(found) >= 10
    for name, func in found:
        assert hasattr(commands, f"cmd_{func}"), name


def test_few_function_level_imports_each_with_its_reason():
    lazy = []
    for module, path in modules():
        src = path.read_text()
        lines = src.split("\n")
        for node in ast.walk(ast.parse(src)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                lazy += [(module, lines[n.lineno - 1]) for n in ast.walk(node)
                         if isinstance(n, (ast.Import, ast.ImportFrom)) and n is not node]
    assert len(lazy) <= 20, f"{len(lazy)} function-level imports (at most 20)"
    unexplained = [f"{m}: {line.strip()}" for m, line in lazy if "#" not in line]
    assert not unexplained, "function-level imports without a reason: " + "; ".join(unexplained)


def test_no_module_above_400_lines():
    long = [f"{m} ({len(p.read_text().splitlines())})" for m, p in modules() if len(p.read_text().splitlines()) > 400]
    assert not long, "modules above 400 lines: " + ", ".join(long)
