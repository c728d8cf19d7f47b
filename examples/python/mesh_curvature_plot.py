"""Per-vertex curvature of a mesh, plotted with matplotlib.

    python3 mesh_curvature_plot.py [mesh.ply|.off|.obj|.stl] [-o curvature.png]

Without a mesh file it uses a torus mesh made here from arrays, whose principal curvatures
are known: k1 = 1/r around the tube and k2 = cos v / (R + r cos v) along it; the plot shows
the estimate against them. With a file (for example data/meshes/armadillo.off) it shows
the histograms of k1 and k2 and the vertices coloured by mean curvature.
"""

import argparse

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import smurf  # noqa: E402


def torus_mesh(R=2.0, r=0.6, nu=120, nv=48):
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, nu, endpoint=False), np.linspace(0, 2 * np.pi, nv, endpoint=False),
                       indexing="ij")
    rho = R + r * np.cos(v)
    verts = np.stack([rho * np.cos(u), rho * np.sin(u), r * np.sin(v)], axis=-1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
    a, b = i * nv + j, ((i + 1) % nu) * nv + j
    c, d = i * nv + (j + 1) % nv, ((i + 1) % nu) * nv + (j + 1) % nv
    faces = np.concatenate([np.stack([a, b, d], -1).reshape(-1, 3), np.stack([a, d, c], -1).reshape(-1, 3)])
    return verts, faces


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mesh", nargs="?", help="a mesh file (default: a torus made from arrays)")
    parser.add_argument("-o", "--output", default="curvature.png")
    args = parser.parse_args()

    if args.mesh:
        mesh = smurf.PolySmurf.load(args.mesh)
    else:
        R, r = 2.0, 0.6
        mesh = smurf.PolySmurf(*torus_mesh(R, r), name="torus")
    k = mesh.vertex_curvature("jet")
    ok = k.defined
    print(f"{mesh.name}: {len(k.k1)} vertices, {np.count_nonzero(~ok)} undefined, "
          f"{np.count_nonzero(k.boundary)} on boundaries")

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    if args.mesh:
        lim = np.percentile(np.abs(np.concatenate([k.k1[ok], k.k2[ok]])), 98)
        bins = np.linspace(-lim, lim, 80)
        axes[0].hist(k.k1[ok], bins, alpha=0.6, label="k1 (maximum)")
        axes[0].hist(k.k2[ok], bins, alpha=0.6, label="k2 (minimum)")
        axes[0].set_xlabel("principal curvature")
        axes[0].legend()
        v = mesh.vertices
        mean = 0.5 * (k.k1 + k.k2)
        sc = axes[1].scatter(v[ok, 0], v[ok, 1], c=mean[ok], s=0.5, cmap="coolwarm", vmin=-lim, vmax=lim)
        axes[1].set_aspect("equal")
        fig.colorbar(sc, ax=axes[1], label="mean curvature")
    else:
        v = mesh.vertices
        cosv = (np.hypot(v[:, 0], v[:, 1]) - R) / r
        exact_k2 = cosv / (R + r * cosv)
        axes[0].plot(cosv, k.k2, ".", ms=2, label="k2, jet estimate")
        axes[0].plot(np.sort(cosv), np.sort(exact_k2), "k-", lw=1, label="k2 = cos v / (R + r cos v)")
        axes[0].axhline(1 / r, color="grey", lw=1, label="k1 = 1/r")
        axes[0].plot(cosv, k.k1, ".", ms=2, label="k1, jet estimate")
        axes[0].set_xlabel("cos v")
        axes[0].legend()
        err = max(np.abs(k.k1 - 1 / r).max(), np.abs(k.k2 - exact_k2).max())
        axes[1].hist(np.abs(k.k2 - exact_k2), 50)
        axes[1].set_xlabel("|k2 - exact|")
        print(f"largest curvature error {err:.2e} (k1 = {1 / r:.3f})")
        assert err < 0.05 * (1 / r), "the estimate is far from the closed form"
    fig.tight_layout()
    fig.savefig(args.output, dpi=100)
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
