"""The docs site's sources hang together (no Sphinx build here: CI builds the site).

Every guide page (docs/*.md) and every other page is reachable from a toctree, every API
page documents a module that imports, every gallery script compiles and opens with a
titled docstring, and the quickstart shows the README's two commands as written.
"""

from __future__ import annotations

import ast
import importlib
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
EXAMPLES = ROOT / "examples"
sys.path.insert(0, str(ROOT / ".ci"))


#: Written by the build (sphinx-gallery, Sphinx), ignored by git.
GENERATED = ("_build", "auto_examples")


def _sources() -> list[Path]:
    """The rst pages of docs/ that the repository holds (not the build's outputs)."""
    return [
        p
        for p in DOCS.rglob("*.rst")
        if not set(GENERATED) & set(p.relative_to(DOCS).parts)
        and p.name != "sg_execution_times.rst"
    ]


def _toctree_entries(page: Path) -> set[str]:
    """The documents named by the toctree directives of an rst page (relative to docs/)."""
    entries: set[str] = set()
    lines = page.read_text().splitlines()
    for n, line in enumerate(lines):
        if line.strip() != ".. toctree::":
            continue
        for body in lines[n + 1 :]:
            if body and not body.startswith("   "):
                break
            item = body.strip()
            if item and not item.startswith(":"):
                entries.add(item)
    return entries


def _all_entries() -> set[str]:
    return set().union(*(_toctree_entries(p) for p in _sources()))


def test_every_guide_page_is_in_a_toctree():
    entries = _all_entries()
    missing = [p.stem for p in sorted(DOCS.glob("*.md")) if p.stem not in entries]
    assert not missing, f"docs/*.md pages in no toctree: {missing}"


def test_every_rst_page_is_in_a_toctree():
    entries = _all_entries()
    pages = [p.relative_to(DOCS).with_suffix("").as_posix() for p in _sources()]
    pages = [p for p in pages if p != "index"]
    missing = [p for p in pages if p not in entries]
    assert not missing, f"rst pages in no toctree: {missing}"


def test_toctree_entries_exist():
    for entry in _all_entries():
        if entry.startswith("auto_examples/"):
            continue  # written by sphinx-gallery at build time
        assert any((DOCS / f"{entry}{ext}").exists() for ext in (".rst", ".md")), entry


@pytest.mark.parametrize("page", sorted((DOCS / "api").glob("*.rst")), ids=lambda p: p.stem)
def test_api_page_documents_an_importable_module(page):
    names = re.findall(r"^\.\. automodule:: (\S+)", page.read_text(), flags=re.M)
    assert names == [page.stem]
    importlib.import_module(page.stem)


def test_gallery_scripts_compile_and_have_titles():
    scripts = sorted(EXAMPLES.glob("plot_*.py"))
    assert len(scripts) >= 6
    assert (EXAMPLES / "GALLERY_HEADER.rst").exists()
    for script in scripts:
        tree = ast.parse(script.read_text(), filename=str(script))
        doc = ast.get_docstring(tree)
        assert doc, f"{script.name}: no docstring"
        title, underline = doc.splitlines()[:2]
        assert title and set(underline) == {"="} and len(underline) >= len(title), script.name
        compile(script.read_text(), str(script), "exec")


def test_quickstart_shows_the_readme_commands():
    from check_examples import readme_commands

    text = (DOCS / "quickstart.rst").read_text()
    commands = readme_commands()
    assert len(commands) == 2
    for command in commands:
        assert command in text, command
