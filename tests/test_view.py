"""The HTML viewer (ksynth.view, ``ksynth view``): the page, its data, and a real browser.

Oracles: the closed-form Dubins module (``dubins.shortest``/``dubins.distance``, tested on
its own against OMPL and the references) for words, ties and lengths; ``SynthesisMap.path``
for the per-node controls; ``geometry.se2.flow`` for the page's JavaScript flow; an sRGB →
OKLab conversion written here for the palette.

The browser tests drive the Debian ``chromium`` with Playwright; they skip (with the reason)
only when one of the two is missing. Screenshots go to pytest's ``tmp_path``.
"""

from __future__ import annotations

import base64
import json
import math
import re
import shutil

import numpy as np
import pytest

pytest.importorskip("plotly")

import ksynth
from ksynth import dubins, synthesis, systems
from ksynth.cli import main
from ksynth.errors import (
    ControlSetError,
    DomainError,
    FileFormatError,
    KsynthError,
    ShapeError,
)
from ksynth.geometry import se2
from ksynth.view import SAFE_PALETTE, figure, palette, path_slots, to_html

THETAS = (0.0, 1.0)
RES = 41

CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


@pytest.fixture(scope="module")
def maps():
    return [synthesis(systems.dubins(), th, resolution=RES) for th in THETAS]


@pytest.fixture(scope="module")
def page(maps, tmp_path_factory):
    return to_html(maps, tmp_path_factory.mktemp("view") / "view.html")


def _data(html: str) -> dict:
    m = re.search(r'<script type="application/json" id="ksynth-data">(.*?)</script>', html, re.S)
    assert m is not None
    return json.loads(m.group(1))


def _decode(spec: dict) -> np.ndarray:
    raw = base64.b64decode(spec["b64"])
    return np.frombuffer(raw, dtype=np.dtype(spec["dtype"]).newbyteorder("<")).reshape(
        spec["shape"]
    )


# -- the page and its data -----------------------------------------------------------------
def test_page_is_self_contained(page):
    html = page.read_text(encoding="utf-8")
    assert html.startswith("<!DOCTYPE html>")
    tags = re.findall(r"<(?:script|link|img|iframe)\b[^>]*>", html, re.I)
    assert tags, "no script tags at all"
    for tag in tags:
        assert not re.search(r"\b(?:src|href)\s*=", tag, re.I), f"external resource: {tag}"
    assert "Plotly.newPlot" in html
    assert len(html) > 3_000_000  # plotly.js itself is inlined


def test_map_method_writes_the_same_page(maps, tmp_path):
    out = maps[0].to_html(tmp_path / "one.html", title="one slice")
    data = _data(out.read_text(encoding="utf-8"))
    ref = _data(to_html(maps[0], tmp_path / "ref.html", title="one slice").read_text("utf-8"))
    assert data == ref


def test_embedded_data_decode_to_the_map(page, maps):
    data = _data(page.read_text(encoding="utf-8"))
    assert data["system"]["name"] == maps[0].system.name
    assert [c["twist"] for c in data["system"]["controls"]] == [
        list(c.twist) for c in maps[0].system.controls
    ]
    assert len(data["slices"]) == len(maps)
    for s, m in zip(data["slices"], maps, strict=True):
        assert s["theta"] == m.theta
        np.testing.assert_array_equal(s["x"], m.x)
        word = _decode(s["word"])
        length = _decode(s["length"])
        np.testing.assert_array_equal(length, m.length)  # bit for bit
        names = np.array(s["words"])[word]
        np.testing.assert_array_equal(names, np.array(m.words)[m.word])
        ties = _decode(s["tie"])
        assert [frozenset(s["tie_classes"][t]) for t in ties.ravel()] == [
            m.label(j, i) for j in range(len(m.y)) for i in range(len(m.x))
        ]
        # independent oracle: the closed form, node by node
        xx, yy = np.meshgrid(m.x, m.y)
        starts = np.stack([xx, yy, np.full_like(xx, m.theta)], axis=-1)
        np.testing.assert_allclose(length, dubins.distance(starts, (0, 0, 0)), atol=1e-9)
        sp = dubins.shortest(starts.reshape(-1, 3), (0, 0, 0))
        oracle_ties = [frozenset(np.array(sp.word_names)[t]) for t in sp.ties]
        page_ties = [frozenset(s["tie_classes"][t]) for t in ties.ravel()]
        agree = np.mean([a == b for a, b in zip(page_ties, oracle_ties, strict=True)])
        assert agree > 0.995  # nodes exactly on a tie ray may differ by the tie tolerance


def test_embedded_paths_are_the_maps_paths_and_reach_the_goal(page, maps):
    data = _data(page.read_text(encoding="utf-8"))
    twists = np.array([c["twist"] for c in data["system"]["controls"]])
    names = [c["name"] for c in data["system"]["controls"]]
    for s, m in zip(data["slices"], maps, strict=True):
        table = np.array(s["table"])
        code, dur = _decode(s["code"]), _decode(s["dur"])
        for j in range(0, len(m.y), 3):
            for i in range(0, len(m.x), 3):
                row = table[code[j, i]]
                segs = [(names[c], d) for c, d in zip(row, dur[j, i], strict=True) if c >= 0]
                p = m.path(j, i)
                assert [n for n, _ in segs] == [c.name for c, _ in p.segments]
                np.testing.assert_allclose([d for _, d in segs], [d for _, d in p.segments])
                pose = np.array([m.x[i], m.y[j], m.theta])
                for c, d in zip(row, dur[j, i], strict=True):
                    if c >= 0:
                        pose = se2.flow(pose, twists[c], d)
                assert np.hypot(pose[0], pose[1]) < 1e-8
                assert abs(math.remainder(pose[2], 2 * math.pi)) < 1e-8


def test_path_slots_reeds_shepp_gears():
    m = synthesis(systems.reeds_shepp(0.7), 0.6, resolution=21, curves=False)
    idx, dur = path_slots(m)
    assert idx.shape == dur.shape == m.segments.shape
    for j in range(m.y.size):
        for i in range(m.x.size):
            p = m.path(j, i)
            got = [
                (m.system.controls[c].name, d)
                for c, d in zip(idx[j, i], dur[j, i], strict=True)
                if c >= 0
            ]
            assert [n for n, _ in got] == [c.name for c, _ in p.segments]
            np.testing.assert_allclose([d for _, d in got], p.durations)


def _oklab(hex_colour: str) -> np.ndarray:
    """sRGB hex → OKLab (Ottosson 2020), written independently of ksynth.view."""
    rgb = np.array([int(hex_colour[k : k + 2], 16) / 255 for k in (1, 3, 5)])
    lin = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
    m1 = np.array(
        [
            [0.4122214708, 0.5363325363, 0.0514459929],
            [0.2119034982, 0.6806995451, 0.1073969566],
            [0.0883024619, 0.2817188376, 0.6299787005],
        ]
    )
    m2 = np.array(
        [
            [0.2104542553, 0.7936177850, -0.0040720468],
            [1.9779984951, -2.4285922050, 0.4505937099],
            [0.0259040371, 0.7827717662, -0.8086757660],
        ]
    )
    return m2 @ np.cbrt(m1 @ lin)


def test_palette_distinct_for_40_labels_and_never_cycles():
    cols = palette(40)
    assert len(cols) == 40 and len(set(cols)) == 40
    assert all(re.fullmatch(r"#[0-9A-F]{6}", c) for c in cols)
    assert cols[:9] == list(SAFE_PALETTE)
    assert SAFE_PALETTE[0] == "#77AADD" and SAFE_PALETTE[8] == "#DDDDDD"  # Tol's light
    lab = np.array([_oklab(c) for c in cols])
    d = np.linalg.norm(lab[:, None] - lab[None], axis=-1)
    np.fill_diagonal(d, np.inf)
    assert d.min() > 0.02, f"two colours only {d.min():.3f} apart in OKLab"
    assert (lab[:, 0] > 0.6).all(), "region colours must stay light under black curves"
    assert len(set(palette(200))) == 200
    assert palette(0) == []
    for bad in (-1, 2.5, True, "3"):
        with pytest.raises(DomainError):
            palette(bad)  # type: ignore[arg-type]


def test_figure_slider_titles_and_hover(maps):
    fig = figure(maps)
    steps = fig.layout.sliders[0].steps
    assert len(steps) == len(maps)
    for step, m in zip(steps, maps, strict=True):
        assert f"θ = {m.theta:.4g} rad" in step.args[1]["title.text"]
    heat = [t for t in fig.data if t.type == "heatmap"]
    assert len(heat) == len(maps)
    assert sum(bool(t.visible) for t in heat) == 1
    np.testing.assert_allclose(np.asarray(heat[1].customdata)[..., 0], maps[1].length, rtol=1e-6)
    legend = {t.name for t in fig.data if t.legendgroup == "regions"}
    assert {"LSR", "RSL", "LSL=RSR"} <= legend
    kinds = {t.name for t in fig.data if t.legendgroup == "curves" and t.showlegend}
    assert kinds == {"cut curve", "jump curve", "degenerate curve"}
    single = figure(maps[0])
    assert not single.layout.sliders


def test_bad_input_is_a_clear_error(maps, tmp_path):
    out = tmp_path / "v.html"
    cases = [
        (42, out, DomainError, "maps"),
        ("map.zarr", out, DomainError, "maps"),
        ([], out, ShapeError, "maps"),
        ([maps[0], "x"], out, DomainError, "maps[1]"),
        (maps[0], tmp_path / "nope" / "v.html", FileFormatError, "path"),
        (maps[0], tmp_path, FileFormatError, "directory"),
        (maps[0], 3.5, FileFormatError, "path"),
    ]
    rs = synthesis(systems.reeds_shepp(), 0.0, resolution=11, curves=False)
    cases.append(([maps[0], rs], out, ControlSetError, "maps[1]"))
    for arg, path, err, word in cases:
        with pytest.raises(err, match=re.escape(word)) as info:
            to_html(arg, path)
        assert isinstance(info.value, KsynthError) and isinstance(info.value, ValueError)
    assert not out.exists()


# -- the command ---------------------------------------------------------------------------
def test_cli_view_computes_slices(tmp_path, capsys):
    out = tmp_path / "page.html"
    args = ["view", "dubins", "--slices", "3", "--resolution", "21", "--radius", "0.8"]
    assert main([*args, "--out", str(out)]) == 0
    data = _data(out.read_text(encoding="utf-8"))
    thetas = [s["theta"] for s in data["slices"]]
    np.testing.assert_allclose(thetas, [-math.pi / 3, math.pi / 3, math.pi])
    assert data["system"]["controls"][0]["twist"] == [1.0, 0.0, 1.25]
    assert "wrote" in capsys.readouterr().out
    assert main(["view", "dubins", "--theta", "0.5", "--resolution", "11", "--out", str(out)]) == 0
    assert [s["theta"] for s in _data(out.read_text(encoding="utf-8"))["slices"]] == [0.5]


def test_cli_view_errors(tmp_path, capsys):
    bad = str(tmp_path / "missing" / "page.html")
    assert main(["view", "dubins", "--out", bad]) == 2
    assert "--out" in capsys.readouterr().err
    out = str(tmp_path / "page.html")
    assert main(["view", "no-such-system", "--out", out]) == 2
    assert main(["view", "dubins", "--slices", "0", "--out", out]) == 2
    assert main(["view", str(tmp_path / "gone.zarr"), "--out", out]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_cli_view_stored_map(tmp_path, maps):
    pytest.importorskip("zarr")
    pytest.importorskip("xarray")
    store = str(tmp_path / "map.zarr")
    maps[1].to_zarr(store)
    out = tmp_path / "stored.html"
    assert main(["view", store, "--out", str(out)]) == 0
    (s,) = _data(out.read_text(encoding="utf-8"))["slices"]
    assert s["theta"] == maps[1].theta
    np.testing.assert_array_equal(_decode(s["length"]), maps[1].length)
    assert main(["view", store, "--theta", "1", "--out", str(out)]) == 2


def _atlas_of(maps):
    import xarray as xr

    from ksynth.synthesis.io import to_xarray

    # the layout of SynthesisMap.to_xarray() with theta as a coordinate: concatenated along
    # theta it is an atlas (the atlas stores no curves)
    return xr.concat([to_xarray(m, curves=False) for m in maps], "theta")


def test_atlas_gives_one_slice_per_theta(maps, tmp_path):
    pytest.importorskip("xarray")
    out = to_html(_atlas_of(maps), tmp_path / "atlas.html")
    got = _data(out.read_text(encoding="utf-8"))["slices"]
    assert [s["theta"] for s in got] == [m.theta for m in maps]
    for s, m in zip(got, maps, strict=True):
        np.testing.assert_array_equal(_decode(s["length"]), m.length)


def test_cli_view_stored_atlas_shows_every_slice(tmp_path, maps):
    pytest.importorskip("zarr")
    store = str(tmp_path / "atlas.zarr")
    _atlas_of(maps).to_zarr(store, mode="w")
    out = tmp_path / "atlas.html"
    assert main(["view", store, "--out", str(out)]) == 0
    got = _data(out.read_text(encoding="utf-8"))["slices"]
    assert [s["theta"] for s in got] == [m.theta for m in maps]
    np.testing.assert_array_equal(_decode(got[-1]["length"]), maps[-1].length)


def _flown_airplane_path():
    from ksynth import Path

    plane = systems.airplane()
    u = {c.name: c for c in plane.controls}
    return Path(plane, np.eye(4), [(u["U"], 0.4), (u["S"], 1.1), (u["R"], 0.7), (u["D"], 0.3)])


def test_path_figure_follows_the_exact_flow(tmp_path):
    from ksynth.view import path_figure, path_to_html

    path = _flown_airplane_path()
    fig = path_figure(path)
    segs = [t for t in fig.data if str(t.name).startswith("control ")]
    assert [t.name for t in segs] == [f"control {c.name}" for c, _ in path.segments]
    # each segment's line runs from its switching pose to the next (exact flow, se3)
    poses = np.concatenate([path.poses(), path.end()[None]])
    for k, t in enumerate(segs):
        np.testing.assert_allclose([t.x[0], t.y[0], t.z[0]], poses[k][:3, 3], atol=1e-12)
        np.testing.assert_allclose([t.x[-1], t.y[-1], t.z[-1]], poses[k + 1][:3, 3], atol=1e-9)
    out = path_to_html(path, tmp_path / "air.html")
    text = out.read_text(encoding="utf-8")
    tags = re.findall(r"<(?:script|link|img|iframe)\b[^>]*>", text, re.I)
    assert tags and not any(re.search(r"\b(?:src|href)\s*=", t, re.I) for t in tags)
    with pytest.raises(ksynth.errors.DimensionMismatchError):
        path_figure(ksynth.dubins.shortest_path((0, 0, 0), (2, 1, 0)))


def test_cli_path_html_spatial_only(tmp_path, capsys):
    assert main(["path", "dubins", "--start", "0", "0", "0", "--goal", "1", "1", "0",
                 "--html", str(tmp_path / "p.html")]) == 2  # fmt: skip
    assert "spatial" in capsys.readouterr().err


# -- a real browser ------------------------------------------------------------------------
@pytest.fixture(scope="module")
def browser():
    sync_api = pytest.importorskip(
        "playwright.sync_api", reason="playwright (pip) is not installed"
    )
    exe = shutil.which("chromium")
    if exe is None:
        pytest.skip("chromium is not installed (apt-get install chromium)")
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=exe, args=CHROMIUM_ARGS)
        yield b
        b.close()


@pytest.fixture()
def loaded(browser, page):
    tab = browser.new_page(viewport={"width": 1120, "height": 1100})
    problems: list[str] = []
    tab.on("console", lambda msg: problems.append(msg.text) if msg.type == "error" else None)
    tab.on("pageerror", lambda exc: problems.append(f"page error: {exc}"))
    tab.on("request", lambda req: None if req.url.startswith(("file:", "data:", "blob:"))
           else problems.append(f"network request {req.url}"))  # fmt: skip
    tab.goto(page.as_uri())
    tab.wait_for_function("window.ksynthView !== undefined && window.Plotly !== undefined")
    yield tab, problems
    tab.close()


_PIXEL = """([x, y]) => {
  const gd = document.getElementById('ksynth-view'), fl = gd._fullLayout;
  const r = gd.getBoundingClientRect();
  return [r.left + fl.xaxis._offset + fl.xaxis.l2p(x), r.top + fl.yaxis._offset + fl.yaxis.l2p(y)];
}"""


def _interior_node(m, want_tie: bool) -> tuple[int, int]:
    """A node whose 5×5 neighbourhood has one label (tied or not), away from the goal."""
    for j in range(3, len(m.y) - 3):
        for i in range(3, len(m.x) - 3):
            lab = m.tie[j, i]
            if (len(m.tie_classes[lab]) > 1) != want_tie or np.hypot(m.x[i], m.y[j]) < 1.5:
                continue
            if (m.tie[j - 2 : j + 3, i - 2 : i + 3] == lab).all():
                return j, i
    raise AssertionError("no interior node")


def test_browser_loads_without_console_errors(loaded, tmp_path):
    tab, problems = loaded
    tab.screenshot(path=str(tmp_path / "loaded.png"))
    assert tab.locator("#ksynth-view .main-svg").count() >= 1
    assert tab.evaluate("document.getElementById('ksynth-view').data.length") > 4
    assert problems == []


def test_browser_slider_changes_the_slice(loaded, maps, tmp_path):
    from PIL import Image

    tab, problems = loaded
    before = tmp_path / "slider-before.png"
    after = tmp_path / "slider-after.png"
    tab.screenshot(path=str(before))
    title = "document.getElementById('ksynth-view').layout.title.text"
    assert "θ = 0 rad" in tab.evaluate(title)
    label = tab.locator(".slider-group .slider-label", has_text=f"{THETAS[1]:.3g}")
    rail = tab.locator(".slider-rail-rect").bounding_box()
    box = label.first.bounding_box()
    assert rail is not None and box is not None
    tab.mouse.click(box["x"] + box["width"] / 2, rail["y"] + rail["height"] / 2)
    tab.wait_for_function(f"{title}.includes('θ = 1 rad')")
    tab.screenshot(path=str(after))
    assert tab.evaluate("window.ksynthView.current") == 1
    shown = tab.evaluate("document.querySelector('.gtitle').textContent")
    assert "θ = 1 rad" in shown
    a = np.asarray(Image.open(before).convert("RGB"), dtype=int)
    b = np.asarray(Image.open(after).convert("RGB"), dtype=int)
    changed = np.any(a != b, axis=-1).mean()
    assert changed > 0.05, f"only {changed:.1%} of the pixels changed"
    assert problems == []


@pytest.mark.parametrize("tie", [False, True])
def test_browser_hover_and_click(loaded, maps, tmp_path, tie):
    tab, problems = loaded
    m = maps[0]
    j, i = _interior_node(m, want_tie=tie)
    start = np.array([m.x[i], m.y[j], m.theta])
    sp = dubins.shortest(start, (0, 0, 0))
    want_word = sp.word_names[int(sp.word)]
    want_ties = set(sp.tie_names())
    want_len = float(dubins.distance(start, (0, 0, 0)))
    px, py = tab.evaluate(_PIXEL, [float(m.x[i]), float(m.y[j])])
    tab.mouse.move(px, py)
    tab.wait_for_selector(".hovertext")
    text = tab.locator(".hovertext").first.text_content() or ""
    tab.screenshot(path=str(tmp_path / f"hover-{'tie' if tie else 'word'}.png"))
    got = re.search(r"word (\S+?)(?:tie set \{(.*?)\})?length ([-\d.]+)", text)
    assert got is not None, text
    assert got.group(1) == want_word
    assert set((got.group(2) or want_word).split(", ")) == want_ties
    assert (got.group(2) is not None) == tie == (len(want_ties) > 1)
    assert abs(float(got.group(3)) - want_len) < 2e-6
    assert f"start ({m.x[i]:.4f}, {m.y[j]:.4f})" in text

    tab.mouse.click(px, py)
    tab.wait_for_function(
        "document.getElementById('ksynth-view').data.find(d => d.name === 'optimal path').x.length > 0"
    )
    tab.screenshot(path=str(tmp_path / f"click-{'tie' if tie else 'word'}.png"))
    xs, ys = tab.evaluate(
        """() => { const t = document.getElementById('ksynth-view').data
                     .find(d => d.name === 'optimal path'); return [t.x, t.y]; }"""
    )
    assert len(xs) > 20  # a fine polyline, not the segment ends only
    assert abs(xs[-1]) < 1e-6 and abs(ys[-1]) < 1e-6, (xs[-1], ys[-1])
    assert abs(xs[0] - start[0]) < 1e-12 and abs(ys[0] - start[1]) < 1e-12
    last = tab.evaluate("(() => { const p = window.ksynthView.last; return [p.word, p.segs]; })()")
    assert last[0] == want_word
    assert abs(sum(d for _, d in last[1]) - want_len) < 1e-9
    # the drawn polyline and the Python Path's exact samples lie on one curve, both ways
    dense = m.path(j, i).sample(step=0.002)[:, :2]
    drawn = np.column_stack([xs, ys])
    dist = np.linalg.norm(dense[:, None] - drawn[None], axis=-1)
    assert dist.min(axis=0).max() < 0.002  # every drawn point is on the path
    assert dist.min(axis=1).max() < 0.02  # and the drawing covers all of it
    info = tab.locator("#ksynth-info").text_content() or ""
    assert want_word in info and f"{want_len:.6f}" in info
    assert problems == []


def test_browser_flow_is_the_exact_flow(loaded):
    tab, _ = loaded
    rng = np.random.default_rng(7)
    poses = rng.uniform(-3, 3, (30, 3))
    twists = rng.uniform(-2, 2, (30, 3))
    twists[:5, 2] = 0.0  # translations
    twists[5:8, 2] = 1e-9  # nearly straight
    t = rng.uniform(-4, 4, 30)
    got = tab.evaluate(
        "([P, U, T]) => P.map((p, n) => window.ksynthView.flow(p, U[n], T[n]))",
        [poses.tolist(), twists.tolist(), t.tolist()],
    )
    want = se2.flow(poses, twists, t)
    got = np.array(got)
    np.testing.assert_allclose(got[:, :2], want[:, :2], rtol=0, atol=1e-12)
    turn = np.remainder(got[:, 2] - want[:, 2] + np.pi, 2 * np.pi) - np.pi  # headings mod 2π
    np.testing.assert_allclose(turn, 0.0, atol=1e-12)


def test_figure_colours_do_not_collide():
    # path colours are not region colours or curve colours (a path reads against a map)
    from ksynth.style import CONTROL_COLOURS, CURVE_STYLE, control_colours

    regions = {c.upper() for c in palette(40)}
    curves = {c.upper() for c, _, _ in CURVE_STYLE.values()}
    paths = [c.upper() for c in control_colours(24)]
    assert len(set(paths)) == 24 and paths[: len(CONTROL_COLOURS)] == [
        c.upper() for c in CONTROL_COLOURS
    ]
    assert not (set(paths) & regions) and not (set(paths) & curves)


def test_browser_path_3d_page(browser, tmp_path):
    # the 3-D path page loads offline, draws a WebGL scene, and its traces end at the path's end
    from ksynth.view import path_to_html

    path = _flown_airplane_path()
    page = path_to_html(path, tmp_path / "air.html")
    tab = browser.new_page(viewport={"width": 900, "height": 700})
    problems: list[str] = []
    tab.on("console", lambda msg: problems.append(msg.text) if msg.type == "error" else None)
    tab.on("pageerror", lambda exc: problems.append(f"page error: {exc}"))
    tab.on("request", lambda req: None if req.url.startswith(("file:", "data:", "blob:"))
           else problems.append(f"network request {req.url}"))  # fmt: skip
    tab.goto(page.as_uri())
    tab.wait_for_function("document.querySelector('.js-plotly-plot') && window.Plotly")
    last = tab.evaluate(
        """() => { const gd = document.querySelector('.js-plotly-plot');
                   const t = gd._fullData.filter(d => String(d.name).startsWith('control '));
                   const e = t[t.length - 1]; const n = e.x.length - 1;
                   return [e.x[n], e.y[n], e.z[n], gd._fullLayout.scene !== undefined]; }"""
    )
    tab.screenshot(path=str(tmp_path / "air.png"))
    tab.close()
    np.testing.assert_allclose(last[:3], path.end()[:3, 3], atol=1e-9)
    assert last[3]
    assert not problems, problems
