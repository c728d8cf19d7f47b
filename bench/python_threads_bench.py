"""Does first_hits release the GIL? Two Python threads against one, same surface, same rays.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_threads_bench.py [mesh file]

The library's own threads are capped at one (smurf.set_num_threads(1)), so each call runs on
the calling thread alone: two Python threads can only go faster than one if the calls leave
the GIL while they work. Prints rays per second for one thread and for two (each thread
casting the full set), and their ratio; the best of five runs of each, alternating.
"""

import sys
import threading
import time

import numpy as np

import smurf


def main():
    if len(sys.argv) > 1:
        surface = smurf.PolySmurf.load(sys.argv[1])
        label = sys.argv[1]
    else:
        surface = smurf.AnaSmurf.torus(2.0, 0.5)
        label = "analytic torus"
    rng = np.random.default_rng(1)
    n = 100000 if len(sys.argv) > 1 else 30000
    lo, hi = surface.bounds
    centre, size = 0.5 * (lo + hi), np.linalg.norm(hi - lo)
    o = centre + size * rng.normal(size=(n, 3))
    d = centre + 0.3 * size * rng.normal(size=(n, 3)) - o
    smurf.set_num_threads(1)

    def run(threads):
        workers = [threading.Thread(target=surface.first_hits, args=(o, d), kwargs={"quantities": "normal"})
                   for _ in range(threads)]
        t0 = time.perf_counter()
        for w in workers:
            w.start()
        for w in workers:
            w.join()
        return threads * n / (time.perf_counter() - t0)

    best = {1: 0.0, 2: 0.0}
    for _ in range(5):
        for threads in (1, 2):
            best[threads] = max(best[threads], run(threads))
    print(f"{label}, {n} rays, first hits with normals, library threads capped at 1:")
    print(f"  1 Python thread : {best[1]:12.0f} rays/s")
    print(f"  2 Python threads: {best[2]:12.0f} rays/s   ratio {best[2] / best[1]:.2f}")


if __name__ == "__main__":
    main()
