"""LAPACK routines called straight from kernels, through numba's helper library (scipy's LAPACK).

numba's np.linalg wraps each LAPACK call in input checks and array copies whose compilation, on
a first run (an empty numba cache), costs seconds: one of lstsq's error paths formats array
shapes into a message, alone about 2 s.  The kernels here hand the same routine the same
arguments, so their results are np.linalg's bit for bit (tests/landscape/optimisation/
test_lapack.py and test_minimize.py compare them).  The helper names are numba's, not public
API: should a numba release rename one, the kernels calling it fail to compile, loudly, and
those tests fail.
"""
from __future__ import annotations

import numpy as np
from numba import njit, types

# dsyevd, what np.linalg.eigh calls.  Arguments: kind 'd', jobz 'V', uplo 'L', n, a (n x n,
# Fortran order; the eigenvectors on return), lda, w (n,); returns LAPACK's info
dsyevd = types.ExternalFunction("numba_ez_xxxevd", types.intc(
    types.char, types.char, types.char, types.intp, types.CPointer(types.float64), types.intp,
    types.CPointer(types.float64)))

# dgelsd, what np.linalg.lstsq calls.  Arguments: kind 'd', m, n, nrhs, a (m x n, Fortran order;
# destroyed), lda, b (max(m, n) x nrhs, Fortran order; the solution on return), ldb, s (min(m, n),
# the singular values), rcond, rank (1, int32); returns LAPACK's info
dgelsd = types.ExternalFunction("numba_ez_gelsd", types.intc(
    types.char, types.intp, types.intp, types.intp, types.CPointer(types.float64), types.intp,
    types.CPointer(types.float64), types.intp, types.CPointer(types.float64), types.float64,
    types.CPointer(types.intc)))

# dgesdd, what np.linalg.svd calls.  Arguments: kind 'd', jobz 'A', m, n, a (m x n, Fortran order;
# destroyed), lda, s (min(m, n)), u (m x m, Fortran order), ldu, vt (n x n, Fortran order), ldvt;
# returns LAPACK's info
dgesdd = types.ExternalFunction("numba_ez_gesdd", types.intc(
    types.char, types.char, types.intp, types.intp, types.CPointer(types.float64), types.intp,
    types.CPointer(types.float64), types.CPointer(types.float64), types.intp, types.CPointer(types.float64),
    types.intp))


@njit(cache=True)
def _fortran_copy(a):
    """a (m, n) as a flat (m n,) array, column by column, for LAPACK; LinAlgError where a is not
    finite, as np.linalg raises."""
    m, n = a.shape
    out = np.empty(m * n)
    for j in range(n):
        for i in range(m):
            if not np.isfinite(a[i, j]):
                raise np.linalg.LinAlgError("LAPACK call: the matrix is not finite")
            out[i + j * m] = a[i, j]
    return out


@njit(cache=True)
def singular_values_vectors(a):
    """(s (min(m, n),) descending, Vt (n, n)) of a (m, n): np.linalg.svd(a)'s last two, bit for
    bit (dgesdd computing every singular vector, as svd does with full_matrices).  Raises
    np.linalg.LinAlgError where a is not finite or LAPACK fails."""
    m, n = a.shape
    af = _fortran_copy(a)
    s = np.empty(min(m, n))
    u = np.empty(m * m)
    vt = np.empty((n, n))          # Vt in Fortran order: Vt's transpose, row by row
    if dgesdd(100, 65, m, n, af.ctypes, m, s.ctypes, u.ctypes, m, vt.ctypes, n) != 0:
        raise np.linalg.LinAlgError("singular_values_vectors: LAPACK's dgesdd failed")
    return s, vt.T


@njit(cache=True)
def least_squares(a, b):
    """x (n,) minimising |a x - b| for a (m, n) and b (m,), the one of least norm where a is
    rank-deficient (an under-determined system): np.linalg.lstsq(a, b)[0], bit for bit (dgelsd,
    rcond -1: singular values below machine precision times the largest count as zero).
    Raises np.linalg.LinAlgError, as lstsq does, where a or b is not finite or the SVD fails."""
    m, n = a.shape
    for i in range(m):
        if not np.isfinite(b[i]):
            raise np.linalg.LinAlgError("LAPACK call: the right-hand side is not finite")
    af = _fortran_copy(a)
    rows = max(m, n)
    bx = np.empty(rows)            # b in, x out (LAPACK reads the first m)
    for i in range(rows):
        bx[i] = b[i] if i < m else 0.0
    s = np.empty(min(m, n))
    rank = np.empty(1, dtype=np.intc)
    if dgelsd(100, m, n, 1, af.ctypes, m, bx.ctypes, rows, s.ctypes, -1.0, rank.ctypes) != 0:
        raise np.linalg.LinAlgError("least_squares: LAPACK's dgelsd failed")
    x = np.empty(n)
    for j in range(n):
        x[j] = bx[j]
    return x


# what eigen_rows returns
SOLVED, NOT_FINITE, LAPACK_FAILED = 0, 1, 2


@njit(cache=True)
def eigen_rows(a, rows, w):
    """The eigenpairs of the symmetric a (n, n), from its lower triangle, as dsyevd gives them
    (np.linalg.eigh's, bit for bit), in place: w (n,) ascending, rows (n, n) with row k the k-th
    eigenvector.  Returns SOLVED, NOT_FINITE (a is not; nothing computed) or LAPACK_FAILED."""
    n = a.shape[0]
    for i in range(n):             # row k: a's column k, so that LAPACK reads a in Fortran order
        for j in range(n):
            if not np.isfinite(a[i, j]):
                return NOT_FINITE
            rows[j, i] = a[i, j]
    if dsyevd(100, 86, 76, n, rows.ctypes, n, w.ctypes) != 0:
        return LAPACK_FAILED
    return SOLVED


@njit(cache=True)
def symmetric_eigen(a):
    """(w (n,) ascending, V (n, n) with the eigenvectors as columns) of the symmetric a (n, n),
    from its lower triangle: np.linalg.eigh(a), bit for bit (dsyevd).  Raises
    np.linalg.LinAlgError, as eigh does, where a is not finite or LAPACK fails."""
    n = a.shape[0]
    rows = np.empty((n, n))
    w = np.empty(n)
    solved = eigen_rows(a, rows, w)
    if solved == NOT_FINITE:
        raise np.linalg.LinAlgError("LAPACK call: the matrix is not finite")
    if solved != SOLVED:
        raise np.linalg.LinAlgError("symmetric_eigen: LAPACK's dsyevd failed")
    return w, rows.T
