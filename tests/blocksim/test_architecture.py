"""The tree's rules (docs/architecture.md, "Files"; issue 12): at most 12 modules at the
top of `blocksim/`, no module-level import circle in `blocksim/` or `blocks/`, and the
engine never imports the block library.

The import graph is read from the source with `ast` (module-level statements only:
an import inside a function runs later and cannot make a circle at import time)."""

import ast
import os

import networkx as nx

ROOT = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", ".."))
PACKAGES = ("blocksim", "blocks")


def _module_files():
    for package in PACKAGES:
        for folder, _, names in os.walk(os.path.join(ROOT, package)):
            for name in names:
                if name.endswith(".py"):
                    path = os.path.join(folder, name)
                    parts = os.path.relpath(path, ROOT)[:-3].split(os.sep)
                    is_package = parts[-1] == "__init__"
                    yield path, ".".join(parts[:-1] if is_package else parts), is_package


def _exists(module):
    base = os.path.join(ROOT, *module.split("."))
    return os.path.isfile(base + ".py") or os.path.isfile(os.path.join(base, "__init__.py"))


def import_graph(module_level=True):
    """module -> the modules of blocksim/blocks it imports (at module level, or anywhere)."""
    graph = nx.DiGraph()
    for path, module, is_package in _module_files():
        graph.add_node(module)
        package = module if is_package else module.rpartition(".")[0]
        with open(path, encoding="utf-8") as f:
            tree = ast.parse(f.read(), path)
        for node in (tree.body if module_level else ast.walk(tree)):
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    parts = package.split(".")[:len(package.split(".")) - node.level + 1]
                    base = ".".join(parts + ([node.module] if node.module else []))
                submodules = [f"{base}.{alias.name}" for alias in node.names]
                # `from . import x` of submodules imports those; else the module itself
                targets = (submodules if all(_exists(m) for m in submodules) else [base])
            else:
                continue
            graph.add_edges_from((module, t) for t in targets if t.split(".")[0] in PACKAGES)
    return graph


def test_the_top_level_holds_at_most_12_modules():
    top = sorted(n for n in os.listdir(os.path.join(ROOT, "blocksim")) if n.endswith(".py"))
    assert len(top) <= 12, top


def test_no_module_level_import_circle():
    graph = import_graph()
    circles = [sorted(c) for c in nx.strongly_connected_components(graph) if len(c) > 1]
    assert circles == []


def test_the_graph_reads_each_import_form():
    """Edges known from the source: a relative import up a level, an absolute one, and
    `from . import module` (blocks/marine imports its `_checks` module that way)."""
    graph = import_graph()
    assert graph.has_edge("blocksim.compiler.model", "blocksim.block")
    assert graph.has_edge("blocks.control.resolved_rate", "blocks.robotics.kinematics")
    assert graph.has_edge("blocks.marine.spectra", "blocks.marine._checks")
    assert not graph.has_edge("blocks.marine.spectra", "blocks.marine")


def test_the_engine_never_imports_the_library():
    graph = import_graph(module_level=False)
    reached = {t for s, t in graph.edges
               if s.split(".")[0] == "blocksim" and t.split(".")[0] == "blocks"}
    assert reached == set()
