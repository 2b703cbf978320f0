"""Run every example of README.md and docs/*.md, as a user who followed the README would.

Python blocks (```python) of one document run in order in one namespace; command blocks
(```bash) run each line that starts with ``ksynth `` through the shell. Everything runs in a
scratch folder, with the interpreter and the ``ksynth`` command of the environment this
script runs in, so CI calls it from the venv made by the README's first command alone
(base install plus the extras that command names). Exit 1 and the failing block on error.

Usage: ``python .ci/check_examples.py [--readme-command N]``; ``--readme-command N`` prints
the N-th (1-based) command of the README's ```bash blocks instead, for .ci/run to execute.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
import time
import traceback
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FENCE = re.compile(r"^```(\w*)\s*\n(.*?)^```", re.S | re.M)


def blocks(doc: Path) -> list[tuple[str, str]]:
    """The fenced blocks of a markdown file as ``(language, text)``."""
    return [(m.group(1), m.group(2)) for m in FENCE.finditer(doc.read_text())]


def readme_commands() -> list[str]:
    """The README's set-up commands: the lines of its ```bash blocks that make a venv."""
    out = []
    for lang, text in blocks(ROOT / "README.md"):
        if lang == "bash":
            out += [ln for ln in text.splitlines() if ln.startswith("python3 -m venv ")]
    return out


def run_doc(doc: Path, scratch: Path) -> list[str]:
    """Run one document's examples; the list of failures."""
    failures = []
    ns: dict[str, object] = {"__name__": "__example__"}
    bindir = Path(sys.executable).parent
    env = dict(os.environ, PATH=f"{bindir}{os.pathsep}{os.environ.get('PATH', '')}")
    for n, (lang, text) in enumerate(blocks(doc), 1):
        t0 = time.perf_counter()
        if lang == "python":
            try:
                exec(compile(text, f"{doc.name}[block {n}]", "exec"), ns)
            except Exception:
                failures.append(f"{doc.name} block {n}:\n{traceback.format_exc()}")
                continue
            print(f"  {doc.name} block {n} (python): ok in {time.perf_counter() - t0:.1f} s")
        elif lang == "bash":
            for line in text.splitlines():
                cmd = line.split(" #")[0].strip()
                if not cmd.startswith("ksynth "):
                    continue
                r = subprocess.run(cmd, shell=True, cwd=scratch, env=env, capture_output=True)
                if r.returncode != 0:
                    failures.append(f"{doc.name}: `{cmd}` exited {r.returncode}:\n"
                                    f"{r.stderr.decode(errors='replace')[-2000:]}")  # fmt: skip
                else:
                    print(f"  {doc.name}: `{cmd}` ok")
    return failures


def main() -> int:
    if len(sys.argv) == 3 and sys.argv[1] == "--readme-command":
        print(readme_commands()[int(sys.argv[2]) - 1])
        return 0
    import matplotlib

    matplotlib.use("Agg")
    docs = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    failures: list[str] = []
    with tempfile.TemporaryDirectory() as tmp:
        os.chdir(tmp)
        for doc in docs:
            print(f"== {doc.relative_to(ROOT)}")
            failures += run_doc(doc, Path(tmp))
    for f in failures:
        print(f"FAILED {f}", file=sys.stderr)
    print(f"examples: {len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
