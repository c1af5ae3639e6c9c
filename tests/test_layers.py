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
                # ``from P import m`` imports the module P.m when there is one, else a name of P.
                candidates = [f"{target}.{alias.name}" if _is_module(f"{target}.{alias.name}") else target
                              for alias in node.names]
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
    assert "verifier.checking.compiled_batch" in graph and graph.has_edge("verifier.checking.compiled_batch", "verifier.checking.spec")


def test_no_import_circle():
    # A package's __init__ importing its own submodules is not a circle of ideas: leave it out.
    graph = import_graph()
    graph.remove_edges_from([(a, b) for a, b in graph.edges if b.startswith(a + ".")])
    circles = [sorted(c) for c in nx.strongly_connected_components(graph) if len(c) > 1]
    assert circles == []


#: The wings from the bottom up (docs/architecture.md). A module imports only its own wing and
#: the wings of lower layers; wings of one layer do not import each other.
LAYERS = (
    ("base",),
    ("world",),
    ("engine", "traces", "properties"),
    ("models",),
    ("checking",),
    ("studies",),
    ("reports",),
    ("api",),
    ("cli",),
)
#: The modules at the package's root: the foundation every wing may use, the public face
#: (in the api layer) and ``python -m verifier`` (in the cli layer).
ROOT_WINGS = {"verifier.errors": "base", "verifier.schemas": "base", "verifier.cache": "base",
              "verifier.explore": "base", "verifier.version": "base", "verifier": "api",
              "verifier.__main__": "cli"}
RANK = {wing: rank for rank, layer in enumerate(LAYERS) for wing in layer}


def wing_of(module: str) -> str:
    if module in ROOT_WINGS:
        return ROOT_WINGS[module]
    return module.split(".")[1]


def test_every_module_has_a_wing():
    assert sorted({wing_of(m) for m in import_graph()} - set(RANK)) == []


def _upward_imports(graph: nx.DiGraph) -> list[tuple[str, str]]:
    return sorted((a, b) for a, b in graph.edges
                  if wing_of(a) != wing_of(b) and RANK[wing_of(a)] <= RANK[wing_of(b)])


def test_imports_run_down_the_layers():
    assert _upward_imports(import_graph()) == []


def test_an_upward_import_is_caught():
    graph = nx.DiGraph([("verifier.models.ssync", "verifier.world.grid")])
    graph.add_edge("verifier.world.grid", "verifier.models.ssync")
    graph.add_edge("verifier.traces.replay", "verifier.properties.polygon")
    assert _upward_imports(graph) == [("verifier.traces.replay", "verifier.properties.polygon"),
                                      ("verifier.world.grid", "verifier.models.ssync")]


def _faces() -> dict[str, list[str]]:
    """Each wing's ``__all__``: the modules other wings may import."""
    faces = {}
    for init in PACKAGE.glob("*/__init__.py"):
        for node in ast.parse(init.read_text(encoding="utf-8")).body:
            if isinstance(node, ast.Assign) and any(getattr(t, "id", "") == "__all__" for t in node.targets):
                faces[init.parent.name] = ast.literal_eval(node.value)
    return faces


def test_wings_import_only_what_a_face_lists():
    faces = _faces()
    outside = sorted((a, b) for a, b in import_graph().edges
                     if wing_of(a) != wing_of(b) and b.count(".") == 2
                     and b.split(".")[2] not in faces.get(wing_of(b), ()))
    assert outside == []


def test_every_face_lists_modules_that_exist():
    for wing, names in _faces().items():
        if wing in ("cli", "api"):
            continue
        tree = ast.parse((PACKAGE / wing / "__init__.py").read_text(encoding="utf-8"))
        own = {t.id for node in tree.body if isinstance(node, ast.Assign) for t in node.targets}
        assert [n for n in names if not (PACKAGE / wing / f"{n}.py").exists() and n not in own] == [], wing


def private_names_crossing() -> list[str]:
    """``from M import _name`` and ``M._name`` where M is another module of the package."""
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        modules = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and (node.level or (node.module or "").startswith("verifier")):
                for alias in node.names:
                    if alias.name.startswith("_") and not alias.name.startswith("__"):
                        found.append(f"{path.relative_to(PACKAGE.parent)}: {alias.name}")
                    modules.add(alias.asname or alias.name)
        for node in ast.walk(tree):
            if (isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__")
                    and isinstance(node.value, ast.Name) and node.value.id in modules):
                found.append(f"{path.relative_to(PACKAGE.parent)}: {node.value.id}.{node.attr}")
    return found


def test_no_private_name_crosses_a_module():
    assert private_names_crossing() == []
