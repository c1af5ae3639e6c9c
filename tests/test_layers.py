"""The package's imports form no circle (issue #20), counting the imports deferred into
functions: a deferred import that closes a circle only hides it."""

import ast
from pathlib import Path

import networkx as nx

PACKAGE = Path(__file__).resolve().parent.parent / "verifier"


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _is_module(name: str) -> bool:
    file = PACKAGE.parent / Path(*name.split("."))
    return file.with_suffix(".py").exists() or (file / "__init__.py").exists()


def import_graph() -> nx.DiGraph:
    """Module -> the package's modules it imports (relative and absolute imports, anywhere
    in the file)."""
    graph = nx.DiGraph()
    for path in PACKAGE.rglob("*.py"):
        name = _module_name(path)
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        graph.add_node(name)
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")[:len(package.split(".")) - (node.level - 1)]
                    target = ".".join(base + ([node.module] if node.module else []))
                else:
                    target = node.module or ""
                candidates = [target] + [f"{target}.{alias.name}" for alias in node.names]
            elif isinstance(node, ast.Import):
                candidates = [alias.name for alias in node.names]
            else:
                continue
            for other in candidates:
                if other.startswith("verifier") and other != name and _is_module(other):
                    graph.add_edge(name, other)
    return graph


def test_the_graph_sees_the_package():
    graph = import_graph()
    assert "verifier.engine.check" in graph and graph.has_edge("verifier.engine.check", "verifier.run_spec")


def test_no_import_circle():
    # A package's __init__ importing its own submodules is not a circle of ideas: leave it out.
    graph = import_graph()
    graph.remove_edges_from([(a, b) for a, b in graph.edges if b.startswith(a + ".")])
    circles = [sorted(c) for c in nx.strongly_connected_components(graph) if len(c) > 1]
    assert circles == []
