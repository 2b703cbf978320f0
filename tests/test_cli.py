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


def test_path_prints_word_segments_length(capsys):
    # references §4.6: start (-2, 3, -2) to the origin is LSL, length 3.9230764276
    assert main(["path", "dubins", "--start", "-2", "3", "-2.0", "--goal", "0", "0", "0"]) == 0
    out = capsys.readouterr().out
    assert "word:     LSL" in out
    assert "length:   3.923076428" in out


def test_path_json_round_trips_and_certifies(tmp_path, capsys):
    from ksynth import Path

    assert (
        main(["path", "reeds-shepp", "--start", "1", "1", "0", "--goal", "0", "0", "0", "--json"])
        == 0
    )
    text = capsys.readouterr().out
    p = Path.from_json(text)
    assert abs(p.length - 2.1805311155) < 1e-9  # references §4.6
    f = tmp_path / "p.json"
    f.write_text(text)
    assert main(["certify", str(f)]) == 0
    assert "certified" in capsys.readouterr().out
    # a longer path to the same goal (a turn forth and back added) is rejected: exit code 1
    from ksynth import Path as KPath

    worse = KPath(p.system, p.start, [("L+", 0.5), ("L-", 0.5), *p.segments])
    f.write_text(worse.to_json())
    assert main(["certify", str(f), "--json"]) == 1
    assert json.loads(capsys.readouterr().out)["ok"] is False


def test_synthesis_and_classify(tmp_path, capsys):
    png, data = tmp_path / "m.png", tmp_path / "m.nc"
    args = [
        "synthesis",
        "dubins",
        "--theta",
        "0",
        "--resolution",
        "61",
        "--out",
        str(png),
        "--data",
        str(data),
    ]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "LSL=RSR" in out and "jump" in out
    assert png.read_bytes()[:4] == b"\x89PNG"
    from ksynth.synthesis.io import read

    m = read(data)
    assert m.length.shape == (61, 61)
    assert main(["classify", "dubins", "0.5", "0.4", "0"]) == 0
    assert "inside the region of LSL = RSR" in capsys.readouterr().out
    assert main(["classify", "dubins", "3", "-2.0738", "0", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["where"] == "curve" and r["kind"] == "cut"


def test_bad_system_is_a_clear_error(capsys):
    assert main(["path", "tricycle", "--start", "0", "0", "0", "--goal", "1", "0", "0"]) == 2
    assert "SYSTEM must be one of" in capsys.readouterr().err


def test_path_of_a_system_file(tmp_path, capsys):
    f = tmp_path / "car.toml"
    f.write_text(
        'name = "one-sided car"\n'
        '[[controls]]\nname = "L"\ncenter = [0.0, 0.7]\nomega = 1.4285714285714286\n'
        '[[controls]]\nname = "S"\nvelocity = [1.0, 0.0]\n'
        '[[controls]]\nname = "R"\ncenter = [0.0, -1.5]\nomega = -0.6666666666666666\n'
    )
    assert (
        main(
            [
                "path",
                "--system",
                str(f),
                "--start",
                "2",
                "1",
                "0.5",
                "--goal",
                "0",
                "0",
                "0",
                "--json",
            ]
        )
        == 0
    )
    from ksynth import Path

    p = Path.from_json(capsys.readouterr().out)
    assert p.system.name == "one-sided car" and p.certificate(tol=1e-8).ok
    end = p.end()
    assert abs(end[0]) < 1e-9 and abs(end[1]) < 1e-9
    assert main(["path", "--start", "0", "0", "0", "--goal", "1", "0", "0"]) == 2


# --- bad input: every case is ``ksynth: error: ...`` with exit status 2, never a traceback ---

_SYSTEM = {"controls": [{"name": "L", "twist": [1, 0, 1]}, {"name": "S", "twist": [1, 0, 0]}]}


def _bad_files(tmp_path):
    """(label, path) of files a user may hand the command line by mistake."""
    good = json.dumps(_SYSTEM)
    files = {
        "truncated.json": good[: len(good) // 2],
        "empty.json": "",
        "blank.json": "  \n",
        "malformed.toml": "controls = [",
        "list.json": "[1, 2, 3]",
        "controls-not-list.json": '{"controls": 5}',
        "controls-string.json": '{"controls": "LSR"}',
        "twist-string.json": '{"controls": [{"name": "L", "twist": "abc"}]}',
        "twist-nested.json": '{"controls": [{"name": "L", "twist": [[1, 0, 1]]}]}',
        "no-name.json": '{"controls": [{"twist": [1, 0, 1]}]}',
        "bad-dim.json": '{"dim": "x", "controls": [{"name": "L", "twist": [1, 0, 1]}]}',
        "nan.json": '{"controls": [{"name": "L", "twist": [NaN, 0, 1]}]}',
        "no-keys.json": '{"controls": [{"name": "L"}]}',
    }
    out = []
    for name, text in files.items():
        p = tmp_path / name
        p.write_text(text)
        out.append((name, p))
    b = tmp_path / "binary.json"
    b.write_bytes(bytes(range(256)) * 4)
    out.append(("binary.json", b))
    out.append(("missing.json", tmp_path / "missing.json"))
    d = tmp_path / "folder.json"
    d.mkdir()
    out.append(("folder.json", d))
    return out


def _run(argv, capsys):
    rc = main([str(a) for a in argv])
    err = capsys.readouterr().err
    return rc, err


def test_bad_system_files_are_clear_errors(tmp_path, capsys):
    for label, path in _bad_files(tmp_path):
        rc, err = _run(["path", "--system", path, "--start", 0, 0, 0, "--goal", 1, 0, 0], capsys)
        assert rc == 2, label
        assert err.startswith("ksynth: error: "), (label, err)
        assert "Traceback" not in err, label


def test_bad_path_files_are_clear_errors(tmp_path, capsys):
    good_path = {
        "system": _SYSTEM,
        "start": [0, 0, 0],
        "segments": [{"control": "L", "duration": 1}],
    }
    cases = {
        "missing-duration.json": {**good_path, "segments": [{"control": "L"}]},
        "segment-list.json": {**good_path, "segments": [["L", 1]]},
        "segments-number.json": {**good_path, "segments": 3},
        "no-start.json": {k: v for k, v in good_path.items() if k != "start"},
        "bad-start.json": {**good_path, "start": [0, 0]},
        "unknown-control.json": {**good_path, "segments": [{"control": "Q", "duration": 1}]},
        "negative.json": {**good_path, "segments": [{"control": "L", "duration": -1}]},
        "duration-list.json": {**good_path, "segments": [{"control": "L", "duration": [1, 2]}]},
        "meta-number.json": {**good_path, "meta": 3},
    }
    paths = [(k, tmp_path / k) for k in cases]
    for (_, p), v in zip(paths, cases.values(), strict=True):
        p.write_text(json.dumps(v))
    other = tmp_path / "other"
    other.mkdir()
    for label, path in [*paths, *_bad_files(other)]:
        rc, err = _run(["certify", path], capsys)
        assert rc == 2, label
        assert err.startswith("ksynth: error: "), (label, err)


def test_outputs_are_checked_before_the_work(tmp_path, capsys):
    missing = tmp_path / "no" / "such" / "folder"
    for argv in (
        ["synthesis", "dubins", "--resolution", 11, "--out", missing / "m.png"],
        ["synthesis", "dubins", "--resolution", 11, "--data", missing / "m.zarr"],
        ["synthesis", "dubins", "--resolution", 11, "--out", tmp_path],  # a folder
        ["path", "dubins", "--start", 0, 0, 0, "--goal", 1, 1, 0, "--plot", missing / "p.png"],
        ["demo", "--out", missing / "d.png"],
    ):
        rc, err = _run(argv, capsys)
        assert rc == 2, argv
        assert err.startswith("ksynth: error: --"), (argv, err)
        assert not missing.exists()


def test_no_command_is_an_error(capsys):
    assert main([]) == 2
    assert "usage: ksynth" in capsys.readouterr().err


@pytest.mark.parametrize(
    "command", ["systems", "path", "certify", "synthesis", "classify", "demo", "warmup", "view"]
)
def test_every_subcommand_help(command, capsys):
    with pytest.raises(SystemExit) as e:
        main([command, "--help"])
    assert e.value.code == 0
    out = capsys.readouterr().out
    assert f"usage: ksynth {command}" in out
    assert f"examples:\n  ksynth {command}" in out or "examples:\n  ksynth path" in out


def test_classify_takes_a_negative_coordinate(capsys):
    # the start (3, -2, 0) of the README lies in a region or on a curve: either way it prints
    assert main(["classify", "dubins", "3", "-2", "0"]) == 0
    assert "length" in capsys.readouterr().out


def test_warmup_runs_every_step(capsys):
    assert main(["warmup"]) == 0
    out = capsys.readouterr().out
    assert "generic search" in out and "spatial search" in out and "ready in" in out
