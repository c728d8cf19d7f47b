"""Every hit of a ray through stacked iso-surfaces of one volume.

    python3 stacked_iso_hits.py [volume.nrrd ISO ISO ...]

Without arguments the volume is a sampled field f = |x| (the distance to the centre) on a
64^3 grid, and the iso-surfaces f = 0.4, 0.6, 0.8 are nested spheres: a ray through the
centre meets each twice, at distances the script checks. With a file it prints the hits of a
ray along the volume's x axis through its centre.
"""

import sys

import numpy as np

import smurf


def main():
    if len(sys.argv) > 2:
        volume = smurf.read_volume(sys.argv[1])
        isos = [float(x) for x in sys.argv[2:]]
        radii = None
    else:
        n, h = 64, 2.0 / 63
        ax = -1.0 + h * np.arange(n)
        z, y, x = np.meshgrid(ax, ax, ax, indexing="ij")  # samples are indexed [z, y, x]
        volume = smurf.Volume(np.sqrt(x * x + y * y + z * z), spacing=(h, h, h), origin=(-1, -1, -1), name="|x|")
        isos = radii = [0.4, 0.6, 0.8]
    shells = smurf.SmurfSet([smurf.IsoSmurf(volume, v, kernel="catmull-rom", orientation="level-set") for v in isos],
                            ids=[f"f = {v:g}" for v in isos])
    lo, hi = volume.bounds
    centre = 0.5 * (lo + hi)
    origin = np.array([lo[0] - 0.1 * (hi[0] - lo[0]), centre[1], centre[2]])
    lists = shells.hit_lists(origin, np.array([1.0, 0.0, 0.0]), quantities=("normal", "curvature"))
    print(f"{lists.counts[0]} hits along the ray from {origin}:")
    for k in range(lists.counts[0]):
        member = int(lists.member[k])
        print(f"  t = {lists.t[k]:8.5f}  {shells.ids[member]:<9} normal {np.round(lists.normal[k], 4)}"
              f"  k1 = {lists.k1[k]:7.4f}")
    if radii:
        expected = sorted([-r for r in radii] + radii)
        got = lists.position[:, 0]
        err = np.abs(got - expected).max()
        print(f"largest distance from the exact crossings: {err:.2e}")
        assert lists.counts[0] == 6 and err < 1e-3, "hits do not match the nested spheres"


if __name__ == "__main__":
    main()
