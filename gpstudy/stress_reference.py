"""Reference solves for the numerical stress study: extended precision and an independent factorisation.

The stress study (:mod:`gpstudy.stress`) compares what :mod:`gpcore` returns
for the GP posterior mean (eq 13), the profiled likelihood (eq 25) and the SH
coefficients (eq 35) with the same quantities computed another way, from the
very matrix gpcore factorised (``Q' + jitter I``, in float64):

- :func:`extended_solver`: a Cholesky factorisation and triangular solves in
  ``numpy.longdouble`` (x87 extended precision, 64-bit mantissa, unit roundoff
  about 5e-20 against 1.1e-16 for float64). The matrix is converted exactly,
  so the difference measures gpcore's rounding error alone; ``O(n^3)`` numpy
  row operations, meant for n up to a few hundred.
- :func:`independent_solver`: LAPACK's symmetric indefinite ``L D L^T``
  factorisation with Bunch-Kaufman pivoting (``dsytrf``/``dsytrs``), in
  float64. It shares no code with the Cholesky path, so at large n, where an
  extended-precision reference is out of reach, the difference of the two
  estimates the error of either (both are backward stable, each error is
  bounded by about ``cond * eps``).

:func:`reference_outputs` then evaluates the formulas of eqs 11, 13, 24, 25
and 35 from a solver's ``solve`` and ``logdet`` in the solver's dtype.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from gpcore.linalg import CholeskyError

__all__ = ["Solver", "extended_solver", "independent_solver", "reference_outputs"]

_LN_2PI = float(np.log(2.0 * np.pi))


@dataclass(frozen=True)
class Solver:
    """``solve(b) = A^-1 b`` (b of shape ``(n,)``) and ``logdet = ln |A|``, in ``dtype``."""

    solve: Callable[[np.ndarray], np.ndarray]
    logdet: float
    dtype: type


def extended_solver(A: np.ndarray) -> Solver:
    """Cholesky ``A = L L^T`` and its solves in ``numpy.longdouble``; :class:`CholeskyError` if not PD."""
    M = np.array(A, dtype=np.longdouble)
    n = len(M)
    L = np.zeros_like(M)
    for j in range(n):
        d = M[j, j] - L[j, :j] @ L[j, :j]
        if not d > 0:
            raise CholeskyError(f"extended-precision Cholesky: pivot {j} is {float(d):.3g} <= 0 (n={n})")
        L[j, j] = np.sqrt(d)
        L[j + 1 :, j] = (M[j + 1 :, j] - L[j + 1 :, :j] @ L[j, :j]) / L[j, j]

    def solve(b):
        y = np.array(b, dtype=np.longdouble)
        for i in range(n):  # L y = b
            y[i] = (y[i] - L[i, :i] @ y[:i]) / L[i, i]
        for i in range(n - 1, -1, -1):  # L^T x = y
            y[i] = (y[i] - L[i + 1 :, i] @ y[i + 1 :]) / L[i, i]
        return y

    return Solver(solve=solve, logdet=2 * np.sum(np.log(np.diagonal(L))), dtype=np.longdouble)


def _ldl_logdet(ldu: np.ndarray, ipiv: np.ndarray) -> float:
    """``ln |A|`` from ``dsytrf``'s lower factor: the product of its 1x1 and 2x2 diagonal blocks of ``D``.

    A negative ``ipiv[k] = ipiv[k+1]`` (LAPACK's 1-based convention) marks a
    2x2 block at rows k, k+1. A block with a non-positive determinant means
    ``A`` is not positive definite: :class:`CholeskyError`.
    """
    n, k, total = len(ldu), 0, 0.0
    while k < n:
        if ipiv[k] > 0:
            det, k = ldu[k, k], k + 1
        else:
            det = ldu[k, k] * ldu[k + 1, k + 1] - ldu[k + 1, k] ** 2
            k += 2
        if not det > 0:
            raise CholeskyError(f"L D L^T: block of D at row {k} has determinant {det:.3g} <= 0 (n={n})")
        total += np.log(det)
    return float(total)


def independent_solver(A: np.ndarray) -> Solver:
    """Bunch-Kaufman ``A = P L D L^T P^T`` (LAPACK ``dsytrf``) and its solves, in float64."""
    ldu, ipiv, info = scipy.linalg.lapack.dsytrf(A, lower=1)
    if info != 0:
        raise CholeskyError(f"dsytrf: D is exactly singular at row {info} (n={len(A)})")

    def solve(b):
        x, status = scipy.linalg.lapack.dsytrs(ldu, ipiv, np.asarray(b, dtype=np.float64), lower=1)
        if status != 0:
            raise ValueError(f"dsytrs: illegal argument {-status}")
        return x

    return Solver(solve=solve, logdet=_ldl_logdet(ldu, ipiv), dtype=np.float64)


def reference_outputs(solver: Solver, t, Ks, GB) -> dict:
    """Eqs 11, 13, 24, 25, 35 from ``solver`` (``A = Q' + jitter I``), in the solver's dtype.

    ``t``: the ``n`` values; ``Ks``: ``k(x*, X)`` at the test directions,
    ``(m, n)``; ``GB``: ``G B``, ``(M, n)`` (eq 35). Returns ``mean`` (f*, eq
    13, with ``f_c`` from eq 11), ``loglik`` (eq 25) and ``coefficients``
    (``c_bar + G B alpha``), each as float64.
    """
    dt = solver.dtype
    t = np.asarray(t, dtype=dt)
    n = len(t)
    one = np.ones(n, dtype=dt)
    s1, st = solver.solve(one), solver.solve(t)
    fc = (one @ st) / (one @ s1)  # eq 11
    alpha = st - fc * s1  # Q'^-1 (t - f_c)
    q = (t - fc) @ alpha
    loglik = -0.5 * n - 0.5 * n * np.log(q / n) - 0.5 * solver.logdet - 0.5 * n * _LN_2PI
    mean = fc + np.asarray(Ks, dtype=dt) @ alpha
    coefficients = np.asarray(GB, dtype=dt) @ alpha
    coefficients[0] += np.sqrt(dt(4) * dt(np.pi)) * fc
    return {"mean": mean.astype(np.float64), "loglik": float(loglik),
            "coefficients": coefficients.astype(np.float64)}
