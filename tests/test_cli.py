"""The ksynth command line."""

import json
import subprocess
import sys

import pytest

from ksynth import __version__
from ksynth.cli import main


def test_version(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0
    assert __version__ in capsys.readouterr().out


def test_systems_lists_every_builtin(capsys):
    assert main(["systems"]) == 0
    out = capsys.readouterr().out
    for key in ["dubins", "reeds-shepp", "differential-drive", "omnidirectional", "airplane"]:
        assert key in out
    assert "rotation about body point (0, 1)" in out  # Dubins L centre


def test_systems_json_round_trips(capsys):
    from ksynth import System, systems

    assert main(["systems", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert System.from_dict(data["reeds-shepp"]) == systems.reeds_shepp()


def test_demo_writes_png(tmp_path):
    out = tmp_path / "demo.png"
    r = subprocess.run(
        [sys.executable, "-m", "ksynth", "demo", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
