"""smurf: one interface to every kind of surface.

Where does a ray meet the surface (every hit, sorted), what is the normal there, what is the
curvature: for analytic surfaces (AnaSmurf), iso-surfaces of volumes (IsoSmurf), triangle
meshes (PolySmurf), stream surfaces of flows (StreamSmurf) and sets of them (SmurfSet).
Every call takes and returns NumPy arrays (float64 unless it says otherwise); long calls
release the GIL and run on the library's worker threads (see set_num_threads).

    import numpy as np, smurf
    torus = smurf.AnaSmurf.torus(2.0, 0.5)
    hits = torus.first_hits(np.array([[-5.0, 0, 0]]), np.array([[1.0, 0, 0]]),
                            quantities=("normal", "curvature"))
    hits.t, hits.normal, hits.k1, hits.k2

Surfaces pickle as the recipe that rebuilds them (a file path and its options, or the arrays
they were made from), so they can be sent to other processes (multiprocessing, Dask).
"""

import functools as _functools
import os as _os

import numpy as _np

from . import _smurf
from ._smurf import (  # noqa: F401  (the public names)
    AnaSmurf,
    Error,
    FileError,
    InvalidArgument,
    IsoSmurf,
    LineArt,
    NumericalError,
    PolySmurf,
    Smurf,
    SmurfSet,
    StreamSmurf,
    VectorField,
    Volume,
    export_surface,
    get_num_threads,
    line_art,
    read_vector_field,
    read_volume,
    render,
    set_num_threads,
    vdb_supported,
    write_image,
    write_volume,
)

__all__ = [
    "AnaSmurf", "Error", "FileError", "FirstHits", "HitLists", "InvalidArgument", "IsoSmurf",
    "LineArt", "NumericalError", "PolySmurf", "Smurf", "SmurfSet", "StreamSmurf",
    "VectorField", "VertexCurvature", "Volume", "export_surface", "get_num_threads", "line_art",
    "read_vector_field", "read_volume", "render", "set_num_threads", "vdb_supported", "write_image", "write_volume",
]


class _Arrays:
    """Named arrays of a query's result (attributes; `keys()` lists them)."""

    def __init__(self, arrays):
        self.__dict__.update(arrays)

    def keys(self):
        return sorted(self.__dict__)

    def __repr__(self):
        parts = ", ".join(f"{k}{getattr(v, 'shape', '')}" for k, v in sorted(self.__dict__.items()))
        return f"<smurf.{type(self).__name__}: {parts}>"


class FirstHits(_Arrays):
    """The first hit of each of N rays.

    hit (N,) bool; t (N,) with inf where a ray misses; member (N,) int64: the SmurfSet member
    hit (0 for other surfaces, -1 where a ray misses). With the quantities asked for:
    position, normal (N, 3); k1, k2 (N,) the maximum and minimum principal curvature;
    dir1, dir2 (N, 3) their unit directions; umbilic (N,) bool, where the directions are
    arbitrary. NaN where a ray misses or the quantity is undefined there.
    """


class HitLists(_Arrays):
    """Every hit of each of N rays, sorted by t along each ray, as ragged arrays.

    offsets (N + 1,) int64: ray i's hits are rows offsets[i]:offsets[i + 1] of t, member and
    the per-hit quantities asked for (position, normal, k1, k2, dir1, dir2, umbilic; as in
    FirstHits). `counts` gives the number of hits of each ray, `of(i)` ray i's slice.
    """

    @property
    def counts(self):
        return self.offsets[1:] - self.offsets[:-1]

    def of(self, i):
        return slice(int(self.offsets[i]), int(self.offsets[i + 1]))


class VertexCurvature(_Arrays):
    """Per-vertex curvature of a mesh.

    k1, k2 (V,): principal curvatures (k1 >= k2); dir1, dir2 (V, 3) their directions;
    normal (V, 3) the estimator's normal; defined (V,) bool: false for isolated vertices
    (NaN there); boundary (V,) bool: on a boundary edge (a one-sided estimate); umbilic (V,);
    method: "jet", "rk" or "rusinkiewicz".
    """


_QUERY_DOC = """
origins, directions: (N, 3) arrays of float64 (other real dtypes and layouts are converted;
one (3,) row is shared by all rays). Directions need not be unit length: t is in units of
each ray's direction. t_min, t_max: the open interval of t where hits count.
quantities: "position", "normal", "curvature" (one name or a sequence; curvature brings the
normal, the normal the position); t, hit and member always come. Raises ValueError (smurf.InvalidArgument for the library's own checks) for a
bad shape, a non-finite or zero ray, TypeError for arrays that are not real numbers.
Releases the GIL and runs on the library's worker threads (set_num_threads caps them).
"""


def _first_hits(self, origins, directions, quantities=("position", "normal"), t_min=0.0, t_max=float("inf")):
    return FirstHits(self._first_hits(origins, directions, quantities, t_min, t_max))


def _hit_lists(self, origins, directions, quantities=(), t_min=0.0, t_max=float("inf")):
    return HitLists(self._hit_lists(origins, directions, quantities, t_min, t_max))


def _vertex_curvature(self, method="jet"):
    return VertexCurvature(self._vertex_curvature(method))


_first_hits.__doc__ = "The first hit of each ray: a FirstHits.\n" + _QUERY_DOC
_hit_lists.__doc__ = "Every hit of each ray, sorted by t: a HitLists.\n" + _QUERY_DOC
_vertex_curvature.__doc__ = (
    'Per-vertex principal curvatures and directions: a VertexCurvature.\n\n'
    'method: "jet" (osculating jets, the default), "rk" (Rossl & Kobbelt) or "rusinkiewicz".\n'
    'The mesh\'s own method is estimated once and kept; others are estimated on each call.')
Smurf.first_hits = _first_hits
Smurf.hit_lists = _hit_lists
PolySmurf.vertex_curvature = _vertex_curvature


# --- pickling: a surface, a volume or a flow travels as the recipe that rebuilds it --------

def _resolve(name):
    target = globals()[name.split(".")[0]]
    for part in name.split(".")[1:]:
        target = getattr(target, part)
    return target


def _rebuild(name, args, kwargs):
    return _resolve(name)(*args, **kwargs)


def _reduce(self):
    recipe = getattr(self, "_recipe", None)
    if recipe is None:
        raise TypeError(f"cannot pickle {self!r}: it was not made by a smurf factory or constructor")
    name, args, kwargs = recipe
    # Made from arrays: the arrays the object holds now (the caller's may have changed since,
    # and keeping them for a pickle that may never come would double the memory).
    if name == "PolySmurf":
        args, kwargs = (_np.array(self.vertices), self.faces), {"name": self.name, "robust": self.robust, "bvh": self.bvh}
    elif name == "Volume":
        args = (_np.array(self.samples),)
        kwargs = {"spacing": self.spacing, "origin": self.origin, "direction": self.direction, "name": self.name}
    return (_rebuild, (name, args, kwargs))


def _absolute(args):
    """The first argument, a file path, made absolute: a worker may run in another folder."""
    if args and isinstance(args[0], (str, _os.PathLike)):
        return (_os.path.abspath(_os.fspath(args[0])),) + tuple(args[1:])
    return args


def _recorded_factory(owner, attribute, name, paths=False):
    factory = getattr(owner, attribute)

    @_functools.wraps(factory)
    def make(*args, **kwargs):
        if paths:
            args = _absolute(args)
            if "q" in kwargs:  # read_vector_field's PLOT3D Q file
                kwargs = dict(kwargs, q=_absolute((kwargs["q"],))[0])
        made = factory(*args, **kwargs)
        made._recipe = (name, args, kwargs)
        return made

    return make


def _recorded_init(cls, name, kept=lambda args, kwargs: (args, kwargs)):
    init = cls.__init__

    @_functools.wraps(init)
    def __init__(self, *args, **kwargs):
        init(self, *args, **kwargs)
        self._recipe = (name, *kept(args, kwargs))

    cls.__init__ = __init__


def _nothing(args, kwargs):
    return (), {}  # rebuilt from the object's own arrays (see _reduce)


def _seed_copied(args, kwargs):
    args = list(args)
    if len(args) > 1:
        args[1] = _np.array(args[1], dtype=float)
    if "seed" in kwargs:
        kwargs = dict(kwargs, seed=_np.array(kwargs["seed"], dtype=float))
    return tuple(args), kwargs


for _cls in (Smurf, Volume, VectorField):
    _cls.__reduce__ = _reduce
_recorded_init(PolySmurf, "PolySmurf", _nothing)
_recorded_init(Volume, "Volume", _nothing)
_recorded_init(IsoSmurf, "IsoSmurf")
_recorded_init(StreamSmurf, "StreamSmurf", _seed_copied)
_recorded_init(SmurfSet, "SmurfSet", lambda args, kwargs: (tuple(list(a) if isinstance(a, list) else a for a in args), kwargs))
for _owner, _attribute, _name in ((AnaSmurf, "sphere", "AnaSmurf.sphere"), (AnaSmurf, "torus", "AnaSmurf.torus"),
                                  (AnaSmurf, "ellipsoid", "AnaSmurf.ellipsoid"),
                                  (AnaSmurf, "builtin", "AnaSmurf.builtin"),
                                  (VectorField, "builtin", "VectorField.builtin")):
    setattr(_owner, _attribute, staticmethod(_recorded_factory(_owner, _attribute, _name)))
PolySmurf.load = staticmethod(_recorded_factory(PolySmurf, "load", "PolySmurf.load", paths=True))
read_volume = _recorded_factory(_smurf, "read_volume", "read_volume", paths=True)
read_vector_field = _recorded_factory(_smurf, "read_vector_field", "read_vector_field", paths=True)
del _owner, _attribute, _name
