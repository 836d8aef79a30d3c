"""Regularised least-squares SH fit: a third estimator beside IPI and the GP.

For samples ``t_j = f(x_j)`` with quadrature weights ``w_j`` (default the
equal-area ``4 pi / n`` of a Fibonacci set) the degree-``L`` fit is the ridge
solution

    c_L = argmin_c  sum_j w_j (b_L(x_j)^T c - t_j)^2 + lam |c|^2
        = (B_L^T W B_L + lam I)^-1 B_L^T W t,

``B_L`` the ``(n, (L+1)^2)`` basis matrix of :func:`gpcore.sh.real_sh`.
With these weights ``B^T W B`` tends to the identity for a well-spread set, so
``lam`` is dimensionless (relative to the unit-norm orthonormal basis) and
``lam -> 0`` with ``n >> (L+1)^2`` gives back IPI; for ``(L+1)^2 > n`` the
problem is under-determined and ``lam`` selects the small-norm solution.

Unlike IPI and the GP, ``c_L`` is not a prefix of ``c_{L+1}``. All degrees
still come from one factorisation: ``A_L = B_L^T W B_L + lam I`` is the leading
block of ``A = A_lmax``, so with ``A = C C^T`` (lower ``C``) and ``S = C^-1``
(lower), ``A_L^-1 = S_L^T S_L`` with ``S_L`` the leading block of ``S``, and
``y = S B^T W t`` has the prefix property. Hence

    c_L = S_L^T y_L = c_{L-1} + S[band_L, :M_L]^T y[band_L]

(``c_{L-1}`` padded with zeros), ``O(M_L (2L+1))`` per degree and data column
(:func:`nested_lsq_errors`). Where a symmetry of the sample set makes ``A``
block diagonal over classes of coefficients (each class holding whole
degrees' worth of its members in degree order), each block is factorised on
its own, the same way, and the classes' squared errors add. Where the set is
moreover paired by the half turn whose signs label the classes (a Fibonacci
set in its axis frame), each pair enters ``A`` and ``B^T W t`` through its
first point (``half_turn``): half the basis values and products.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
import scipy.linalg.lapack

from . import sh
from .half_turn import SYMMETRY_TOLERANCE, parity
from ._checks import check_integer, check_nonnegative, check_unit_vectors, check_values, check_weights
from .linalg import guarded_cholesky

__all__ = ["lsq_coefficients", "nested_lsq_errors", "normal_matrix"]


def _check_inputs(dirs, values, lmax, regularization, weights):
    X = check_unit_vectors(dirs, "dirs", nonempty=True)
    t = check_values(values, len(X), "values")
    lmax = check_integer(lmax, "lmax")
    lam = check_nonnegative(regularization, "regularization")
    w = check_weights(weights, len(X), positive=True)
    return X, t, lmax, lam, w


def normal_matrix(B, weights, regularization) -> np.ndarray:
    """``A = B^T W B + lam I`` (symmetric ``(M, M)``) from the basis matrix ``B`` (n, M)."""
    return _gram(B * np.sqrt(weights)[:, None], regularization)


def _gram(Bw, regularization) -> np.ndarray:
    """``Bw^T Bw + lam I`` for the weighted basis ``Bw = W^(1/2) B``."""
    A = Bw.T @ Bw
    A.flat[:: A.shape[0] + 1] += regularization
    return A


def _normal_factor(X, lmax, lam, w):
    """Basis ``B`` at ``X`` and the guarded Cholesky factor ``C`` of ``A = B^T W B + lam I``."""
    B = sh.real_sh(lmax, X)
    return B, _factor(normal_matrix(B, w, lam), f"lmax={lmax}, lam={lam:g}, n={len(X)}")


def _factor(A, where):
    return guarded_cholesky(A, context=f"least-squares SH normal matrix, {where}")


def _inverse(fact, where) -> np.ndarray:
    """The inverse Cholesky factor ``S = C^-1`` (lower triangular) of a factorisation ``C C^T``."""
    # fact.L has a zero upper triangle, which dtrtri leaves alone
    S, info = scipy.linalg.lapack.dtrtri(fact.L, lower=1, overwrite_c=1)
    if info != 0:
        raise np.linalg.LinAlgError(f"triangular inverse failed (info={info}), {where}")
    return S


def lsq_coefficients(dirs, values, lmax, regularization, weights=None) -> np.ndarray:
    """Ridge least-squares coefficients ``c_L`` of degree ``lmax`` (module docstring).

    ``values`` ``(n,)`` gives ``(M,)``; ``(n, k)`` gives ``(M, k)``. Solved by a
    guarded Cholesky of the normal matrix.
    """
    X, t, lmax, lam, w = _check_inputs(dirs, values, lmax, regularization, weights)
    B, fact = _normal_factor(X, lmax, lam, w)
    rhs = B.T @ (t * (w if t.ndim == 1 else w[:, None]))
    return fact.solve(rhs)


def nested_lsq_errors(dirs, values, lmax, regularization, reference, weights=None, classes=None,
                      half_turn=False) -> np.ndarray:
    """Squared errors ``|c_L - r_L|^2`` of the degree-``L`` fit for every ``L = 0 .. lmax``.

    ``reference`` holds the coefficients ``r`` to compare with, shape
    ``((lmax + 1)^2,)`` (one for all columns) or ``((lmax + 1)^2, k)`` (one per
    column of ``values``); only its first ``(L + 1)^2`` entries enter degree
    ``L``. One factorisation serves every degree (module docstring). Returns
    ``(lmax + 1,)`` or ``(lmax + 1, k)``.

    ``classes`` (optional, one label per coefficient) declares coefficients of
    different labels uncoupled: the blocks of ``A`` between them are taken as
    zero, so each label's block is factorised on its own and the errors add.
    That holds when the sample set has a symmetry under which each label is an
    eigenspace of the basis, e.g. :func:`gpcore.half_turn.parity` in a
    Fibonacci set's axis frame, where the dropped blocks hold only the set's
    ~1e-12 asymmetry (an approximation at that level, not rounding).

    ``half_turn=True`` declares the set paired by the half turn about +x,
    ``x_(n-1-i) = (x, -y, -z)_i`` (the middle point of odd ``n`` on the axis), with
    equal weights in each pair: a Fibonacci set in the frame of its axis
    (:func:`gpcore.half_turn.axis_azimuth`). The classes are then the signs
    ``s`` of :func:`gpcore.half_turn.parity` (``b_s(H x) = s b_s(x)``), and
    with ``h = floor(n / 2)`` each class's sums run over the first half alone,

        A_s = sum_(i<h) 2 w_i b_s(x_i) b_s(x_i)^T + w_mid b_s b_s^T + lam I,
        (B^T W t)_s = sum_(i<h) w_i b_s(x_i) (t_i + s t_(n-1-i)) + w_mid b_s t_mid,

    the same sums up to the set's asymmetry (``ValueError`` beyond
    :data:`gpcore.half_turn.SYMMETRY_TOLERANCE`, or for unequal weights in a pair).
    """
    X, t, lmax, lam, w = _check_inputs(dirs, values, lmax, regularization, weights)
    if half_turn:
        if classes is not None:
            raise ValueError("half_turn takes the classes of gpcore.half_turn.parity: give classes or half_turn")
        classes = parity(lmax)
    one = t.ndim == 1
    t2 = t[:, None] if one else t
    M = sh.n_coefficients(lmax)
    r = np.asarray(reference, dtype=np.float64)
    if r.shape not in ((M,), (M, t2.shape[1])):
        raise ValueError(f"reference must have shape ({M},) or ({M}, {t2.shape[1]}), got {r.shape}")
    if not np.isfinite(r).all():
        raise ValueError("reference must be finite")
    labels = np.zeros(M, dtype=int) if classes is None else np.asarray(classes)
    if labels.shape != (M,):
        raise ValueError(f"classes must hold one label per coefficient, shape ({M},), got {labels.shape}")
    r2 = np.broadcast_to(r[:, None] if r.ndim == 1 else r, (M, t2.shape[1]))
    Bw, z = _paired_system(X, t2, lmax, w, labels) if half_turn else _weighted_system(X, t2, lmax, w)
    degree = sh.degree_of_index(lmax)
    out = np.zeros((lmax + 1, t2.shape[1]))
    for label in np.unique(labels):
        idx = slice(None) if classes is None else np.flatnonzero(labels == label)  # no copy of B for one class
        where = f"lmax={lmax}, lam={lam:g}, n={len(X)}" + ("" if classes is None else f", class {label}")
        S = _inverse(_factor(_gram(Bw[:, idx], lam), where), where)
        out += _nested_errors(S, S @ z[idx], r2[idx], degree[idx], lmax)
    return out[:, 0] if one else out


def _weighted_system(X, t, lmax, w):
    """``(W^(1/2) B, B^T W t)`` at every point (``W^(1/2) B`` the only ``(n, M)`` array)."""
    root_w = np.sqrt(w)
    Bw = sh.real_sh(lmax, X)
    Bw *= root_w[:, None]
    return Bw, Bw.T @ (t * root_w[:, None])


def _paired_system(X, t, lmax, w, signs):
    """``(F, z)`` of a half-turn-paired set (:func:`nested_lsq_errors`): ``F^T F`` restricted to a class is
    that class's ``A_s - lam I``, ``z`` its ``B^T W t``; ``F`` holds the first ``n - h`` points' rows only."""
    n = len(X)
    h = n // 2
    gap = float(np.max(np.abs(X[::-1][:h] - X[:h] * np.array([1.0, -1.0, -1.0])))) if h else 0.0
    if gap > SYMMETRY_TOLERANCE:
        raise ValueError(f"half_turn: the set is not paired by the half turn about +x: |x_(n-1-i) - H x_i| "
                         f"reaches {gap:.3g} > {SYMMETRY_TOLERANCE:g}")
    if not np.array_equal(w[:h], w[::-1][:h]):
        raise ValueError("half_turn: the weights of the paired points x_i, x_(n-1-i) must be equal")
    f = np.sqrt(2.0 * w[: n - h])  # row i of F: sqrt(2 w_i) b(x_i), a pair's two points in one row
    g = f / 2.0  # u_i = g_i (t_i + s t_(n-1-i)), so that f_i g_i = w_i
    if n % 2:
        f[h] = g[h] = np.sqrt(w[h])  # the middle point is its own partner, counted once
    F = sh.real_sh(lmax, X[: n - h])
    F *= f[:, None]
    z = np.empty((F.shape[1], t.shape[1]))
    for s in (1, -1):
        u = t[: n - h].copy()
        u[:h] += s * t[::-1][:h]
        u *= g[:, None]
        idx = np.flatnonzero(signs == s)
        z[idx] = F[:, idx].T @ u
    return F, z


def _nested_errors(S, y, r, degree, lmax) -> np.ndarray:
    """``|c_L - r_L|^2`` for ``L = 0 .. lmax`` from ``c_L = c_(L-1) + S[band_L, :M_L]^T y[band_L]``.

    ``S`` is the inverse Cholesky factor of one block of ``A``, ``y = S B^T W t``,
    ``r`` the reference, all over the block's coefficients, whose ``degree``
    does not decrease (module docstring).
    """
    c = np.zeros_like(y)
    out = np.empty((lmax + 1, y.shape[1]))
    for L in range(lmax + 1):
        lo, ML = np.searchsorted(degree, [L, L + 1])
        c[:ML] += S[lo:ML, :ML].T @ y[lo:ML]
        d = c[:ML] - r[:ML]
        out[L] = np.einsum("ij,ij->j", d, d)
    return out
