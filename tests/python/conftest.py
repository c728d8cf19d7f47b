"""Shared helpers of the Python module's tests (run by ctest: PYTHONPATH=build/python)."""

import os
import pathlib

import pytest


def data_dir():
    return pathlib.Path(os.environ.get("SMURF_DATA_DIR", "../shared/data"))


def require_data(relative):
    """The dataset's path; skips when the data folder is absent outside CI, fails in CI."""
    path = data_dir() / relative
    if not path.exists():
        if os.environ.get("CI") == "true" or data_dir().exists():
            pytest.fail(f"missing dataset {path}")
        pytest.skip(f"dataset folder {data_dir()} is absent")
    return path


def sphere_mesh(n=48, radius=1.0):
    """A UV sphere: (V, 3) vertices and (F, 3) faces, outward winding."""
    import numpy as np

    verts = [(0.0, 0.0, radius)]
    for i in range(1, n):
        th = np.pi * i / n
        for j in range(2 * n):
            ph = np.pi * j / n
            verts.append((radius * np.sin(th) * np.cos(ph), radius * np.sin(th) * np.sin(ph), radius * np.cos(th)))
    verts.append((0.0, 0.0, -radius))
    ring = lambda i, j: 1 + (i - 1) * 2 * n + (j % (2 * n))  # noqa: E731
    faces = []
    for j in range(2 * n):
        faces.append((0, ring(1, j), ring(1, j + 1)))
    for i in range(1, n - 1):
        for j in range(2 * n):
            a, b, c, d = ring(i, j), ring(i, j + 1), ring(i + 1, j), ring(i + 1, j + 1)
            faces += [(a, c, d), (a, d, b)]
    last = len(verts) - 1
    for j in range(2 * n):
        faces.append((last, ring(n - 1, j + 1), ring(n - 1, j)))
    return np.array(verts), np.array(faces)
