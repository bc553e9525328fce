import numpy as np
import pytest
from numba import njit

from landscape.optimisation.lapack import least_squares, singular_values_vectors, symmetric_eigen


@njit
def _numba_lstsq(a, b):
    return np.linalg.lstsq(a, b)[0]


@pytest.mark.parametrize("shape", [(10, 14), (14, 10), (12, 12), (1, 4), (3, 6)])
def test_least_squares_has_the_bits_of_numbas_lstsq(shape, rng):
    # the rigidity systems of floppy walks: fewer rows (contacts) than columns (coordinates),
    # also over-determined and square, full rank and rank-deficient
    m, n = shape
    for rank_deficient in (False, True):
        for _ in range(20):
            a = rng.normal(size=(m, n))
            if rank_deficient and m > 1:
                a[-1] = a[0] - 0.5 * a[1 % m]
            b = rng.normal(size=m)
            x = least_squares(a, b)
            assert x.shape == (n,)
            assert np.array_equal(x, _numba_lstsq(a, b))
            if not rank_deficient:     # (where it is, round-off decides which singular value counts as zero)
                assert np.allclose(x, np.linalg.lstsq(a, b, rcond=None)[0], rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_least_squares_refuses_a_system_that_is_not_finite(bad, rng):
    a, b = rng.normal(size=(3, 6)), rng.normal(size=3)
    a_bad, b_bad = a.copy(), b.copy()
    a_bad[1, 2] = bad
    b_bad[0] = bad
    for args in ((a_bad, b), (a, b_bad)):
        with pytest.raises(np.linalg.LinAlgError, match="not finite"):
            least_squares(*args)


@njit
def _numba_eigh(a):
    return np.linalg.eigh(a)


@pytest.mark.parametrize("n", [4, 6, 14, 22])
def test_symmetric_eigen_has_the_bits_of_numbas_eigh(n, rng):
    for _ in range(20):
        a = rng.normal(size=(n, n))
        a = a + a.T
        a[:3, :3] = 0.0                  # soft modes, as the rigid-body ones
        w, V = symmetric_eigen(a)
        w_ref, V_ref = _numba_eigh(a)
        assert np.array_equal(w, w_ref) and np.array_equal(V, V_ref)
        assert np.allclose(a @ V, V * w, atol=1e-10)


def test_symmetric_eigen_refuses_a_matrix_that_is_not_finite():
    a = np.eye(4)
    a[2, 1] = np.nan
    with pytest.raises(np.linalg.LinAlgError, match="not finite"):
        symmetric_eigen(a)


@njit
def _numba_svd(a):
    return np.linalg.svd(a)


@pytest.mark.parametrize("shape", [(13, 14), (14, 14), (17, 10), (4, 4)])
def test_singular_values_vectors_have_the_bits_of_numbas_svd(shape, rng):
    # the stacked rigidity and rigid-body rows of floppy_modes, one short of full rank among others
    for _ in range(20):
        a = rng.normal(size=shape)
        a[-1] = a[0] + a[1]
        s, Vt = singular_values_vectors(a)
        _, s_ref, Vt_ref = _numba_svd(a)
        assert np.array_equal(s, s_ref) and np.array_equal(Vt, Vt_ref)
        assert np.allclose(Vt @ Vt.T, np.eye(shape[1]), atol=1e-12)


def test_singular_values_vectors_refuse_a_matrix_that_is_not_finite():
    a = np.ones((3, 4))
    a[0, 3] = np.inf
    with pytest.raises(np.linalg.LinAlgError, match="not finite"):
        singular_values_vectors(a)
