"""The package's layers, read from its imports (ast, no module is imported): numerics never
import plotting, the case schema, stages, the run folder, the report, the CLI or the API;
plotting never imports stages or above; `continuation` imports nothing of the package;
no two modules import each other, directly or round a circle; only the CLI and the
report choose matplotlib's backend. docs/architecture.md names the same layers.

The one allowed upward import: a result object's ``plot*`` method delegating to
``lco_continuation.plotting`` by an import inside that method."""
from __future__ import annotations

import ast
import re
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "lco_continuation"

#: layer of each top-level module or subpackage; a module may import its own layer and
#: those below it (smaller numbers)
LAYERS = {
    "__init__": 0, "continuation": 0, "geometry": 0,
    "structure": 1, "aero": 1, "rfa": 1, "model": 1, "nonlinear": 1, "flutter": 1,
    "hb": 1, "periodic": 1, "simulate": 1, "section": 1, "nastran": 1,
    "plotting": 2, "cases": 2,
    "store": 3, "progress": 3, "preflight": 3, "pipeline": 3, "stages": 3, "reporting": 3,
    "cli": 4, "api": 4, "__main__": 4,
}
LAYER_NAMES = {0: "foundations", 1: "numerics", 2: "plotting and the case schema",
               3: "stages and the run folder", 4: "command line and API"}


@dataclass(frozen=True)
class Import:
    source: str          # importing module, dotted
    target: str          # imported module, dotted (re-exports of a package resolved)
    function: str        # enclosing function, "" at module level
    line: int


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _modules() -> dict:
    return {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _reexports(modules) -> dict:
    """package -> {name: defining submodule} from its __init__'s relative imports."""
    out = {}
    for name, path in modules.items():
        if path.name != "__init__.py":
            continue
        table = {}
        for node in ast.parse(path.read_text()).body:
            if isinstance(node, ast.ImportFrom) and node.level == 1 and node.module:
                for alias in node.names:
                    table[alias.asname or alias.name] = f"{name}.{node.module}"
        out[name] = table
    return out


def _enclosing_functions(tree) -> dict:
    owner = {}

    def visit(node, fn):
        for child in ast.iter_child_nodes(node):
            here = child.name if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)) else fn
            owner[child] = fn
            visit(child, here)
    visit(tree, "")
    return owner


def _imports() -> list:
    modules = _modules()
    reexports = _reexports(modules)
    found = []
    for name, path in modules.items():
        tree = ast.parse(path.read_text())
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        owner = _enclosing_functions(tree)
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")[:len(package.split(".")) - node.level + 1]
                    module = ".".join(base + ([node.module] if node.module else []))
                else:
                    module = node.module or ""
                targets = []
                for alias in node.names:
                    if f"{module}.{alias.name}" in modules:
                        targets.append(f"{module}.{alias.name}")
                    else:
                        targets.append(reexports.get(module, {}).get(alias.name, module))
            else:
                continue
            for target in targets:
                if target.startswith("lco_continuation") and target != name:
                    found.append(Import(name, target, owner.get(node, ""), node.lineno))
    return found


def _part(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def _delegates_plot(imp: Import) -> bool:
    return imp.function.startswith("plot") and _part(imp.target) == "plotting"


IMPORTS = _imports()


def test_every_module_has_a_layer():
    missing = sorted({_part(m) for m in _modules()} - set(LAYERS))
    assert not missing, f"modules with no layer in LAYERS: {missing}"


def test_no_import_goes_up_a_layer():
    upward = [f"{i.source}:{i.line} ({LAYER_NAMES[LAYERS[_part(i.source)]]}) imports "
              f"{i.target} ({LAYER_NAMES[LAYERS[_part(i.target)]]})"
              for i in IMPORTS
              if LAYERS[_part(i.target)] > LAYERS[_part(i.source)] and not _delegates_plot(i)]
    assert not upward, "\n".join(upward)


def test_cases_and_plotting_do_not_import_each_other():
    across = [f"{i.source}:{i.line} imports {i.target}" for i in IMPORTS
              if {_part(i.source), _part(i.target)} == {"cases", "plotting"}]
    assert not across, "\n".join(across)


def test_continuation_knows_nothing_of_the_rest():
    out = [f"{i.source}:{i.line} imports {i.target}" for i in IMPORTS
           if _part(i.source) == "continuation" and _part(i.target) != "continuation"]
    assert not out, "\n".join(out)


def _cycle(graph) -> list:
    """One import circle of ``graph`` (module -> set of modules), or []."""
    state, stack = {}, []

    def visit(m):
        state[m] = 1
        stack.append(m)
        for n in sorted(graph.get(m, ())):
            if state.get(n) == 1:
                return stack[stack.index(n):] + [n]
            if n not in state:
                found = visit(n)
                if found:
                    return found
        state[m] = 2
        stack.pop()
        return []
    for m in sorted(graph):
        if m not in state:
            found = visit(m)
            if found:
                return found
    return []


def test_no_import_circle():
    graph = {}
    for i in IMPORTS:
        if not _delegates_plot(i):
            graph.setdefault(i.source, set()).add(i.target)
    circle = _cycle(graph)
    assert not circle, " -> ".join(circle)


def test_cycle_finder_finds_a_circle():
    """The check above can fail: a planted circle is found."""
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) == []


def test_only_cli_and_report_set_the_matplotlib_backend():
    allowed = {"cli", "reporting"}
    calls = []
    for name, path in _modules().items():
        for node in ast.walk(ast.parse(path.read_text())):
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                    and node.func.attr == "use" and isinstance(node.func.value, ast.Name)
                    and node.func.value.id == "matplotlib" and _part(name) not in allowed):
                calls.append(f"{name}:{node.lineno}")
    assert not calls, "matplotlib.use outside the CLI and the report: " + ", ".join(calls)


def test_architecture_doc_names_the_layers():
    """docs/architecture.md's layer table lists every part in the layer LAYERS gives it."""
    text = (ROOT / "docs" / "architecture.md").read_text()
    rows = re.findall(r"^\|\s*(\d)\s*\|[^|]*\|([^|]*)\|", text, flags=re.M)
    assert rows, "docs/architecture.md has no layer table"
    documented = {}
    for layer, parts in rows:
        for part in re.findall(r"`([\w_]+)(?:/|\.py)?`", parts):
            documented[part] = int(layer)
    assert documented == LAYERS, (sorted(set(documented.items()) ^ set(LAYERS.items())))


@pytest.mark.parametrize("source,target,function,expected", [
    ("lco_continuation.hb.tracing", "lco_continuation.plotting.branches", "plot", False),
    ("lco_continuation.hb.tracing", "lco_continuation.stages.branches", "plot", True),
    ("lco_continuation.rfa.fit", "lco_continuation.cases.analysis", "fit_rfa", True),
    ("lco_continuation.plotting.simulate", "lco_continuation.simulate.maps", "", False),
])
def test_layer_rule_on_examples(source, target, function, expected):
    """The rule flags what it should: numerics reaching the stages or the case schema
    (even inside a function), not a plot method's delegation or plotting reading numerics."""
    imp = Import(source, target, function, 1)
    assert (LAYERS[_part(target)] > LAYERS[_part(source)] and not _delegates_plot(imp)) is expected
