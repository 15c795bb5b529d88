"""The tree's rules (docs/architecture.md, "Files"; issues 12 and 26): at most 12 modules
at the top of `blocksim/`, no module-level import circle in `blocksim/` or `blocks/`, the
engine never imports the block library, and no module imports a stage above its own
(import-linter's layers contract in pyproject.toml, which `make lint` runs too).

The import graph is read from the source with `ast` (module-level statements only:
an import inside a function runs later and cannot make a circle at import time)."""

import ast
import functools
import os

import networkx as nx
import pytest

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


@functools.cache      # the tree does not change during a session: parse it once a kind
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


def _layers():
    tomllib = pytest.importorskip("tomllib")
    with open(os.path.join(ROOT, "pyproject.toml"), "rb") as f:
        config = tomllib.load(f)["tool"]["importlinter"]
    (contract,) = [c for c in config["contracts"] if c["type"] == "layers"]
    return [[m.strip() for m in layer.split("|")] for layer in contract["layers"]]


def test_the_stages_stack_names_every_module_of_the_engine():
    """A new stage or top-level module gets a place in the stack, or the check would
    not see it."""
    listed = {m for layer in _layers() for m in layer}
    found = {f"blocksim.{n[:-3] if n.endswith('.py') else n}"
             for n in os.listdir(os.path.join(ROOT, "blocksim"))
             if (n.endswith(".py") and n != "__init__.py")
             or os.path.isfile(os.path.join(ROOT, "blocksim", n, "__init__.py"))}
    assert listed == found


def test_no_module_imports_a_stage_above_its_own():
    """import-linter reads every import of blocksim's modules, inside functions too, and
    checks them against the layers of pyproject.toml's [tool.importlinter]."""
    pytest.importorskip("importlinter.cli")     # configures import-linter, as its command
    from importlinter.application import use_cases
    assert use_cases.lint_imports(config_filename=os.path.join(ROOT, "pyproject.toml"),
                                  cache_dir=None, no_logo=True)
