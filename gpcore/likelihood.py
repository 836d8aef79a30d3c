"""Log likelihood of a GP with a normalised kernel (eqs 15, 22) and its profiled form (eq 25).

With ``Q = sigma_f^2 Q'``, ``Q' = K + sn'^2 I`` (``sn'`` the noise ratio) and the
centred targets ``t_c = t - f_c`` of ``n`` samples, eq 15 reads (eq 22)

    ln p = -q / (2 sigma_f^2) - (n/2) ln sigma_f^2 - (1/2) ln|Q'| - (n/2) ln(2 pi),

    q = t_c^T Q'^-1 t_c.

It is maximal over ``sigma_f^2`` at ``q / n`` (eq 24); substituting gives the
profiled likelihood of eq 25, a function of the kernel hyperparameter and
``sn'`` only:

    ln p = -n/2 - (n/2) ln(q / n) - (1/2) ln|Q'| - (n/2) ln(2 pi).

Both formulas include every constant term as written above. ``ln|Q'|`` is
``2 sum ln diag L`` of the guarded Cholesky factor, i.e. of ``Q' + jitter I``
when jitter was needed (recorded in the factorisation's ``info``).

Mean. :func:`log_likelihood` uses ``t_c = t - mean`` with ``mean = 0.0`` by
default (eq 15 as written); :func:`profiled_log_likelihood` uses the constant
mean of :class:`gpcore.regression.GaussianProcess` (``"gls"``: eq 11,
``"sample"``: the sample mean, or a float). When the mean is estimated from
``t`` it uses one degree of freedom, and a restricted (REML) likelihood would
put ``n - 1`` in eq 24/25 and add ``-(1/2) ln(H Q'^-1 H^T)``; the paper uses
``n`` and so do we, everywhere.

Several datasets at the same directions are columns of ``t`` (shape ``(n, k)``):
one factorisation serves all of them and the result has shape ``(k,)``; a
``(n,)`` ``t`` gives a float. A learner evaluating many datasets and
hyperparameter points on one point set calls :func:`gpcore.regression.factorize`
(with ``distances=`` precomputed once, :func:`gpcore.sphere.chordal_distances`)
and then :func:`profiled_log_likelihood_from_factor`.

A dataset equal to its mean (``max |t - f_c| <= 1e-12 max |t|``) has
``sigma_f^2 = 0`` and an unbounded eq 25: this raises ``ValueError`` naming
the column rather than returning ``inf``.
"""

from __future__ import annotations

import numpy as np

from ._checks import check_mean, check_targets, check_unit_vectors
from .linalg import Factorization
from .regression import factorize, whitened_residuals

__all__ = [
    "log_likelihood",
    "profiled_log_likelihood",
    "log_likelihood_from_factor",
    "profiled_log_likelihood_from_factor",
    "profiled_log_likelihood_from_whitened",
    "CONSTANT_RTOL",
]

#: a column with max |t - f_c| <= CONSTANT_RTOL * max |t| counts as constant
CONSTANT_RTOL = 1e-12

_LN_2PI = float(np.log(2.0 * np.pi))


def _check_data(X, t, mean):
    """Validate directions, targets and mean before the (costly) factorisation."""
    X = check_unit_vectors(X, "X")
    check_targets(t, len(X))
    check_mean(mean)
    return X, t


def _shape_out(values: np.ndarray, one: bool):
    return float(values[0]) if one else values


def log_likelihood_from_factor(fact: Factorization, t, sigma_f2, mean=0.0):
    """Eq 22 (= eq 15 with ``Q = sigma_f^2 Q'``) from a factor ``L L^T = Q'``.

    ``sigma_f2`` is a positive finite scalar or one value per column of ``t``;
    ``mean`` as in :func:`profiled_log_likelihood` (default ``0.0``: eq 15 on
    ``t`` itself).
    """
    n = fact.n
    t2, one = check_targets(t, n)
    s2 = np.asarray(sigma_f2, dtype=np.float64)
    if s2.ndim > 1 or (s2.ndim == 1 and s2.shape[0] != t2.shape[1]):
        raise ValueError(f"sigma_f2 must be a scalar or have shape ({t2.shape[1]},), got {s2.shape}")
    if not np.all(np.isfinite(s2)) or np.any(s2 <= 0.0):
        raise ValueError(f"sigma_f2 must be finite and > 0, got {sigma_f2!r}")
    w = whitened_residuals(fact, t2, mean)
    # q / sigma_f^2 = (scale^2 / sigma_f^2) |z|^2, grouped so that neither factor overflows
    data = (w.scale / np.sqrt(s2)) ** 2 * w.quad_scaled
    ll = -0.5 * data - 0.5 * n * np.log(s2) - 0.5 * fact.logdet() - 0.5 * n * _LN_2PI
    return _shape_out(np.broadcast_to(ll, (t2.shape[1],)).copy(), one)


def profiled_log_likelihood_from_factor(fact: Factorization, t, mean="gls", return_sigma_f2=False):
    """Eq 25 from a factor ``L L^T = Q'``: ``-n/2 - (n/2) ln(q/n) - (1/2) ln|Q'| - (n/2) ln 2 pi``.

    ``q = t_c^T Q'^-1 t_c`` on ``t`` minus the constant ``mean`` (``"gls"``,
    ``"sample"`` or a float). One triangular solve on ``[1, t]`` serves every
    column. With ``return_sigma_f2`` also returns ``q / n`` (eq 24).
    """
    t2, one = check_targets(t, fact.n)
    ll, s2 = profiled_log_likelihood_from_whitened(whitened_residuals(fact, t2, check_mean(mean)), fact.logdet())
    if return_sigma_f2:
        return _shape_out(ll, one), _shape_out(s2, one)
    return _shape_out(ll, one)


def profiled_log_likelihood_from_whitened(w, logdet: float):
    """Eq 25 and ``sigma_f^2 = q / n`` (eq 24) per column from whitened residuals and ``ln|Q'|``.

    For callers that need the whitened residuals anyway (the predictor's
    ``alpha``): no second triangular solve.
    """
    n = w.z.shape[0]
    flat = np.flatnonzero(w.centred_max <= CONSTANT_RTOL)
    if flat.size:
        raise ValueError(
            f"t column(s) {flat.tolist()} equal their mean to {CONSTANT_RTOL:g} relative: "
            "sigma_f^2 = 0 and the profiled likelihood (eq 25) is unbounded"
        )
    # ln(q / n) with q = scale^2 |z|^2, in logs so that no square overflows
    ln_q_over_n = np.log(w.quad_scaled) + 2.0 * np.log(w.scale) - np.log(n)
    ll = -0.5 * n - 0.5 * n * ln_q_over_n - 0.5 * logdet - 0.5 * n * _LN_2PI
    return ll, np.exp(ln_q_over_n)


def log_likelihood(kernel, noise_ratio, sigma_f2, X, t, mean=0.0):
    """Eq 15 with ``Q = sigma_f^2 (K + sn'^2 I)`` (eq 22) for unit vectors ``X``, targets ``t``.

    ``t`` is ``(n,)`` (returns a float) or ``(n, k)`` (returns ``(k,)``);
    ``sigma_f2`` a scalar or ``(k,)``. ``mean`` is subtracted from ``t`` first
    (default ``0.0``, eq 15 as written; ``"gls"``/``"sample"`` as in
    :class:`gpcore.regression.GaussianProcess`).
    """
    X, t = _check_data(X, t, mean)
    return log_likelihood_from_factor(factorize(kernel, noise_ratio, X), t, sigma_f2, mean)


def profiled_log_likelihood(kernel, noise_ratio, X, t, mean="gls"):
    """Eq 25 (``sigma_f`` profiled out with eq 24) for unit vectors ``X``, targets ``t``.

    ``-n/2 - (n/2) ln(q/n) - (1/2) ln|K + sn'^2 I| - (n/2) ln(2 pi)``,
    ``q = t_c^T (K + sn'^2 I)^-1 t_c``, ``t_c = t - f_c`` with ``f_c`` chosen by
    ``mean`` as in :class:`gpcore.regression.GaussianProcess`. Vectorised over
    the columns of ``t``.
    """
    X, t = _check_data(X, t, mean)
    return profiled_log_likelihood_from_factor(factorize(kernel, noise_ratio, X), t, mean)
