"""Pickling as recipes, concurrent Python threads, pictures and line art."""

import pickle
import threading

import numpy as np
import pytest

import smurf
from conftest import sphere_mesh

RAYS_O = np.array([[-5.0, 0.1, 0.05], [0.2, -5.0, 0.3], [0.05, 0.1, 5.0], [-4.0, -4.0, 0.2]])
RAYS_D = -RAYS_O + np.array([0.0, 0.05, 0.0])


def same_hits(a, b):
    x, y = a.hit_lists(RAYS_O, RAYS_D), b.hit_lists(RAYS_O, RAYS_D)
    np.testing.assert_array_equal(x.offsets, y.offsets)
    np.testing.assert_array_equal(x.t, y.t)
    np.testing.assert_array_equal(x.member, y.member)


def test_every_family_pickles_as_its_recipe(tmp_path, monkeypatch):
    raw = tmp_path / "ball.raw"
    ax = np.linspace(-1.5, 1.5, 21)
    z, y, x = np.meshgrid(ax, ax, ax, indexing="ij")
    (x * x + y * y + z * z).astype(np.float32).tofile(raw)
    v, f = sphere_mesh(12)
    surfaces = [
        smurf.AnaSmurf.sphere([0, 0, 0], 1.0),
        smurf.AnaSmurf.torus(2.0, 0.5),
        smurf.AnaSmurf.builtin("tanglecube"),
        smurf.PolySmurf(v, f, name="uv"),
        smurf.IsoSmurf(smurf.read_volume(raw, raw="21x21x21:float32:little:0.15,0.15,0.15"), 1.0, kernel="bspline"),
        smurf.IsoSmurf(smurf.Volume(x * x + y * y + z * z, spacing=(0.15,) * 3, origin=(-1.5,) * 3), 1.0),
        smurf.SmurfSet([smurf.AnaSmurf.sphere([0, 0, 0], 1.0), smurf.AnaSmurf.sphere([0, 0, 0], 0.5)]),
        smurf.StreamSmurf("screw", [[0.2, 0, 0], [1.5, 0, 0]], time=2.0),
    ]
    for s in surfaces:
        data = pickle.dumps(s)
        back = pickle.loads(data)
        assert type(back) is type(s)
        same_hits(s, back)
    # A volume read from a file travels as its path (made absolute), not its samples.
    assert len(pickle.dumps(surfaces[4])) < 1000
    monkeypatch.chdir(tmp_path)
    relative = smurf.read_volume("ball.raw", raw="21x21x21:float32:little:0.15,0.15,0.15")
    assert relative._recipe[1][0] == str(raw)
    # A mesh made from arrays travels as the arrays it holds, not the caller's, which may change.
    vv, ff = v.copy(), f.copy()
    mesh = smurf.PolySmurf(vv, ff, name="uv")
    vv *= 2.0
    same_hits(surfaces[3], pickle.loads(pickle.dumps(mesh)))
    assert "_recipe" in mesh.__dict__ and mesh._recipe[1] == ()  # the caller's arrays are not kept
    # The traversal mode travels with the mesh, from arrays and from a file alike.
    fast = smurf.PolySmurf(v, f, name="uv", robust=False)
    assert fast.robust is False and mesh.robust is True
    assert pickle.loads(pickle.dumps(fast)).robust is False
    same_hits(fast, pickle.loads(pickle.dumps(fast)))
    off = tmp_path / "uv.off"
    off.write_text("OFF\n%d %d 0\n" % (len(v), len(f)) + "".join("%r %r %r\n" % tuple(p) for p in v)
                   + "".join("3 %d %d %d\n" % tuple(t) for t in f))
    loaded = smurf.PolySmurf.load(off, robust=False)
    assert loaded.robust is False and pickle.loads(pickle.dumps(loaded)).robust is False
    # So does the BVH builder; the hits are the same, and a builder not offered is refused.
    quick = smurf.PolySmurf(v, f, name="uv", bvh="low")
    assert quick.bvh == "low" and mesh.bvh == "medium" and pickle.loads(pickle.dumps(quick)).bvh == "low"
    same_hits(mesh, quick)
    assert smurf.PolySmurf.load(off, bvh="low").bvh == "low"
    with pytest.raises(ValueError, match="bvh: 'high' is not low or medium"):
        smurf.PolySmurf(v, f, bvh="high")
    with pytest.raises(TypeError, match="cannot pickle"):
        pickle.dumps(_unrecorded())


def _unrecorded():
    s = smurf.AnaSmurf.torus(1.0, 0.25)
    del s._recipe
    return s


def test_two_python_threads_share_one_surface():
    mesh = smurf.PolySmurf(*sphere_mesh(64))
    rng = np.random.default_rng(9)
    o = rng.normal(size=(20000, 3)) * 3
    d = -o + 0.5 * rng.normal(size=(20000, 3))
    ref = mesh.first_hits(o, d, quantities=("normal", "curvature"))
    results = [None, None]

    def work(i):
        results[i] = mesh.first_hits(o, d, quantities=("normal", "curvature"))

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r in results:
        np.testing.assert_array_equal(r.t, ref.t)
        np.testing.assert_array_equal(r.k1, ref.k1)


def test_render_and_line_art(tmp_path):
    torus = smurf.AnaSmurf.torus(2.0, 0.6)
    img = smurf.render(torus, mode="shaded", size=(64, 48), view=(0, -1, -1), up=(0, 0, 1))
    assert img.shape == (48, 64, 3) and img.dtype == np.float32
    assert (img == 1.0).all(axis=2).sum() > 100  # white background around the torus
    assert (img < 0.99).any(axis=2).sum() > 300  # and the shaded torus (462 of 3072 pixels)
    smurf.write_image(img, tmp_path / "torus.png")
    assert (tmp_path / "torus.png").stat().st_size > 100
    art = smurf.line_art(torus, size=(200, 150), view=(0, -1, -1), up=(0, 0, 1), strokes=300)
    assert len(art) > 20 and "silhouette" in art.kinds and "hatching" in art.kinds
    p = art.points(0)
    assert p.ndim == 2 and p.shape[1] == 2 and ((p >= -1) & (p <= 201)).all()
    art.write_svg(tmp_path / "torus.svg")
    assert (tmp_path / "torus.svg").read_text().startswith("<?xml")
    ink = art.rasterize()
    assert ink.shape == (150, 200, 3) and ink.min() < 0.5
    with pytest.raises(ValueError, match="size"):
        smurf.render(torus, size=(0, 10))
    with pytest.raises(IndexError):
        art.points(len(art))
    # The hatching options reach the library (which checks them).
    with pytest.raises(ValueError, match="maxTurning"):
        smurf.line_art(torus, size=(64, 48), strokes=10, max_turning=0.0)
    with pytest.raises(ValueError, match="fieldScale"):
        smurf.line_art(torus, size=(64, 48), strokes=10, field_scale=float("nan"))
    with pytest.raises(ValueError, match="minAnisotropy"):
        smurf.line_art(torus, size=(64, 48), strokes=10, min_anisotropy=1.5)
    with pytest.raises(ValueError, match="drawSmoothing"):
        smurf.line_art(torus, size=(64, 48), strokes=10, draw_smoothing=-2)
    # The torus's silhouettes seen from here are loops: all of them are shorter than 10^4 px.
    assert "silhouette" not in smurf.line_art(torus, size=(200, 150), view=(0, -1, -1), up=(0, 0, 1), strokes=300,
                                              min_loop=1e4).kinds
    with pytest.raises(ValueError, match="minLoopLength"):
        smurf.line_art(torus, size=(64, 48), strokes=10, min_loop=-1.0)
    # Tone-driven hatching: every hatching stroke at least 12 px long (its minimum), none
    # with tone matching asked for as well.
    toned = smurf.line_art(torus, size=(200, 150), view=(0, -1, -1), up=(0, 0, 1), tone=True, light=(-1, 1, 1))
    lengths = [np.linalg.norm(np.diff(toned.points(i), axis=0), axis=1).sum()
               for i in range(len(toned)) if toned.kinds[i] == "hatching"]
    assert len(lengths) > 10 and min(lengths) >= 12.0
    # The tone error of the drawing against its own target (ToneError.* checks the numbers
    # against a closed form); the torus covers 3 whole tiles of this small picture.
    err = toned.tone_error()
    assert err["tiles"] >= 1 and 0.0 <= err["mean_absolute"] < 0.15 and abs(err["bias"]) <= err["mean_absolute"]
    with pytest.raises(ValueError, match="minSpacing"):
        smurf.line_art(torus, size=(64, 48), tone=True, spacing=(0.5, 24))
    denser = smurf.line_art(torus, size=(200, 150), view=(0, -1, -1), up=(0, 0, 1), tone=True, light=(-1, 1, 1),
                            spacing=(3, 24), tone_curve=(0.05, 0.8))
    assert len(denser) > len(toned)  # more ink asked for: more strokes
    # The other principal direction reaches the library (EvenTone.EachLayerFollowsItsPrincipalDirection
    # checks the directions themselves).
    across = smurf.line_art(torus, size=(200, 150), view=(0, -1, -1), up=(0, 0, 1), tone=True, light=(-1, 1, 1),
                            tone_direction="max")
    assert [across.points(i).tolist() for i in range(len(across))] != [toned.points(i).tolist() for i in range(len(toned))]
    with pytest.raises(ValueError, match="tone_direction"):
        smurf.line_art(torus, size=(64, 48), tone=True, tone_direction="diagonal")
    with pytest.raises(ValueError, match="tone_matching"):
        smurf.line_art(torus, size=(64, 48), tone=True, tone_matching=True)
    assert len(smurf.line_art(torus, size=(64, 48), strokes=50, tone_matching=True)) > 0
    # Suggestive contours on a mesh torus seen obliquely (none without the option).
    nu, nv = 128, 64
    u, v = np.meshgrid(np.arange(nu) * 2 * np.pi / nu, np.arange(nv) * 2 * np.pi / nv, indexing="ij")
    vertices = np.stack([(2 + np.cos(v)) * np.cos(u), (2 + np.cos(v)) * np.sin(u), np.sin(v)], axis=-1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
    a, b, c, d = i * nv + j, ((i + 1) % nu) * nv + j, ((i + 1) % nu) * nv + (j + 1) % nv, i * nv + (j + 1) % nv
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    mesh = smurf.PolySmurf(vertices, faces, name="torus")
    view = dict(size=(200, 150), view=(0.3, -1, -0.7), up=(0, 0, 1), strokes=0)
    assert "suggestive" in smurf.line_art(mesh, suggestive=True, **view).kinds
    assert "suggestive" not in smurf.line_art(mesh, **view).kinds
    assert "silhouette" in smurf.line_art(mesh, smooth_silhouettes=False, **view).kinds
