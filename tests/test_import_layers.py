"""Imports run one way: geometry → models → solvers → certificate → synthesis → faces.

Every ``import`` in ``src/ksynth`` (module level and inside functions) is read with ``ast``.
An import from a lower layer into a higher one fails the test unless it is one of the
documented conveniences below, and those must be lazy (inside a function). The imports at
module level must form no cycle.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1] / "src" / "ksynth"

#: Lower-layer conveniences that reach up, lazily: ``Path.certificate()`` (models → the
#: certificate), ``SynthesisMap.plot()``, ``.to_html()`` and ``SpatialSlice.plot()``
#: (synthesis → faces).
ALLOWED_UP = {
    ("ksynth.path", "ksynth.pmp"),
    ("ksynth.synthesis.map", "ksynth.synthesis.plotting"),
    ("ksynth.synthesis.map", "ksynth.view"),
    ("ksynth.synthesis.spatial", "ksynth.synthesis.plotting"),
}

BOTTOM = {"geometry", "errors", "_validate", "tolerances", "_compile_notice", "_numba_cache"}
LAYERS = [
    ("geometry", BOTTOM),
    ("kernels", {"_kernels"}),
    ("models", {"controls", "systems", "path"}),
    ("solvers", {"dubins", "reeds_shepp", "_closed_form", "spatial_search", "solve"}),
    ("certificate", {"pmp"}),
    ("synthesis", {"synthesis"}),
    ("faces", {"plot", "view", "cli", "demo", "style", "__main__"}),
]


def _layer(mod: str) -> int | None:
    parts = mod.split(".")
    if len(parts) == 1:
        return None  # the package's own namespace (re-exports)
    if parts[1] == "synthesis" and len(parts) > 2 and parts[2] == "plotting":
        return len(LAYERS) - 1
    for k, (_, tops) in enumerate(LAYERS):
        if parts[1] in tops:
            return k
    raise AssertionError(f"module {mod} has no layer: add it to LAYERS")


def _name(p: Path) -> str:
    parts = list(p.relative_to(ROOT.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports() -> list[tuple[str, str, bool]]:
    """``(importer, imported module, at module level)`` for every ksynth import."""
    out = []
    for p in sorted(ROOT.rglob("*.py")):
        mod = _name(p)
        pkg = mod if p.name == "__init__.py" else mod.rsplit(".", 1)[0]
        tree = ast.parse(p.read_text())
        top = {id(n) for n in tree.body}
        for node in ast.walk(tree):
            targets = []
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = pkg.split(".")[: len(pkg.split(".")) - (node.level - 1)]
                    src = ".".join(base + ([node.module] if node.module else []))
                else:
                    src = node.module or ""
                for a in node.names:
                    cand = Path(ROOT.parent, *f"{src}.{a.name}".split("."))
                    is_mod = cand.with_suffix(".py").exists() or (cand / "__init__.py").exists()
                    targets.append(f"{src}.{a.name}" if is_mod else src)
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            for t in targets:
                if t.startswith("ksynth"):
                    out.append((mod, t, id(node) in top))
    return out


def test_imports_run_one_way():
    up = {}
    for a, b, at_top in _imports():
        la, lb = _layer(a), _layer(b)
        if la is not None and lb is not None and lb > la:
            up[(a, b)] = up.get((a, b), False) or at_top
    assert set(up) <= ALLOWED_UP, sorted(set(up) - ALLOWED_UP)
    assert not any(up.values()), [e for e, top in up.items() if top]  # allowed ones are lazy


def test_module_level_imports_have_no_cycle():
    graph: dict[str, set[str]] = {}
    for a, b, at_top in _imports():
        if at_top and a != b and not a.startswith(b + "."):  # a package importing its parent
            graph.setdefault(a, set()).add(b)
    seen: dict[str, int] = {}  # 1 on the stack, 2 done

    def visit(n: str, stack: list[str]) -> None:
        seen[n] = 1
        for m in graph.get(n, ()):
            if seen.get(m) == 1:
                raise AssertionError("import cycle: " + " -> ".join([*stack, n, m]))
            if m not in seen:
                visit(m, [*stack, n])
        seen[n] = 2

    for n in list(graph):
        if n not in seen:
            visit(n, [])
