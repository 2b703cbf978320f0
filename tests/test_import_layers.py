"""Imports run one way: geometry → models → solvers → certificate → synthesis → faces.

Every ``import`` in ``src/ksynth`` (module level and inside functions) is read with ``ast``.
An import from a lower layer into a higher one fails the test unless it is one of the
documented conveniences below, and those must be lazy (inside a function). The imports at
module level must form no cycle. Within a layered subpackage (``SUBLAYERS``) a module
imports only the modules listed before it, and so does each piece of a module split
along its seams (``SPLITS``). The checks are pure functions of the import
list, and ``test_the_checks_fail_on_violations`` feeds them one violation of each kind.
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
    ("ksynth.synthesis.synthesis_map", "ksynth.synthesis.plotting"),
    ("ksynth.synthesis.synthesis_map", "ksynth.view"),
    ("ksynth.synthesis.spatial", "ksynth.synthesis.plotting"),
}

#: The pieces of ``solve`` (see ``SPLITS``).
SOLVE = {
    "solve_detect",
    "solve_options",
    "solve_finish",
    "solve_analytic",
    "solve_norm",
    "solve_structural",
    "solve_compile",
    "solve_search",
}
#: The pieces of ``spatial_search`` (see ``SPLITS``).
SPATIAL = {
    "spatial_system",
    "spatial_words",
    "spatial_front",
    "spatial_exact",
    "spatial_relaxed",
    "spatial_search",
}
BOTTOM = {"geometry", "errors", "_validate", "tolerances", "_compile_notice", "_numba_cache"}
LAYERS = [
    ("geometry", BOTTOM),
    ("kernels", {"_kernels"}),
    ("models", {"controls", "systems", "path", "path_words", "path_poses"}),
    (
        "solvers",
        {"dubins", "reeds_shepp", "_closed_form", "solve"} | SOLVE | SPATIAL | {"spatial_planar"},
    ),
    ("certificate", {"pmp"}),
    ("synthesis", {"synthesis"}),
    (
        "faces",
        {"plot", "view", "view_data", "view_figure", "view_page", "view_path3d"}
        | {"cli", "cli_common", "cli_paths", "cli_synthesis", "cli_view"}
        | {"demo", "style", "__main__"},
    ),
]

#: Subpackages whose modules are layered in turn: each imports (at module level or lazily)
#: only the modules before it in its list; the package's ``__init__`` re-exports them.
SUBLAYERS = {
    "ksynth.pmp": ["twists", "model", "family", "certificate", "gradients", "batch"],
}

#: Modules split along their seams: the pieces (and modules beside them that use the pieces,
#: as ``walk``) each import (at module level or lazily) only those before them; the last,
#: the module that was split, re-exports the pieces' names.
SPLITS = {
    "ksynth.synthesis.nearby": [
        "ksynth.synthesis.poses",
        "ksynth.synthesis.newton",
        "ksynth.synthesis.boundary",
        "ksynth.synthesis.walk_closed_form",
        "ksynth.synthesis.walk",
        "ksynth.synthesis.nearby",
    ],
    "ksynth.synthesis.curves": [
        "ksynth.synthesis.switching_curve",
        "ksynth.synthesis.crossings",
        "ksynth.synthesis.degenerate",
        "ksynth.synthesis.cut_tracing",
        "ksynth.synthesis.chains",
        "ksynth.synthesis.curves",
    ],
    "ksynth.synthesis.map": [
        "ksynth.synthesis.synthesis_map",
        "ksynth.synthesis.grid",
        "ksynth.synthesis.map",
    ],
    "ksynth.view": [
        "ksynth.view_data",
        "ksynth.view_figure",
        "ksynth.view_page",
        "ksynth.view_path3d",
        "ksynth.view",
    ],
    "ksynth.synthesis.continuation": [
        "ksynth.synthesis.solved",
        "ksynth.synthesis.polisher",
        "ksynth.synthesis.tie_completion",
        "ksynth.synthesis.chattering",
        "ksynth.synthesis.continuation_oracle",
        "ksynth.synthesis.continuation",
    ],
    "ksynth.solve": [
        "ksynth.solve_detect",
        "ksynth.solve_options",
        "ksynth.solve_finish",
        "ksynth.solve_analytic",
        "ksynth.solve_norm",
        "ksynth.solve_structural",
        "ksynth.solve_compile",
        "ksynth.solve_search",
        "ksynth.solve",
    ],
    "ksynth.spatial_search": [
        "ksynth.spatial_system",
        "ksynth.spatial_words",
        "ksynth.spatial_front",
        "ksynth.spatial_exact",
        "ksynth.spatial_relaxed",
        "ksynth.spatial_search",
    ],
    "ksynth.path": [
        "ksynth.path_words",
        "ksynth.path_poses",
        "ksynth.path",
    ],
    "ksynth.synthesis.atlas": [
        "ksynth.synthesis.atlas_plan",
        "ksynth.synthesis.atlas_dask",
        "ksynth.synthesis.atlas",
    ],
    "ksynth.cli": [
        "ksynth.cli_common",
        "ksynth.cli_paths",
        "ksynth.cli_synthesis",
        "ksynth.cli_view",
        "ksynth.cli",
    ],
}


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


def _upward(imports: list[tuple[str, str, bool]]) -> tuple[list, list]:
    """Imports that run up a layer: those not allowed, and allowed ones made at module level."""
    up: dict[tuple[str, str], bool] = {}
    for a, b, at_top in imports:
        la, lb = _layer(a), _layer(b)
        if la is not None and lb is not None and lb > la:
            up[(a, b)] = up.get((a, b), False) or at_top
    return sorted(set(up) - ALLOWED_UP), sorted(e for e, top in up.items() if top)


def _cycle(imports: list[tuple[str, str, bool]]) -> list[str] | None:
    """A cycle of module-level imports, as a list of modules, or None."""
    graph: dict[str, set[str]] = {}
    for a, b, at_top in imports:
        if at_top and a != b and not a.startswith(b + "."):  # a package importing its parent
            graph.setdefault(a, set()).add(b)
    seen: dict[str, int] = {}  # 1 on the stack, 2 done

    def visit(n: str, stack: list[str]) -> list[str] | None:
        seen[n] = 1
        for m in sorted(graph.get(n, ())):
            if seen.get(m) == 1:
                return [*stack, n, m]
            if m not in seen:
                found = visit(m, [*stack, n])
                if found:
                    return found
        seen[n] = 2
        return None

    for n in sorted(graph):
        if n not in seen:
            found = visit(n, [])
            if found:
                return found
    return None


def _out_of_order(imports: list[tuple[str, str, bool]]) -> list[tuple[str, str]]:
    """Imports within a layered subpackage from a module to one at or after it in its list."""
    bad = []
    for a, b, _ in imports:
        for pkg, order in SUBLAYERS.items():
            pa, pb = a.split("."), b.split(".")
            depth = len(pkg.split("."))
            if not (a.startswith(pkg + ".") and b.startswith(pkg + ".")):
                continue
            ma, mb = pa[depth], pb[depth]
            assert ma in order and mb in order, f"add {pkg}.{ma} / {pkg}.{mb} to SUBLAYERS"
            if ma != mb and order.index(mb) > order.index(ma):
                bad.append((a, b))
    return sorted(set(bad))


def _out_of_split_order(imports: list[tuple[str, str, bool]]) -> list[tuple[str, str]]:
    """Imports between the pieces of a split module from one piece to one at or after it."""
    bad = []
    for a, b, _ in imports:
        for order in SPLITS.values():
            if a in order and b in order and order.index(b) > order.index(a):
                bad.append((a, b))
    return sorted(set(bad))


def test_imports_run_one_way():
    not_allowed, at_top = _upward(_imports())
    assert not not_allowed, not_allowed
    assert not at_top, at_top  # the allowed ones are lazy


def test_module_level_imports_have_no_cycle():
    cycle = _cycle(_imports())
    assert cycle is None, "import cycle: " + " -> ".join(cycle or [])


def test_layered_subpackages_import_in_order():
    bad = _out_of_order(_imports())
    assert not bad, bad


def test_split_modules_import_in_order():
    bad = _out_of_split_order(_imports())
    assert not bad, bad


def test_every_piece_of_a_split_module_exists():
    for old, pieces in SPLITS.items():
        assert pieces[-1] == old, old
        for mod in pieces:
            assert Path(ROOT.parent, *mod.split(".")).with_suffix(".py").exists(), mod


def test_every_module_of_a_layered_subpackage_is_listed():
    for pkg, order in SUBLAYERS.items():
        folder = ROOT.parent.joinpath(*pkg.split("."))
        names = {p.stem for p in folder.glob("*.py") if p.name != "__init__.py"}
        assert names == set(order), (pkg, names ^ set(order))


def test_the_checks_fail_on_violations():
    """One violation of each kind is caught, so a passing run means something."""
    real = _imports()
    assert real  # the walker found the imports
    not_allowed, _ = _upward([*real, ("ksynth.path", "ksynth.solve", False)])
    assert not_allowed == [("ksynth.path", "ksynth.solve")]
    _, at_top = _upward([*real, ("ksynth.path", "ksynth.pmp", True)])
    assert at_top == [("ksynth.path", "ksynth.pmp")]  # allowed only lazily
    loop = [("ksynth.pmp.model", "ksynth.pmp.twists", True)]
    loop.append(("ksynth.pmp.twists", "ksynth.pmp.model", True))
    assert _cycle([*real, *loop]) is not None
    assert _out_of_order([*real, ("ksynth.pmp.twists", "ksynth.pmp.batch", False)]) == [
        ("ksynth.pmp.twists", "ksynth.pmp.batch")
    ]
    late = ("ksynth.synthesis.poses", "ksynth.synthesis.nearby", False)
    assert _out_of_split_order([*real, late]) == [late[:2]]
    try:
        _layer("ksynth.nowhere")
    except AssertionError:
        pass
    else:
        raise AssertionError("a module with no layer must fail")
