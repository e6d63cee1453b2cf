"""Imports follow the flow of the toolkit: common -> derivations -> verify.sim -> tuning -> codegen -> checks.

Every import statement in the four packages (module top or inside a function) is read with `ast`
and must point at the importer's own layer or one before it. The checks (SIL/PIL, the paper
reproduction, benchmarks, physics, campaigns) may use each other; nothing earlier may use them.
"""
import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("common", "derivations", "verify", "tuning", "codegen", "asmc")

# (prefix, rank): the longest matching prefix decides a module's layer.
LAYERS = (
    ("common", 0),  # plumbing: errors, CLI wrapper, files, validation; imports no project package
    ("derivations", 1),
    ("verify", 2),  # the package itself only documents its sub-packages
    ("verify.sim", 2),
    ("tuning", 3),
    ("codegen", 4),
    ("verify.c", 5),
    ("verify.paper", 5),
    ("verify.bench", 5),
    ("verify.physics", 5),
    ("verify.campaign", 5),
    ("asmc", 6),
    # the tuner's command line: its --physics stage runs on the physics plant of the checks layer
    # (verify.physics.tuning_stage); nothing in the tuning layer imports it
    ("tuning.optimize", 6),  # the user-facing command line and the docs generated from the schemas
)


def layer_of(module):
    """Rank of a project module, or None for a module outside the project (stdlib, numpy...)."""
    best = None
    for prefix, rank in LAYERS:
        if module == prefix or module.startswith(prefix + "."):
            if best is None or len(prefix) > len(best[0]):
                best = (prefix, rank)
    return None if best is None else best[1]


def module_name(path):
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def imported_modules(source, module, is_package=False):
    """Absolute names of everything ``source`` (the text of ``module``) imports, with line numbers."""
    package = module if is_package else module.rpartition(".")[0]
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module
            # `from verify.c import sil` imports verify.c.sil: check the sub-module too.
            yield node.lineno, target
            for alias in node.names:
                yield node.lineno, f"{target}.{alias.name}"


def backward_imports(source, module, is_package=False):
    """``(line, imported)`` pairs of ``module`` that point at a later layer."""
    own = layer_of(module)
    found = []
    for line, target in imported_modules(source, module, is_package):
        rank = layer_of(target)
        if rank is not None and own is not None and rank > own:
            found.append((line, target))
    return found


def project_files():
    for pkg in PACKAGES:
        yield from sorted((ROOT / pkg).rglob("*.py"))


def test_every_import_follows_the_layer_order():
    problems = []
    for path in project_files():
        module = module_name(path)
        source = path.read_text(encoding="utf-8")
        for line, target in backward_imports(source, module, path.name == "__init__.py"):
            problems.append(f"{path.relative_to(ROOT)}:{line}: {module} (layer {layer_of(module)}) imports "
                            f"{target} (layer {layer_of(target)})")
    assert not problems, "imports against the flow derivations -> verify.sim -> tuning -> codegen -> checks:\n" + \
        "\n".join(problems)


@pytest.mark.parametrize("module, source, bad", [
    ("derivations.report", "from verify.sim.simulate import simulate\n", True),
    ("verify.sim.simulate", "def f():\n    from tuning import objective\n", True),
    ("tuning.objective", "from codegen.generate import generate\n", True),
    ("codegen.generate", "from verify.c import sil\n", True),
    ("tuning.objective", "from verify import c\n", True),
    ("verify.sim.plant", "from ..c import sil\n", True),
    ("verify.c.sil", "from verify.sim.simulate import simulate\nimport codegen.cbuild\n", False),
    ("tuning.optimize", "from .objective import build_objective\nimport numpy\n", False),
    ("verify.bench.m4", "from verify.c import pil\n", False),
])
def test_the_checker_finds_a_backward_import(module, source, bad):
    assert bool(backward_imports(source, module)) is bad


def test_every_project_module_has_a_layer():
    unlayered = [module_name(p) for p in project_files() if layer_of(module_name(p)) is None]
    assert not unlayered


def import_graph():
    """``module -> set of project modules it imports`` (any import statement, module top or function),
    between the project's own files; ``from pkg import name`` counts as importing ``pkg.name`` when that
    is a module and ``pkg`` otherwise."""
    files = {module_name(p): p for p in project_files()}
    graph = {}
    for module, path in files.items():
        targets = set()
        for _, target in imported_modules(path.read_text(encoding="utf-8"), module, path.name == "__init__.py"):
            while target and target not in files:
                target = target.rpartition(".")[0]
            if target and target != module and not module.startswith(target + "."):
                targets.add(target)
        graph[module] = targets
    return graph


def import_circles(graph):
    """Every strongly connected set of more than one module (Tarjan), each sorted."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on.discard(w)
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                out.append(sorted(group))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_import_circle():
    """No set of modules imports itself round (a package's __init__ re-exporting its own modules aside)."""
    graph = import_graph()
    circles = [c for c in import_circles(graph) if not all(m.count(".") == 0 for m in c)]
    assert not circles, "import circles: " + "; ".join(" <-> ".join(c) for c in circles)


def test_the_circle_check_finds_a_circle():
    assert import_circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
