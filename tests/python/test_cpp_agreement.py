"""Hit lists through Python are the C++ library's, bit for bit (reference_hits.cpp)."""

import os
import subprocess

import numpy as np
import pytest

import smurf

REFERENCE = os.environ.get("SMURF_REFERENCE_HITS")


def cpp_hit_lists(kind, o, d):
    text = "".join(" ".join(float(x).hex() for x in (*a, *b)) + "\n" for a, b in zip(o, d))
    out = subprocess.run([REFERENCE, kind], input=text, capture_output=True, text=True, check=True).stdout
    lists = []
    for line in out.splitlines():
        f = line.split()
        n = int(f[0])
        lists.append(([float.fromhex(f[1 + 2 * k]) for k in range(n)], [int(f[2 + 2 * k]) for k in range(n)]))
    return lists


def icosphere():
    out = subprocess.run([REFERENCE, "icosphere-mesh"], capture_output=True, text=True, check=True).stdout.split("\n")
    nv, nf = map(int, out[0].split())
    v = np.array([[float.fromhex(x) for x in line.split()] for line in out[1:1 + nv]])
    f = np.array([[int(x) for x in line.split()] for line in out[1 + nv:1 + nv + nf]])
    return smurf.PolySmurf(v, f, name="icosphere")


def iso_sphere():
    ax = -2.0 + 0.25 * np.arange(17)
    z, y, x = np.meshgrid(ax, ax, ax, indexing="ij")
    return smurf.IsoSmurf(smurf.Volume(x * x + y * y + z * z, spacing=(0.25,) * 3, origin=(-2.0,) * 3), 1.0,
                          kernel="catmull-rom")


@pytest.mark.skipif(not REFERENCE, reason="SMURF_REFERENCE_HITS is not set (ctest sets it)")
@pytest.mark.parametrize("kind", ["torus", "icosphere", "iso"])
def test_hit_lists_match_the_cpp_library_bit_for_bit(kind):
    surface = {"torus": lambda: smurf.AnaSmurf.torus(2.0, 0.5), "icosphere": icosphere, "iso": iso_sphere}[kind]()
    rng = np.random.default_rng(5)
    o = rng.normal(size=(600, 3))
    o *= 4.0 / np.linalg.norm(o, axis=1, keepdims=True)
    d = 0.8 * rng.normal(size=(600, 3)) - o
    expected = cpp_hit_lists(kind, o, d)
    got = surface.hit_lists(o, d)
    assert sum(len(t) for t, _ in expected) > 300
    for i, (t, member) in enumerate(expected):
        assert got.t[got.of(i)].tolist() == t, i  # exact equality: the same doubles
        assert got.member[got.of(i)].tolist() == member, i
