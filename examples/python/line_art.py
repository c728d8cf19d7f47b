"""Pen-and-ink line art of a surface, written as SVG and PNG.

    python3 line_art.py [mesh file] [-o torus]

Without a mesh: an analytic torus, seen from above at an angle.
"""

import argparse

import numpy as np

import smurf


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mesh", nargs="?")
    parser.add_argument("-o", "--output", default="lineart", help="output name without extension")
    parser.add_argument("--strokes", type=int, default=3000)
    args = parser.parse_args()

    surface = smurf.PolySmurf.load(args.mesh) if args.mesh else smurf.AnaSmurf.torus(2.0, 0.7)
    view, up = ((0.0, 0.0, -1.0), (0.0, 1.0, 0.0)) if args.mesh else ((0.0, -1.0, -1.2), (0.0, 0.0, 1.0))
    art = smurf.line_art(surface, size=(600, 450), view=view, up=up, strokes=args.strokes, tone=True,
                         light=(-1.0, 1.0, 1.0))
    kinds = np.array(art.kinds)
    print(f"{len(art)} strokes: {np.count_nonzero(kinds == 'hatching')} hatching, "
          f"{np.count_nonzero(kinds == 'silhouette')} silhouette, {np.count_nonzero(kinds == 'boundary')} boundary")
    err = art.tone_error()
    print(f"tone error {err['mean_absolute']:.3f}, bias {err['bias']:+.3f} over {err['tiles']} tiles of 16 x 16 px")
    art.write_svg(args.output + ".svg")
    smurf.write_image(art.rasterize(), args.output + ".png")
    print(f"wrote {args.output}.svg and {args.output}.png")
    assert np.count_nonzero(kinds == "hatching") > 50 and np.count_nonzero(kinds == "silhouette") > 0


if __name__ == "__main__":
    main()
