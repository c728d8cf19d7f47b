"""A turntable of a surface rendered over a Dask cluster, one frame per task.

    python3 dask_frames.py [-o frames] [--frames 12] [--size 320x240] [--mesh FILE]
                           [--scheduler tcp://HOST:8786]

Without --scheduler a LocalCluster of two worker processes (one thread each) runs on this
machine. With --scheduler the same script uses a running cluster (`dask scheduler` on one
machine, `dask worker tcp://HOST:8786` on each of the others): every worker needs the smurf
Python package (cmake --install puts it in lib/python3/dist-packages) and, for --mesh, the
mesh file at the same path, because surfaces travel as the recipe that rebuilds them (the
file path and options, not the triangles). Frames come back to this script as arrays and are
written here, so the workers need no shared file system.
"""

import argparse
import os

import numpy as np

import smurf


def render_frame(surface, i, frames, width, height):
    # Each worker process renders one frame at a time on one thread; the cluster spreads the
    # frames. (Without the cap, every worker would start a thread per core of its machine.)
    smurf.set_num_threads(1)
    a = 2.0 * np.pi * i / frames
    view = (-np.sin(a), np.cos(a), -0.6)  # around the z axis, looking a little down
    return i, smurf.render(surface, mode="shaded", size=(width, height), view=view, up=(0.0, 0.0, 1.0))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", default="frames", help="folder for frame_000.png, ...")
    parser.add_argument("--frames", type=int, default=12)
    parser.add_argument("--size", default="320x240")
    parser.add_argument("--mesh", help="a mesh file (default: a torus beside a sphere)")
    parser.add_argument("--scheduler", help="address of a running Dask scheduler")
    args = parser.parse_args()
    width, height = (int(x) for x in args.size.split("x"))

    from dask.distributed import Client, LocalCluster

    if args.mesh:
        surface = smurf.PolySmurf.load(os.path.abspath(args.mesh))
    else:
        surface = smurf.SmurfSet([smurf.AnaSmurf.torus(2.0, 0.6), smurf.AnaSmurf.sphere([2.0, 0.0, 1.2], 0.7)])
    cluster = None if args.scheduler else LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                                       dashboard_address=None)
    with Client(args.scheduler or cluster) as client:
        shared = client.scatter(surface, broadcast=True)  # each worker rebuilds it once
        futures = [client.submit(render_frame, shared, i, args.frames, width, height, pure=False)
                   for i in range(args.frames)]
        os.makedirs(args.output, exist_ok=True)
        images = {}
        for future in futures:
            i, image = future.result()
            images[i] = image
            smurf.write_image(image, os.path.join(args.output, f"frame_{i:03d}.png"))
    if cluster:
        cluster.close()
    print(f"wrote {len(images)} frames of {width}x{height} to {args.output}/")
    assert len(images) == args.frames
    assert not np.array_equal(images[0], images[args.frames // 4]), "the turntable does not turn"


if __name__ == "__main__":
    main()
