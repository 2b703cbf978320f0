"""Fuzzing the public API and the command line with inputs nobody tuned for.

Every call either raises a :class:`ksynth.errors.KsynthError` (a ``ValueError``) or returns
an answer that passes independent checks: finite, never below the straight-line bound
``|Δp| / v_max``, a path whose exact end (the flow, :meth:`ksynth.Path.end`) is the goal to
a tolerance relative to the query's size, and whose PMP certificate holds. Magnitudes run
from 1e-300 to 1e300; files are valid, truncated, binary or hold wrong keys.
"""

from __future__ import annotations

import json
import math
import os
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import ksynth
from ksynth import Control, Path, System, dubins, pmp, reeds_shepp, systems
from ksynth.cli import main
from ksynth.errors import KsynthError

# --- strategies ----------------------------------------------------------------------------


def _magnitude(lo: int = -300, hi: int = 300) -> st.SearchStrategy[float]:
    """Floats of any sign and magnitude 10**lo .. 10**hi, zero, and small plain numbers."""
    return st.one_of(
        st.just(0.0),
        st.floats(-10, 10, allow_nan=False),
        st.builds(
            lambda s, e, m: s * m * 10.0**e,
            st.sampled_from([-1.0, 1.0]),
            st.integers(lo, hi),
            st.floats(1.0, 9.999),
        ),
    )


angles = st.one_of(
    st.floats(-math.pi, math.pi),
    st.sampled_from([0.0, math.pi, -math.pi, math.pi / 2, -math.pi / 2, 1e-12, -1e-300]),
    st.floats(-1e3, 1e3),
)
poses = st.tuples(_magnitude(), _magnitude(), angles)
radii = st.builds(lambda e, m: m * 10.0**e, st.integers(-300, 300), st.floats(1.0, 9.999))

# Derandomized so that CI replays the same examples; KSYNTH_FUZZ_RANDOM=1 draws new ones.
fuzz = settings(
    max_examples=150,
    deadline=None,
    derandomize=not os.environ.get("KSYNTH_FUZZ_RANDOM"),
    suppress_health_check=list(HealthCheck),
)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def check_path(path: Path, start, goal, speed: float, radius: float, certify=True) -> None:
    """The independent checks of a returned path (see the module docstring)."""
    st_, gl = np.asarray(start, float), np.asarray(goal, float)
    length = path.length
    assert math.isfinite(length) and length >= 0
    gap = math.hypot(gl[0] - st_[0], gl[1] - st_[1])
    # the kernels work in units of the radius: a tiny query may lose ~1e-10 of itself
    assert length * speed >= gap * (1 - 2e-10), (length, gap)
    end = path.end()
    assert np.all(np.isfinite(end))
    scale = max(float(np.abs(st_[:2]).max()), float(np.abs(gl[:2]).max()), radius, length * speed)
    assert math.hypot(end[0] - gl[0], end[1] - gl[1]) <= 1e-8 * scale, (end, gl)
    assert abs(_wrap(end[2] - gl[2])) <= 1e-8 * max(1.0, length * speed / radius), (end, gl)
    # the certificate resolves H to the rounding of the positions: beyond paths of ~1e12
    # radii (positions 1e12 times the scale of the moments) it cannot decide (known limit)
    if certify and length * speed <= 1e12 * radius:
        cert = pmp.certify(path)
        assert cert.ok, cert.reason


# --- closed forms ---------------------------------------------------------------------------


@pytest.mark.parametrize("mod", [dubins, reeds_shepp], ids=["dubins", "reeds_shepp"])
@fuzz
@given(start=poses, goal=poses, radius=radii)
def test_closed_forms_any_magnitude(mod, start, goal, radius):
    try:
        d = float(mod.distance(start, goal, radius))
        p = mod.shortest_path(start, goal, radius)
    except KsynthError:
        return
    assert d == pytest.approx(p.length, rel=1e-12, abs=0)
    # the module's representative of words tied to rounding need not be an extremal (far
    # sideways goals, documented); ksynth.shortest_path certifies among the tied words
    check_path(p, start, goal, 1.0, radius, certify=p.meta["tied"] == 1)


@settings(fuzz, max_examples=60)
@given(st.lists(poses, min_size=1, max_size=6), poses, radii)
def test_closed_form_batches_any_magnitude(starts, goal, radius):
    for mod in (dubins, reeds_shepp):
        try:
            d = np.asarray(mod.distance(starts, goal, radius))
        except KsynthError:
            continue
        assert d.shape == (len(starts),)
        assert np.all(np.isfinite(d))
        gap = np.hypot(*(np.asarray(goal)[:2] - np.asarray(starts)[:, :2]).T)
        assert np.all(d >= gap * (1 - 1e-12))


@settings(fuzz, max_examples=80)
@given(poses, poses, st.sampled_from(["dubins", "reeds_shepp"]), st.floats(1e-3, 1e3))
def test_shortest_path_closed_form_systems(start, goal, kind, radius):
    system = getattr(systems, kind)(radius)
    try:
        p = ksynth.shortest_path(system, start, goal)
    except KsynthError:
        return
    check_path(p, start, goal, 1.0, radius)


# --- bad values: always a KsynthError naming the argument ------------------------------------

bad_numbers = st.sampled_from([math.nan, math.inf, -math.inf])


@settings(fuzz, max_examples=40)
@given(poses, st.integers(0, 2), bad_numbers, st.sampled_from(["start", "goal", "radius"]))
def test_non_finite_input_is_named(pose, i, bad, where):
    q = list(pose)
    q[i] = bad
    args = {"start": (0.0, 0.0, 0.0), "goal": (1.0, 0.0, 0.0), "radius": 1.0}
    args[where] = bad if where == "radius" else tuple(q)
    for f in (dubins.distance, dubins.shortest_path, reeds_shepp.distance):
        with pytest.raises(KsynthError, match=where):
            f(args["start"], args["goal"], args["radius"])


# --- the generic search on random bodies -----------------------------------------------------


@st.composite
def bodies(draw):
    """A random planar body: 2–4 rotations (centres in [-2, 2]², |ω| in [0.3, 1.5], both
    signs) and 0–2 translations (speed 0.3–1.5, any direction)."""
    ctrls = []
    for i in range(draw(st.integers(2, 4))):
        cx, cy = draw(st.floats(-2, 2)), draw(st.floats(-2, 2))
        w = draw(st.floats(0.3, 1.5)) * draw(st.sampled_from([-1, 1]))
        ctrls.append(Control.rotation((cx, cy), w, name=f"C{i}"))
    for i in range(draw(st.integers(0, 2))):
        a, v = draw(st.floats(-math.pi, math.pi)), draw(st.floats(0.3, 1.5))
        ctrls.append(Control.translation((v * math.cos(a), v * math.sin(a)), name=f"T{i}"))
    try:
        return System(ctrls)
    except KsynthError:
        assume(False)


small_poses = st.tuples(st.floats(-3, 3), st.floats(-3, 3), st.floats(-math.pi, math.pi))


@settings(fuzz, max_examples=25)
@given(bodies(), small_poses, small_poses)
def test_generic_search_answers_or_says_why(body, start, goal):
    try:
        p = ksynth.shortest_path(body, start, goal)
    except KsynthError:
        return
    tw = body.twists
    vmax = float(np.hypot(tw[:, 0], tw[:, 1]).max())  # body-origin speed bounds |Δp| per time
    check_path_generic(p, start, goal, body, vmax)


def check_path_generic(p: Path, start, goal, body: System, vmax: float) -> None:
    end = p.end()
    gap = math.hypot(goal[0] - start[0], goal[1] - start[1])
    # the body origin moves at most at speed |v_origin| of a control *plus* ω × r: bound it by
    # the largest speed of the origin over the controls (the twist's linear part)
    assert p.length * vmax >= gap * (1 - 1e-9)
    assert math.hypot(end[0] - goal[0], end[1] - goal[1]) <= 1e-7 * max(1.0, gap)
    assert abs(_wrap(end[2] - goal[2])) <= 1e-7
    assert pmp.certify(p).ok


# --- synthesis on random slices ---------------------------------------------------------------


@settings(fuzz, max_examples=20)
@given(
    st.sampled_from(["dubins", "reeds_shepp"]),
    st.floats(0.1, 10),
    st.one_of(angles, st.sampled_from([k * math.pi / 8 for k in range(-8, 9)])),
    st.integers(5, 25),
)
def test_synthesis_random_slices(kind, radius, theta, resolution):
    system = getattr(systems, kind)(radius)
    e = 3 * radius
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            m = ksynth.synthesis(system, theta, extent=(-e, e, -e, e), resolution=resolution)
        except KsynthError as exc:  # only for a heading that no closed form resolves
            assert "theta" in str(exc) and 0 < abs(math.remainder(theta, 2 * math.pi)) < 1e-150
            return
    lengths = np.asarray(m.length)
    assert np.all(np.isfinite(lengths))
    xs, ys = np.meshgrid(m.x, m.y)
    starts = np.stack([xs, ys, np.full_like(xs, theta)], axis=-1)
    ref = getattr(ksynth, kind).distance(starts, (0.0, 0.0, 0.0), radius)
    np.testing.assert_allclose(lengths, ref, rtol=1e-9, atol=1e-9 * radius)


# --- the command line on random files ---------------------------------------------------------

json_values = st.recursive(
    st.one_of(
        st.none(), st.booleans(), st.floats(allow_nan=False), st.integers(), st.text(max_size=5)
    ),
    lambda children: st.one_of(
        st.lists(children, max_size=4),
        st.dictionaries(st.text(max_size=8), children, max_size=4),
    ),
    max_leaves=12,
)
_PATH = Path(systems.dubins(), (0, 0, 0), [("L", 1.0), ("S", 2.0)]).to_json()


@st.composite
def path_files(draw):
    """Bytes of a file a user could hand ``ksynth certify``: valid, mutated, truncated, random."""
    kind = draw(st.sampled_from(["valid", "truncated", "random-json", "binary", "mutated"]))
    if kind == "valid":
        return _PATH.encode()
    if kind == "truncated":
        return _PATH.encode()[: draw(st.integers(0, len(_PATH) - 1))]
    if kind == "random-json":
        return json.dumps(draw(json_values)).encode()
    if kind == "binary":
        return draw(st.binary(max_size=200))
    d = json.loads(_PATH)
    key = draw(st.sampled_from(["system", "start", "segments", "meta"]))
    d[key] = draw(json_values)
    return json.dumps(d).encode()


@settings(fuzz, max_examples=150)
@given(path_files(), st.sampled_from(["certify", "path"]))
def test_cli_random_files(tmp_path_factory, data, command):
    f = tmp_path_factory.mktemp("fuzz") / "input.json"
    f.write_bytes(data)
    if command == "certify":
        argv = ["certify", str(f)]
    else:
        argv = ["path", "--system", str(f), "--start", "0", "0", "0", "--goal", "1", "0", "0"]
    rc = main(argv)  # any traceback fails the test
    assert rc in (0, 1, 2)
