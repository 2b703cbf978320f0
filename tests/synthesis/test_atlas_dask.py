"""ksynth.atlas on dask.distributed: equal to per-slice synthesis, resumable, self-describing.

Oracles: ``synthesis`` slice by slice (labels by name, tie sets, lengths, multipliers), the
closed-form ``distance`` functions, the mirror image of each map, an uninterrupted run,
and plain ``xarray.open_zarr``. One 2-worker ``LocalCluster(processes=True)`` serves the
file.
"""

from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import ksynth
from ksynth import systems
from ksynth.errors import DomainError
from ksynth.synthesis import _atlas_store as store_mod
from ksynth.synthesis.atlas import AtlasInterruptedError, open_atlas

xr = pytest.importorskip("xarray")
distributed = pytest.importorskip("distributed")

DD_EXTENT = (-1.5, 1.5, -1.5, 1.5)


@pytest.fixture(scope="module")
def cluster():
    from distributed import Client, LocalCluster

    cl = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0")
    c = Client(cl)
    yield c
    c.close()
    cl.close()


def names(ds, k, j, i):
    words = ds["word"].values
    return frozenset(str(w) for w in words[np.asarray(ds["tied"][k, j, i].values)])


def assert_matches_synthesis(ds, system, extent, resolution):
    ds = ds.load()
    words = [str(w) for w in ds["word"].values]
    for k, th in enumerate(ds["theta"].values.tolist()):
        m = ksynth.synthesis(system, th, extent=extent, resolution=resolution, curves=False)
        np.testing.assert_array_equal(ds["x"].values, m.x)
        np.testing.assert_array_equal(ds["y"].values, m.y)
        np.testing.assert_array_equal(ds["length"].values[k], m.length)
        np.testing.assert_array_equal(ds["status"].values[k], m.status)
        np.testing.assert_array_equal(ds["k1"].values[k], m.k[..., 0])
        np.testing.assert_array_equal(ds["c"].values[k], m.c)
        ow = ds["optimal_word"].values[k]
        tied = ds["tied"].values[k]
        for j in range(len(m.y)):
            for i in range(len(m.x)):
                want = m.words[m.word[j, i]] if m.word[j, i] >= 0 else None
                got = words[ow[j, i]] if ow[j, i] >= 0 else None
                assert got == want, (th, j, i)
                got_ties = frozenset(w for w, t in zip(words, tied[j, i], strict=True) if t)
                assert got_ties == m.label(j, i), (th, j, i)


@pytest.mark.parametrize(
    ("make", "res"), [(systems.dubins, 41), (lambda: systems.reeds_shepp(0.8), 31)]
)
def test_closed_forms_equal_synthesis_node_by_node(cluster, make, res):
    s = make()
    ds = ksynth.atlas(s, [-2.5, 0.0, 1.0], resolution=res, chunks=(2, 16, 16), client=cluster,
                      progress=False)  # fmt: skip
    assert ds["length"].chunks == ((2, 1), (16, 15) if res == 31 else (16, 16, 9),
                                   (16, 15) if res == 31 else (16, 16, 9))  # fmt: skip
    assert_matches_synthesis(ds, s, (-4, 4, -4, 4), res)


def test_differential_drive_equals_synthesis(cluster, tmp_path):
    s = systems.differential_drive()
    ds = ksynth.atlas(s, [0.0, 0.9], extent=DD_EXTENT, resolution=7, client=cluster,
                      store=tmp_path / "dd.zarr", progress=False)  # fmt: skip
    assert ds.attrs["method"] == "continuation"
    assert_matches_synthesis(ds, s, DD_EXTENT, 7)


def test_lengths_are_the_closed_form_distances(cluster):
    th = np.array([-1.2, 0.3, 2.9])
    for s, mod, r in ((systems.dubins(0.7), ksynth.dubins, 0.7),
                      (systems.reeds_shepp(), ksynth.reeds_shepp, 1.0)):  # fmt: skip
        ds = ksynth.atlas(s, th, resolution=17, client=cluster, progress=False).load()
        tt, yy, xx = np.meshgrid(th, ds["y"].values, ds["x"].values, indexing="ij")
        want = mod.distance(np.stack([xx, yy, tt], -1), (0.0, 0.0, 0.0), radius=r)
        np.testing.assert_allclose(ds["length"].values, want, rtol=1e-12, atol=1e-12)


def _mirror(word):
    return word.translate(str.maketrans("LR", "RL"))


@pytest.mark.parametrize("make", [systems.dubins, systems.reeds_shepp])
def test_mirror_symmetry(cluster, make):
    # reflecting y -> -y (and θ -> -θ) swaps left and right turns; the goal is fixed
    th = np.array([-1.1, -0.4, 0.0, 0.4, 1.1])
    ds = ksynth.atlas(make(), th, resolution=25, client=cluster, progress=False).load()
    words = [str(w) for w in ds["word"].values]
    tied = ds["tied"].values
    length = ds["length"].values
    nt, ny, nx = length.shape
    bad = 0
    for k in range(nt):
        km = nt - 1 - k
        np.testing.assert_allclose(length[k], length[km, ::-1, :], rtol=1e-12, atol=1e-12)
        for j in range(ny):
            for i in range(nx):
                a = {w for w, t in zip(words, tied[k, j, i], strict=True) if t}
                b = {_mirror(w) for w, t in zip(words, tied[km, ny - 1 - j, i], strict=True) if t}
                bad += a != b
    assert bad == 0


def _data_files(root: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(root)): p.read_bytes()
        for p in sorted(root.rglob("*"))
        if p.is_file() and ".ksynth" not in p.parts
    }


def _log(root: Path) -> list[tuple[str, str]]:
    f = root / ".ksynth" / "log"
    lines = f.read_text().splitlines() if f.exists() else []
    return [tuple(line.split()[:2]) for line in lines]  # type: ignore[misc]


def test_kill_a_worker_then_the_client_and_resume(cluster, tmp_path):
    from distributed import Client

    s = systems.differential_drive()
    th = np.linspace(-2.8, 2.8, 8)
    kw = dict(extent=DD_EXTENT, resolution=7, progress=False)
    st = tmp_path / "killed.zarr"
    total = 8
    c2 = Client(cluster.scheduler_info()["address"])
    errors: list[BaseException] = []

    def run() -> None:
        try:
            ksynth.atlas(s, th, client=c2, store=st, **kw)
        except BaseException as exc:  # the interruption is the point
            errors.append(exc)

    t = threading.Thread(target=run)
    t.start()
    deadline = time.monotonic() + 60
    while len(store_mod.done_blocks(st)) < 1 and time.monotonic() < deadline:
        time.sleep(0.01)
    busy = [a for a, keys in cluster.processing().items() if keys]
    pids = cluster.run(os.getpid)
    victim = pids[busy[0]] if busy else next(iter(pids.values()))
    os.kill(victim, signal.SIGKILL)  # a worker dies mid-run; its chunk goes elsewhere
    while len(store_mod.done_blocks(st)) < 3 and time.monotonic() < deadline:
        time.sleep(0.01)
    c2.close()  # then the client goes away
    t.join(60)
    assert not t.is_alive()
    done1 = store_mod.done_blocks(st)
    assert 0 < len(done1) < total, "the run was not interrupted mid-way"
    assert errors and isinstance(errors[0], AtlasInterruptedError), errors
    with pytest.raises(DomainError, match="unfinished"):
        open_atlas(st)
    cluster.wait_for_workers(2, timeout=60)
    while any(cluster.processing().values()) and time.monotonic() < deadline:
        time.sleep(0.05)  # tasks already running when the client left finish first
    done1 = store_mod.done_blocks(st)
    n1 = len(_log(st))

    resumed = ksynth.atlas(s, th, client=cluster, store=st, **kw)
    log = _log(st)
    for b in store_mod.Plan.blocks(_plan_of(s, th, kw)):
        cid = store_mod.block_id(b)
        assert sum(1 for e, c in log if e == "done" and c == cid) == 1, cid
        if cid in done1:  # complete before: not computed again
            assert not any(c == cid for _, c in log[n1:]), cid
    # a chunk still running on a worker when the client left may complete after done1 was
    # read; the rerun then skips it (or its own copy loses the marker race: "duplicate")
    assert {c for e, c in log[n1:] if e == "begin"} <= {
        store_mod.block_id(b) for b in _plan_of(s, th, kw).blocks()
    } - done1

    whole = ksynth.atlas(s, th, client=cluster, store=tmp_path / "whole.zarr", **kw)
    assert _data_files(st) == _data_files(tmp_path / "whole.zarr")  # bit for bit
    xr.testing.assert_identical(resumed.load(), whole.load())


def _plan_of(s, th, kw):
    from ksynth.synthesis.atlas import _plan

    return _plan(s, th, kw["extent"], kw["resolution"], None)


def test_store_opens_with_plain_xarray_and_describes_itself(cluster, tmp_path):
    st = tmp_path / "rs.zarr"
    ksynth.atlas(systems.reeds_shepp(), [0.0, 0.5], resolution=11, client=cluster, store=st,
                 progress=False)  # fmt: skip
    ds = xr.open_zarr(st)
    assert ds.attrs["Conventions"].startswith("CF-") and ds.attrs["method"] == "closed form"
    assert ds.attrs["ksynth_version"] == ksynth.__version__ and "tie_rtol" in ds.attrs
    assert ksynth.System.from_dict(__import__("json").loads(ds.attrs["system"])) == (
        systems.reeds_shepp()
    )
    for c, unit in (("theta", "rad"), ("y", "1"), ("x", "1")):
        assert ds[c].attrs["units"] == unit and ds[c].attrs["long_name"]
    assert ds["tied"].dims == ("theta", "y", "x", "word") and ds["tied"].dtype == bool
    ow = ds["optimal_word"]
    assert len(ow.attrs["flag_values"]) == len(ow.attrs["flag_meanings"].split()) == 49
    assert ow.dtype == np.int16 and ds["status"].attrs["flag_meanings"].split()[0] == "ok"
    # a slice of the atlas reads back as a SynthesisMap equal to synthesis' labels
    m = ksynth.synthesis.io.read(st, theta_index=1)
    ref = ksynth.synthesis(systems.reeds_shepp(), 0.5, resolution=11, curves=False)
    assert m.theta == 0.5 and m.tie_classes == ref.tie_classes
    np.testing.assert_array_equal(m.tie, ref.tie)
    # another request on the same store is refused
    with pytest.raises(DomainError, match="another atlas"):
        ksynth.atlas(systems.reeds_shepp(), [0.0], resolution=11, client=cluster, store=st)


def test_concatenated_maps_are_an_atlas(cluster):
    s = systems.dubins()
    th = [-0.5, 0.7]
    maps = [ksynth.synthesis(s, t, resolution=21) for t in th]
    cat = xr.concat([m.to_xarray() for m in maps], "theta", join="outer", data_vars="all")
    at = ksynth.atlas(s, th, resolution=21, client=cluster, progress=False).load()
    for v in ("length", "optimal_word", "tied", "k1", "k2", "c", "segments", "status"):
        xr.testing.assert_equal(cat[v], at[v])
    back = ksynth.synthesis.io.from_xarray(cat, theta_index=1)
    assert len(back.curves) == len(maps[1].curves)
    for p, q in zip(back.curves, maps[1].curves, strict=True):
        np.testing.assert_array_equal(p.points, q.points)
        assert p.sides == q.sides and p.kind == q.kind


def test_cli_resumes_on_the_same_store(cluster, tmp_path, capsys):
    from ksynth.cli import main

    st = tmp_path / "cli.zarr"
    addr = cluster.scheduler_info()["address"]
    args = ["atlas", "dubins", "--theta-count", "4", "--resolution", "21", "--out", str(st),
            "--scheduler", addr, "--chunks", "1", "21", "21"]  # fmt: skip
    assert main(args) == 0
    out = capsys.readouterr()
    assert "theta 4 × y 21 × x 21" in out.out and "ETA" in out.err and "done" in out.err
    os.unlink(store_mod.marker(st, (2, 0, 0)))  # as if killed before chunk 2 was marked
    assert main(args) == 0
    log = _log(st)
    assert [c for e, c in log if e == "begin"].count("t2.y0.x0") == 2
    assert sum(c != "t2.y0.x0" for e, c in log if e == "begin") == 3
    assert main([*args[:3], "5", *args[4:]]) == 2  # another request: refused
    assert "holds another atlas" in capsys.readouterr().err


def test_reeds_shepp_ties_at_theta_1_match_synthesis(cluster):
    # issue 12: synthesis() and the closed-form atlas disagreed on the tie sets at 16 of
    # 40,401 nodes here (two tie rules); the dask atlas uses synthesis' rule
    s = systems.reeds_shepp()
    ds = ksynth.atlas(s, [1.0], resolution=201, client=cluster, progress=False).load()
    m = ksynth.synthesis(s, 1.0, resolution=201, curves=False)
    words = [str(w) for w in ds["word"].values]
    tied = ds["tied"].values[0]
    bad = sum(
        frozenset(w for w, t in zip(words, tied[j, i], strict=True) if t) != m.label(j, i)
        for j in range(201)
        for i in range(201)
    )
    assert bad == 0


def _malloc_env():
    return os.environ.get("MALLOC_TRIM_THRESHOLD_")


def test_own_cluster_workers_run_without_dask_malloc_trim(monkeypatch, tmp_path):
    # issue 12: dask's nanny exports MALLOC_TRIM_THRESHOLD_=65536, which turns off glibc's
    # sliding mmap threshold (every chunk array a fresh mmap: ~4x the page faults, ~20 %
    # more CPU per chunk); it also leaves it in the client's environment, where later
    # workers would inherit it. ksynth's own cluster starts its workers without it.
    from distributed import Client

    from ksynth.synthesis.atlas import local_cluster

    monkeypatch.setenv("MALLOC_TRIM_THRESHOLD_", "65536")  # as an earlier cluster leaves it
    cl = local_cluster(1)
    c = Client(cl)
    try:
        assert list(c.run(_malloc_env).values()) == [None]
        assert list(c.run(lambda: os.environ.get("OMP_NUM_THREADS")).values()) == ["1"]
        s = systems.dubins()
        ds = ksynth.atlas(s, [0.0, 1.0], resolution=21, client=c, store=tmp_path / "a.zarr",
                          progress=False)  # fmt: skip
        assert_matches_synthesis(ds, s, (-4, 4, -4, 4), 21)
    finally:
        c.close()
        cl.close()
    assert os.environ["MALLOC_TRIM_THRESHOLD_"] == "65536"  # the caller's environment kept


@pytest.mark.parametrize(
    "car, res, nt, chunks",
    [(systems.dubins(), 300, 7, None), (systems.reeds_shepp(0.8), 90, 3, (2, 32, 50))],
    ids=["dubins", "reeds-shepp"],
)
def test_chunk_files_written_directly_are_zarrs_bytes(monkeypatch, tmp_path, car, res, nt, chunks):
    # put_chunk writes each block's zarr chunk files itself; they must be the very files
    # zarr writes (edge chunks padded, no file for a chunk of fill values only)
    from ksynth.synthesis.atlas import _plan, _prepare

    th = np.linspace(-np.pi, np.pi, nt, endpoint=False)
    plan = _plan(car, th, (-4.0, 4.0, -4.0, 4.0), res, chunks)
    stores = []
    for direct in (True, False):
        path = tmp_path / f"direct{direct}.zarr"
        _prepare(path, plan)
        with monkeypatch.context() as m:
            if not direct:
                m.setattr(store_mod, "put_chunk", lambda *a: False)
            for b in plan.blocks():
                store_mod.run_block(str(path), plan, b)
        stores.append(path)

    def files(p):
        return {
            q.relative_to(p): q for q in p.rglob("*") if q.is_file() and ".ksynth" not in q.parts
        }

    a, b = files(stores[0]), files(stores[1])
    assert set(a) == set(b)
    assert all(a[k].read_bytes() == b[k].read_bytes() for k in a)
