"""Bad arrays and bad input raise the documented exceptions; other layouts are converted."""

import numpy as np
import pytest

import smurf


@pytest.fixture(scope="module")
def torus():
    return smurf.AnaSmurf.torus(2.0, 0.5)


def test_wrong_shapes_are_value_errors(torus):
    with pytest.raises(ValueError, match=r"origins: expected an \(N, 3\) array, got shape \(4, 2\)"):
        torus.first_hits(np.zeros((4, 2)), np.ones((4, 3)))
    with pytest.raises(ValueError, match=r"directions: expected an \(N, 3\) array"):
        torus.hit_lists(np.zeros((4, 3)), np.ones((4, 3, 1)))
    with pytest.raises(ValueError, match="4 and 5 rows"):
        torus.first_hits(np.zeros((4, 3)), np.ones((5, 3)))


def test_wrong_dtypes_are_type_errors(torus):
    for bad in (np.array([["a", "b", "c"]]), np.ones((2, 3), dtype=complex), np.ones((2, 3), dtype=bool),
                np.array([[object(), 1, 2]], dtype=object)):
        with pytest.raises(TypeError, match="origins"):
            torus.first_hits(bad, np.ones((len(bad), 3)))


def test_nan_and_zero_rays_are_value_errors(torus):
    with pytest.raises(ValueError, match=r"origins\[1\] is not finite"):
        torus.first_hits([[-5.0, 0, 0], [np.nan, 0, 0]], [1.0, 0, 0])
    with pytest.raises(ValueError, match=r"directions\[0\] is zero"):
        torus.first_hits([[-5.0, 0, 0]], [0.0, 0, 0])
    with pytest.raises(ValueError, match="t_min < t_max"):
        torus.first_hits([[-5.0, 0, 0]], [1.0, 0, 0], t_min=2.0, t_max=1.0)
    with pytest.raises(ValueError, match="unknown 'colour'"):
        torus.first_hits([[-5.0, 0, 0]], [1.0, 0, 0], quantities=("normal", "colour"))


def test_other_layouts_and_integer_arrays_give_the_same_answers(torus):
    rng = np.random.default_rng(7)
    o = rng.normal(size=(300, 3)) * 3
    d = -o + rng.normal(size=(300, 3))
    ref = torus.first_hits(o, d, quantities=("normal",))
    fortran = torus.first_hits(np.asfortranarray(o), np.asfortranarray(d), quantities=("normal",))
    strided = torus.first_hits(np.repeat(o, 2, axis=0)[::2], np.repeat(d, 2, axis=0)[::2], quantities=("normal",))
    as32 = torus.first_hits(o.astype(np.float32).astype(np.float64), d.astype(np.float32), quantities="normal")
    for other in (fortran, strided):
        np.testing.assert_array_equal(other.t, ref.t)
        np.testing.assert_array_equal(other.normal, ref.normal)
    assert as32.hit.sum() > 50
    ints = torus.first_hits(np.array([[-5, 0, 0]]), np.array([[1, 0, 0]]))
    assert ints.t[0] == torus.first_hits(np.array([[-5.0, 0, 0]]), np.array([[1.0, 0, 0]])).t[0]
    assert abs(ints.t[0] - 2.5) < 1e-12


def test_library_errors_arrive_as_smurf_exceptions(tmp_path):
    with pytest.raises(smurf.InvalidArgument, match="unknown surface 'klein'"):
        smurf.AnaSmurf.builtin("klein")
    assert issubclass(smurf.InvalidArgument, smurf.Error) and issubclass(smurf.InvalidArgument, ValueError)
    missing = tmp_path / "missing.nrrd"
    with pytest.raises(smurf.FileError, match="missing.nrrd") as e:
        smurf.read_volume(missing)
    assert isinstance(e.value, OSError) and isinstance(e.value, smurf.Error)
    bad = tmp_path / "bad.off"
    bad.write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")
    with pytest.raises(smurf.FileError, match="bad.off"):
        smurf.PolySmurf.load(bad)
    with pytest.raises(ValueError, match=r"faces\[0\]: vertex index 3 out of range"):
        smurf.PolySmurf(np.eye(3), np.array([[0, 1, 3]]))
    with pytest.raises(TypeError, match="faces"):
        smurf.PolySmurf(np.eye(3), np.array([[0.0, 1.0, 2.0]]))
    with pytest.raises(ValueError, match="samples: expected a 3-D array"):
        smurf.Volume(np.zeros((4, 4)))
    with pytest.raises(smurf.InvalidArgument, match="kernel"):
        smurf.IsoSmurf(smurf.Volume(np.zeros((4, 4, 4))), 0.5, kernel="quintic")


def test_threads_cap():
    smurf.set_num_threads(1)
    assert smurf.get_num_threads() == 1
    smurf.set_num_threads(0)
    assert smurf.get_num_threads() == 0
    with pytest.raises(smurf.InvalidArgument):
        smurf.set_num_threads(-2)
