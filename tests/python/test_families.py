"""Closed forms through the Python API, family by family."""

import pickle

import numpy as np
import pytest

import smurf
from conftest import sphere_mesh


def random_rays(n, seed, spread=1.0, distance=6.0):
    rng = np.random.default_rng(seed)
    o = rng.normal(size=(n, 3))
    o *= distance / np.linalg.norm(o, axis=1, keepdims=True)
    target = spread * rng.normal(size=(n, 3))
    return o, target - o


def test_sphere_hits_normals_and_curvature_are_the_closed_forms():
    c, r = np.array([0.5, -0.25, 1.0]), 1.5
    s = smurf.AnaSmurf.sphere(c, r)
    o, d = random_rays(2000, 1)
    o += c
    h = s.first_hits(o, d, quantities=("position", "normal", "curvature"))
    # |o + t d - c| = r: the smaller root of a quadratic.
    oc = o - c
    a, b, cc = (d * d).sum(1), 2 * (oc * d).sum(1), (oc * oc).sum(1) - r * r
    disc = b * b - 4 * a * cc
    hit = disc > 0
    assert hit.sum() > 500 and (~hit).sum() > 100
    np.testing.assert_array_equal(h.hit, hit)
    t = (-b[hit] - np.sqrt(disc[hit])) / (2 * a[hit])
    np.testing.assert_allclose(h.t[hit], t, rtol=1e-12, atol=1e-12)
    assert np.all(np.isinf(h.t[~hit])) and np.all(np.isnan(h.normal[~hit]))
    np.testing.assert_allclose(h.normal[hit], (h.position[hit] - c) / r, atol=1e-12)
    # Curvature 1/r in every direction; the directions are arbitrary and flagged so.
    np.testing.assert_allclose(h.k1[hit], 1 / r, rtol=1e-10)
    np.testing.assert_allclose(h.k2[hit], 1 / r, rtol=1e-10)
    assert h.umbilic[hit].all()


def torus_crossings(y0, z0, R, r):
    """Crossings of the ray (-10, y0, z0) + t (1, 0, 0) with the torus about z, sorted."""
    s = np.sqrt(r * r - z0 * z0)
    xs = []
    for rho in (R - s, R + s):
        if rho * rho > y0 * y0:
            x = np.sqrt(rho * rho - y0 * y0)
            xs += [-x, x]
    return np.sort(np.array(xs) + 10.0)


def test_torus_hit_lists_and_curvature_are_the_closed_forms():
    R, r = 2.0, 0.5
    s = smurf.AnaSmurf.torus(R, r)
    rng = np.random.default_rng(2)
    y0 = rng.uniform(-2.4, 2.4, 500)
    z0 = rng.uniform(-0.49, 0.49, 500)
    o = np.stack([np.full_like(y0, -10.0), y0, z0], axis=1)
    lists = s.hit_lists(o, np.array([1.0, 0, 0]), quantities=("normal", "curvature"))
    assert lists.offsets.shape == (501,)
    for i in range(500):
        expected = torus_crossings(y0[i], z0[i], R, r)
        got = lists.t[lists.of(i)]
        assert len(got) == len(expected), i
        np.testing.assert_allclose(got, expected, rtol=1e-10, atol=1e-10)
    # Normal and curvature: k1 = 1/r around the tube, k2 = cos v / (R + r cos v) along it.
    p = o[np.repeat(np.arange(500), lists.counts)] + lists.t[:, None] * np.array([1.0, 0, 0])
    rho = np.hypot(p[:, 0], p[:, 1])
    centre = np.stack([R * p[:, 0] / rho, R * p[:, 1] / rho, np.zeros_like(rho)], axis=1)
    np.testing.assert_allclose(lists.normal, (p - centre) / r, atol=1e-8)
    cosv = (rho - R) / r
    k = np.stack([np.full_like(rho, 1 / r), cosv / (R + r * cosv)], axis=1)
    np.testing.assert_allclose(lists.k1, k.max(1), rtol=1e-8, atol=1e-8)
    np.testing.assert_allclose(lists.k2, k.min(1), rtol=1e-8, atol=1e-8)


def test_mesh_from_arrays_hits_and_vertex_curvature():
    v, f = sphere_mesh(48, 2.0)
    m = smurf.PolySmurf(v, f, name="uv sphere")
    assert m.vertices.shape == v.shape and not m.vertices.flags.writeable
    np.testing.assert_array_equal(m.faces, f)
    o, d = random_rays(1000, 3, spread=1.0)
    lists = m.hit_lists(o, d)
    assert set(np.unique(lists.counts)) <= {0, 2}  # a closed mesh: in and out
    h = m.first_hits(o, d, quantities=("normal",))
    np.testing.assert_allclose(np.linalg.norm(h.position[h.hit], axis=1), 2.0, atol=3e-3)  # chords: 2.1e-3
    np.testing.assert_allclose(np.linalg.norm(h.normal[h.hit], axis=1), 1.0, atol=1e-12)
    # Measured relative errors: jet 3e-4, rk 5e-13 (exact on a sphere's vertices), rusinkiewicz 0.0104.
    for method, rtol in (("jet", 1e-3), ("rk", 1e-10), ("rusinkiewicz", 0.02)):
        k = m.vertex_curvature(method)
        assert k.method == method
        assert k.defined.all() and not k.boundary.any()
        np.testing.assert_allclose(k.k1, 0.5, rtol=rtol)
        np.testing.assert_allclose(k.k2, 0.5, rtol=rtol)


def test_isolated_vertex_curvature_is_undefined_not_zero():
    v, f = sphere_mesh(16)
    m = smurf.PolySmurf(np.vstack([v, [[5.0, 5.0, 5.0]]]), f)
    k = m.vertex_curvature()
    assert not k.defined[-1] and k.defined[:-1].all()
    assert np.isnan(k.k1[-1]) and np.isnan(k.dir1[-1]).all()


def test_integer_volumes_keep_their_type_and_answer_like_float(tmp_path):
    """A uint8 / int16 array stays in its type (a view of it comes back), gives the same hits,
    normals and curvature as the float32 volume of the same numbers, and keeps its type through
    a file and a pickle; other dtypes become float32."""
    ax = np.linspace(-1.0, 1.0, 24)
    z, y, x = np.meshgrid(ax, ax, ax, indexing="ij")
    blob = np.clip(250.0 * (1.2 - (x * x + 1.3 * y * y + z * z)), 0, 250)
    o, d = random_rays(400, 11, spread=0.4, distance=2.0)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    for dtype in (np.uint8, np.int16):
        values = np.round(blob).astype(dtype)
        stored = smurf.Volume(values, spacing=(0.1, 0.1, 0.1), origin=(-1.15, -1.15, -1.15))
        wide = smurf.Volume(values.astype(np.float32), spacing=(0.1, 0.1, 0.1), origin=(-1.15, -1.15, -1.15))
        assert stored.samples.dtype == dtype and wide.samples.dtype == np.float32
        np.testing.assert_array_equal(stored.samples, values)
        a = smurf.IsoSmurf(stored, 100.0, kernel="catmull-rom").first_hits(o, d, quantities="curvature")
        b = smurf.IsoSmurf(wide, 100.0, kernel="catmull-rom").first_hits(o, d, quantities="curvature")
        assert a.hit.sum() > 300
        for field in ("t", "normal", "k1", "k2"):
            np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
        path = tmp_path / f"blob_{np.dtype(dtype).name}.nii.gz"
        smurf.write_volume(stored, path)
        assert smurf.read_volume(path).samples.dtype == dtype
        assert pickle.loads(pickle.dumps(stored)).samples.dtype == dtype
    assert smurf.Volume(np.zeros((3, 3, 3), dtype=np.int32)).samples.dtype == np.float32


def test_sampled_analytic_volume_within_its_measured_error():
    # f = |x|^2 sampled on [-2, 2]^3 every 0.1, indexed [z, y, x]; the iso-surface f = 1 is
    # the unit sphere. Catmull-Rom reproduces quadratics: the hits are exact to rounding of
    # the float32 samples.
    h = 0.1
    ax = np.arange(-2.0, 2.0 + h / 2, h)
    z, y, x = np.meshgrid(ax, ax, ax, indexing="ij")
    vol = smurf.Volume(x * x + y * y + z * z, spacing=(h, h, h), origin=(-2.0, -2.0, -2.0))
    assert vol.shape == (len(ax),) * 3 and vol.samples.dtype == np.float32
    # |x|^2 grows outwards: inside (below the iso-value) is the level-set orientation.
    s = smurf.IsoSmurf(vol, 1.0, kernel="catmull-rom", orientation="level-set")
    assert s.orientation == "level-set" and s.kernel == "catmull-rom"
    o, d = random_rays(500, 4, spread=0.5, distance=1.9)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    hit = s.first_hits(o, d, quantities=("normal", "curvature"))
    assert hit.hit.sum() > 400
    p = hit.position[hit.hit]
    np.testing.assert_allclose(np.linalg.norm(p, axis=1), 1.0, atol=2e-6)
    np.testing.assert_allclose(hit.normal[hit.hit], p, atol=1e-5)
    np.testing.assert_allclose(hit.k1[hit.hit], 1.0, atol=1e-4)
    np.testing.assert_allclose(hit.k2[hit.hit], 1.0, atol=1e-4)
    # The density orientation (inside above the iso-value) turns normals and curvature over.
    flipped = smurf.IsoSmurf(vol, 1.0, kernel="catmull-rom").first_hits(o, d, quantities="curvature")
    np.testing.assert_allclose(flipped.normal[hit.hit], -hit.normal[hit.hit], atol=1e-12)
    np.testing.assert_allclose(flipped.k1[hit.hit], -hit.k2[hit.hit], atol=1e-9)


def test_volume_axis_order_is_z_y_x():
    nz, ny, nx = 4, 5, 6
    samples = np.zeros((nz, ny, nx))
    samples += np.arange(nx)[None, None, :]  # f = x
    vol = smurf.Volume(samples, spacing=(1, 1, 1))
    np.testing.assert_allclose(vol.values([[2.5, 1.0, 3.0], [4.0, 3.0, 1.0]]), [2.5, 4.0])
    np.testing.assert_allclose(vol.bounds, [[0, 0, 0], [nx - 1, ny - 1, nz - 1]])


def test_stream_surface_of_a_builtin_flow_is_its_helicoid():
    # The screw flow v = (-y, x, 0.2) sweeps the radial seed line from (0.2, 0, 0) to
    # (1.5, 0, 0) into the helicoid (r cos a, r sin a, c a), c = 0.2, a in [0, time]: a minimal
    # surface with normal ~ (c sin a, -c cos a, r) and curvatures +-c / (r^2 + c^2).
    c, time = 0.2, 3.0
    s = smurf.StreamSmurf("screw", np.array([[0.2, 0, 0], [1.5, 0, 0]]), time=time)
    rng = np.random.default_rng(3)
    r, a = rng.uniform(0.3, 1.4, 200), rng.uniform(0.05, time - 0.1, 200)
    o = np.stack([r * np.cos(a), r * np.sin(a), np.full(200, 5.0)], axis=1)
    h = s.first_hits(o, [0, 0, -1.0], quantities="curvature")
    assert h.hit.all()
    np.testing.assert_allclose(h.position[:, 2], c * a, atol=1e-8)  # measured 3e-11
    n = np.stack([c * np.sin(a), -c * np.cos(a), r], axis=1)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    np.testing.assert_allclose(np.abs((h.normal * n).sum(axis=1)), 1.0, atol=1e-9)
    # Curvature comes from the jet fit on the integrated mesh: measured within 0.009 of
    # c / (r^2 + c^2), which ranges from 0.1 to 2.2 here.
    np.testing.assert_allclose(h.k1, c / (r * r + c * c), atol=0.02)
    np.testing.assert_allclose(h.k2, -c / (r * r + c * c), atol=0.02)
    lists = s.hit_lists(o[:5], [0, 0, -1.0])
    assert (lists.counts == 1).all()  # one turn: each vertical line meets the sheet once


def test_set_reports_its_members():
    a = smurf.AnaSmurf.sphere([0, 0, 0], 1.0)
    b = smurf.AnaSmurf.sphere([3, 0, 0], 1.0)
    both = smurf.SmurfSet([a, b], ids=["a", "b"])
    assert len(both) == 2 and both.ids == ["a", "b"]
    lists = both.hit_lists([[-5.0, 0, 0]], [[1.0, 0, 0]])
    np.testing.assert_allclose(lists.t, [4, 6, 7, 9])
    np.testing.assert_array_equal(lists.member, [0, 0, 1, 1])
    with pytest.raises(ValueError):
        smurf.SmurfSet([a, b], ids=["only one"])


def test_real_scanned_mesh_from_a_file():
    from conftest import require_data

    bunny = smurf.PolySmurf.load(require_data("meshes/bunny.ply"))
    k = bunny.vertex_curvature()
    assert k.boundary.any()  # the scan has holes at the bottom
    assert np.isfinite(k.k1[k.defined]).all() and (k.k1[k.defined] >= k.k2[k.defined]).all()
    lo, hi = bunny.bounds
    centre = 0.5 * (lo + hi)
    lists = bunny.hit_lists(centre - np.array([1.0, 0, 0]), np.array([1.0, 0, 0]))
    assert lists.counts[0] >= 2 and (np.diff(lists.t) > 0).all()


def test_oriented_volume_gives_the_world_surface():
    # A grid rotated 90 degrees about z (index x runs along world y, index y along world -x)
    # of |x - c|^2: the unit sphere about c in world space, whatever the grid's orientation.
    c = np.array([0.2, -0.1, 0.3])
    rot = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # columns: the index axes
    n, h = 33, 0.1
    origin = c - rot @ (0.5 * (n - 1) * h * np.ones(3))
    k, j, i = np.meshgrid(np.arange(n), np.arange(n), np.arange(n), indexing="ij")
    idx = np.stack([i, j, k], axis=-1) * h
    world = origin + idx @ rot.T
    samples = ((world - c) ** 2).sum(axis=-1)
    vol = smurf.Volume(samples, spacing=(h, h, h), origin=origin, direction=rot)
    np.testing.assert_array_equal(vol.direction, rot)
    s = smurf.IsoSmurf(vol, 1.0, kernel="catmull-rom", orientation="level-set")
    o, d = random_rays(300, 6, spread=0.3, distance=1.5)
    hit = s.first_hits(o + c, d, quantities="curvature")
    assert hit.hit.sum() > 200
    p = hit.position[hit.hit] - c
    np.testing.assert_allclose(np.linalg.norm(p, axis=1), 1.0, atol=1e-6)
    np.testing.assert_allclose(hit.normal[hit.hit], p, atol=1e-5)
    np.testing.assert_allclose(hit.k1[hit.hit], 1.0, atol=1e-4)
    with pytest.raises(ValueError, match="direction"):
        smurf.Volume(samples, direction=np.eye(2))
    with pytest.raises(smurf.InvalidArgument, match="independent"):
        smurf.Volume(samples, direction=np.zeros((3, 3)))


def test_formats_round_trip_and_exports(tmp_path):
    """Volumes written in every format read back with the same samples and world map; a stream
    surface and line art go out as VTK XML PolyData with their arrays (read back by the C++
    reader through a mesh)."""
    import numpy as np

    z, y, x = np.meshgrid(np.linspace(-1, 1, 6), np.linspace(-1, 1, 5), np.linspace(-1, 1, 4), indexing="ij")
    samples = (x * x + y * y + z * z).astype(np.float64)
    c, s = np.cos(0.5), np.sin(0.5)
    vol = smurf.Volume(samples, spacing=(0.4, 0.5, 0.3), origin=(1, 2, 3),
                       direction=np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]))
    for name in ("v.nrrd", "v.nii", "v.nii.gz", "v.mha", "v.vti"):
        smurf.write_volume(vol, tmp_path / name)
        back = smurf.read_volume(tmp_path / name)
        assert np.array_equal(back.samples, vol.samples), name
        assert np.allclose(back.direction, vol.direction, atol=1e-6), name
        assert np.allclose(back.origin, vol.origin, atol=1e-6), name
    with pytest.raises(smurf.Error, match="unknown format"):
        smurf.write_volume(vol, tmp_path / "v.xyz")

    helicoid = smurf.StreamSmurf("screw", np.array([[0.2, 0, 0], [1.5, 0, 0]]), time=2.0)
    smurf.export_surface(helicoid, tmp_path / "helicoid.vtp")
    text = (tmp_path / "helicoid.vtp").read_bytes()
    for array in (b'Name="k1"', b'Name="Normals"', b'Name="s"', b'Name="t"'):
        assert array in text
    mesh = smurf.PolySmurf.load(tmp_path / "helicoid.vtp")
    assert len(mesh.faces) > 100
    with pytest.raises(smurf.Error, match="has no mesh"):
        smurf.export_surface(smurf.AnaSmurf.sphere([0, 0, 0], 1.0), tmp_path / "sphere.vtp")

    art = smurf.line_art(smurf.AnaSmurf.torus(2.0, 0.5), size=(200, 200), strokes=200)
    art.write_polylines(tmp_path / "strokes.vtp")
    assert b'Name="kind"' in (tmp_path / "strokes.vtp").read_bytes()


@pytest.mark.skipif(not smurf.vdb_supported(), reason="smurf was built without OpenVDB")
def test_openvdb_volume_is_sparse_and_gives_the_dense_hits(tmp_path):
    """A ball of density, zero towards the border, written as an OpenVDB grid and read back
    sparse: the same hits, normals and curvature as the dense samples."""
    n, h = 24, 0.1
    k, j, i = np.meshgrid(np.arange(n), np.arange(n), np.arange(n), indexing="ij")
    r2 = ((np.stack([i, j, k], axis=-1) * h - 0.5 * (n - 1) * h) ** 2).sum(axis=-1)
    samples = np.where(r2 < 0.9, 0.9 - r2, 0.0)
    dense = smurf.Volume(samples, spacing=(h, h, h))
    smurf.write_volume(dense, tmp_path / "ball.vdb")
    sparse = smurf.read_volume(tmp_path / "ball.vdb")
    assert sparse.sparse and not dense.sparse and not sparse.level_set
    with pytest.raises(ValueError, match="sparse"):
        sparse.shape
    assert smurf.read_volume(tmp_path / "ball.vdb", grid="density").sparse
    with pytest.raises(smurf.Error, match="grid 'nope': not in the file"):
        smurf.read_volume(tmp_path / "ball.vdb", grid="nope")
    o, d = random_rays(400, 3, spread=0.3, distance=2.0)
    centre = np.full(3, 0.5 * (n - 1) * h)
    a = smurf.IsoSmurf(dense, 0.5, kernel="catmull-rom").first_hits(o + centre, d, quantities="curvature")
    b = smurf.IsoSmurf(sparse, 0.5, kernel="catmull-rom").first_hits(o + centre, d, quantities="curvature")
    assert a.hit.sum() > 200
    np.testing.assert_array_equal(a.hit, b.hit)
    np.testing.assert_allclose(a.t[a.hit], b.t[b.hit], rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.normal[a.hit], b.normal[b.hit], rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.k1[a.hit], b.k1[b.hit], rtol=1e-9)
