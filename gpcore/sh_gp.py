"""Spherical-harmonic coefficients of the GP posterior mean (eqs 28-38).

By the addition theorem (eq 28) ``k(x, y) = sum_l a_l sum_m Y_lm(x) Y_lm(y)``,
so the SH coefficients of each zonal term ``k(., x_i)`` of the posterior mean
``f*(x) = f_c + sum_i alpha_i k(x, x_i)`` (eq 10) are ``a_l Y_lm(x_i)``. With
``B`` the ``(M, n)`` matrix ``B[i, j] = Y_i(x_j)`` (``M = (L + 1)^2``, index
``i = l^2 + l + m``) and ``G = diag(a_l)`` repeated over ``m`` (eqs 29, 30):

    c* = c_bar + G B alpha                          (eqs 34, 35)
       = c_bar + T (t - f_c),   T = G B (K + sn'^2 I)^-1     (eqs 37, 38)

where ``c_bar`` holds the coefficients of the constant ``f_c``: only
``c_bar[0] = f_c / Y_00 = 2 sqrt(pi) f_c``. These are the exact SH
coefficients of ``f*`` (no band limit is assumed inside: ``c*`` up to ``L`` is
a prefix of ``c*`` up to any larger degree).

Rotation (eq 35): the posterior mean of the samples rotated by ``R``
(``x_i -> R x_i``, same values) is ``f*(R^T x)``; its coefficients are
``c_bar + G B(R X) alpha`` with the same ``alpha``, because ``K`` depends only
on the pairwise distances. :func:`coefficients_from_fit` does this with an
already fitted :class:`gpcore.regression.GaussianProcess`.

``a_l`` come from :func:`gpcore.spectral.legendre_coefficients` unless
``coefficients`` (``a_0 .. a_L``, at least ``L + 1`` of them) is given, e.g.
precomputed once for many calls.
"""

from __future__ import annotations

import numpy as np

from . import sh, spectral
from ._checks import check_kernel, check_nonnegative, check_rotation, check_unit_vectors, check_vector
from .regression import GaussianProcess, factorize

__all__ = [
    "transform_matrix",
    "gp_sh_coefficients",
    "coefficients_from_fit",
    "coefficients_from_weights",
    "mean_coefficients",
    "g_diagonal",
]

#: ``1 / Y_00 = sqrt(4 pi)``: the SH coefficient of the constant function 1
_INV_Y00 = float(np.sqrt(4.0 * np.pi))


def g_diagonal(kernel, lmax, coefficients=None) -> np.ndarray:
    """Diagonal of ``G`` (eqs 29, 30): ``a_l`` at every index ``l^2 + l + m``, shape ``(M,)``."""
    kernel = check_kernel(kernel)
    degree = sh.degree_of_index(lmax)  # validates lmax
    if coefficients is None:
        a = spectral.legendre_coefficients(kernel, lmax)
    else:
        a = check_vector(coefficients, "coefficients", min_length=lmax + 1)
    return a[degree]


def mean_coefficients(mean_value, lmax) -> np.ndarray:
    """``c_bar`` of the constant ``f_c``: ``f_c sqrt(4 pi)`` at index 0, zeros after.

    ``mean_value`` is a scalar (returns ``(M,)``) or ``(k,)`` (returns ``(M, k)``).
    """
    fc = np.asarray(mean_value, dtype=np.float64)
    if fc.ndim > 1 or not np.isfinite(fc).all():
        raise ValueError(f"mean_value must be a finite scalar or 1-D array, got {mean_value!r}")
    out = np.zeros((sh.n_coefficients(lmax),) + fc.shape)
    out[0] = _INV_Y00 * fc
    return out


def transform_matrix(kernel, noise_ratio, X, lmax, *, coefficients=None) -> np.ndarray:
    """``T = G B (K + sn'^2 I)^-1`` (eq 37), shape ``((lmax + 1)^2, n)``.

    ``c* = c_bar + T (t - f_c)`` (eq 38) for any values ``t`` at ``X``.
    Computed as ``G (Q'^-1 B^T)^T`` with one guarded factorisation of
    ``Q' = K + sn'^2 I`` and a solve with ``M`` right-hand sides.
    """
    kernel = check_kernel(kernel)
    noise_ratio = check_nonnegative(noise_ratio, "noise_ratio")
    X = check_unit_vectors(X, "X")
    g = g_diagonal(kernel, lmax, coefficients)
    fact = factorize(kernel, noise_ratio, X)
    S = fact.solve(sh.real_sh(lmax, X))  # Q'^-1 B^T, (n, M)
    return np.multiply(S.T, g[:, None])


def coefficients_from_fit(gp: GaussianProcess, lmax, directions=None, *, rotation=None, coefficients=None):
    """``c* = c_bar + G B alpha`` (eq 35) from a fitted GP, reusing its ``alpha``.

    ``directions`` replaces the training directions ``gp.X`` (same count, e.g.
    ``gp.X @ R.T``); ``rotation`` (a ``(3, 3)`` rotation ``R``) is shorthand
    for ``directions = (directions or gp.X) @ R.T``. Either gives the
    coefficients of the posterior mean of the moved sample set, which for a
    rotation is ``x -> f*(R^T x)``. Returns ``(M,)`` or ``(M, k)`` like ``t``.
    """
    if not isinstance(gp, GaussianProcess) or not hasattr(gp, "alpha"):
        raise ValueError("gp must be a fitted gpcore.regression.GaussianProcess")
    dirs = gp.X if directions is None else check_unit_vectors(directions, "directions")
    if dirs.shape != gp.X.shape:
        raise ValueError(f"directions must have shape {gp.X.shape} (one per sample), got {dirs.shape}")
    if rotation is not None:
        dirs = dirs @ check_rotation(rotation, "rotation").T
    return coefficients_from_weights(gp.kernel, dirs, gp.alpha, gp.mean_value, lmax, coefficients=coefficients)


def coefficients_from_weights(kernel, dirs, alpha, mean_value, lmax, *, coefficients=None, basis=None):
    """``c* = c_bar + G B alpha`` (eq 35) from the weights ``alpha = Q'^-1 (t - f_c)`` and ``f_c``.

    ``alpha`` is ``(n,)`` with a scalar ``mean_value`` (returns ``(M,)``) or
    ``(n, k)`` with ``(k,)`` means (returns ``(M, k)``); ``dirs`` are the ``n``
    directions. ``basis``, when given, is ``sh.real_sh(lmax, dirs)`` built by
    the caller (e.g. shared with IPI on the same directions).
    """
    B = sh.real_sh(lmax, dirs) if basis is None else basis
    g = g_diagonal(kernel, lmax, coefficients)
    out = mean_coefficients(np.atleast_1d(mean_value), lmax)
    out += g[:, None] * (B.T @ np.asarray(alpha).reshape(len(B), -1))
    return out[:, 0] if np.ndim(mean_value) == 0 else out


def gp_sh_coefficients(kernel, noise_ratio, X, t, lmax, mean="sample", *, coefficients=None):
    """SH coefficients ``c*`` of the GP posterior mean (eqs 34, 35, 38), ``(M,)`` or ``(M, k)``.

    Fits :class:`gpcore.regression.GaussianProcess` (``mean`` as there; the
    paper uses the sample mean for Fibonacci sets) and returns
    ``c_bar + G B alpha``.
    """
    gp = GaussianProcess(kernel, noise_ratio, mean=mean).fit(X, t)
    return coefficients_from_fit(gp, lmax, coefficients=coefficients)
