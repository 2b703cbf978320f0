"""Every "references §N.M" of the project resolves to a section of docs/references.md.

Docstrings, comments and pages cite the project's mathematical reference as
"references §N" or "references §N.M" (with lists such as "§0.1, §5.1", ranges such as
"§2.4–2.8" and items such as "§7 item 25"). These tests parse the headings of
``docs/references.md`` and check that each cited section, and each cited item, exists; and
that nothing points at the private notes outside the repository.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
REFERENCES = ROOT / "docs" / "references.md"
SCANNED = ("src", "docs", "README.md", "tests", "benchmarks")
TEXT_SUFFIXES = {".py", ".md", ".rst", ".txt", ".toml", ".cfg", ".ini", ".json", ".yaml", ".yml"}
SKIP_DIRS = {"__pycache__", ".pytest_cache", ".ruff_cache", ".mypy_cache"}

SEC = r"\d+(?:\.\d+)?"
# "references §2.4–2.8, §3.2 / §5.3 and §6.4", "references §0.2 item 4,\n§3.1", ...
CITATION = re.compile(
    rf"references\s+§({SEC}(?:\s*[–-]\s*§?{SEC}"
    rf"|\s*(?:,|/|\band\b)\s*§{SEC}"
    rf"|\s+items?\s+\d+(?:\s*[–-]\s*\d+)?)*)",
    re.IGNORECASE,
)
PART = re.compile(rf"§?({SEC})(?:\s*[–-]\s*§?({SEC}))?(?:\s+items?\s+(\d+)(?:\s*[–-]\s*(\d+))?)?")
HEADING = re.compile(rf"^#{{1,6}}\s+§?({SEC})(?=[.\s])", re.MULTILINE)
ITEM = re.compile(r"^\s*(?:(\d+)\.\s|\|\s*(\d+)\s*\|)", re.MULTILINE)


def _sections() -> dict[str, str]:
    """Section number -> its text up to the next heading of any level."""
    text = REFERENCES.read_text(encoding="utf-8")
    marks = list(re.finditer(r"^#{1,6}\s.*$", text, re.MULTILINE))
    out: dict[str, str] = {}
    for i, m in enumerate(marks):
        h = HEADING.match(m.group(0))
        if h:
            end = marks[i + 1].start() if i + 1 < len(marks) else len(text)
            out[h.group(1)] = text[m.end() : end]
    return out


def _files() -> list[Path]:
    out = []
    for name in SCANNED:
        base = ROOT / name
        if base.is_file():
            out.append(base)
            continue
        for p in sorted(base.rglob("*")):
            if p.is_file() and p.suffix in TEXT_SUFFIXES:
                if not SKIP_DIRS.intersection(p.relative_to(ROOT).parts):
                    out.append(p)
    return out


def _expand(first: str, last: str | None) -> list[str]:
    """``2.4–2.8`` -> 2.4 ... 2.8 (a range within one chapter); else both ends."""
    if last is None:
        return [first]
    a, b = first.split("."), last.split(".")
    if len(a) == len(b) == 2 and a[0] == b[0] and int(a[1]) <= int(b[1]):
        return [f"{a[0]}.{m}" for m in range(int(a[1]), int(b[1]) + 1)]
    return [first, last]


def _citations() -> list[tuple[str, str, int | None]]:
    """``(where, section, item)`` for every cited section (and item) in the scanned files."""
    out = []
    for path in _files():
        text = path.read_text(encoding="utf-8", errors="replace")
        rel = path.relative_to(ROOT)
        for m in CITATION.finditer(text):
            where = f"{rel}:{text.count(chr(10), 0, m.start()) + 1}"
            for part in PART.finditer(m.group(1)):
                secs = _expand(part.group(1), part.group(2))
                items = []
                if part.group(3):
                    lo = int(part.group(3))
                    hi = int(part.group(4)) if part.group(4) else lo
                    items = list(range(lo, hi + 1))
                for s in secs:
                    out.append((where, s, None))
                    out.extend((where, s, i) for i in items)
    return out


def test_references_has_numbered_sections():
    secs = _sections()
    for s in ("0.1", "0.2", "2", "2.9", "4.6", "5.5", "7"):
        assert s in secs, s


def test_citations_are_found():
    cites = {s for _, s, _ in _citations()}
    # the parser sees the citation forms used in the code (a guard against a broken regex)
    assert {"0.1", "2.3", "2.8", "4.6", "7"} <= cites


def test_every_cited_section_and_item_exists():
    secs = _sections()
    missing = []
    for where, s, item in _citations():
        if s not in secs:
            missing.append(f"{where}: §{s}")
        elif item is not None:
            numbers = {int(a or b) for a, b in ITEM.findall(secs[s])}
            if item not in numbers:
                missing.append(f"{where}: §{s} item {item}")
    assert not missing, "citations without a section in docs/references.md:\n" + "\n".join(
        sorted(set(missing))
    )


PRIVATE = ("../" + "shared", "shared/" + "references")


@pytest.mark.parametrize("needle", PRIVATE)
def test_nothing_points_at_private_notes(needle):
    hits = [
        str(p.relative_to(ROOT))
        for p in _files()
        if needle in p.read_text(encoding="utf-8", errors="replace")
    ]
    assert not hits, f"{needle!r} in {hits}"
