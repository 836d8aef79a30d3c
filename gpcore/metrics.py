"""Error measures between a reconstruction and a reference on the sphere.

``rmse(estimate, reference)`` is the plain root mean squared error over pixels
(or any sample points) -- the image RMSE the paper reports (Section 5.1, Figure 5):

    RMSE = sqrt( (1/P) sum_p (f*(p) - f(p))^2 )

With ``weights`` (e.g. :func:`gpcore.equirect.pixel_solid_angles`) it is the
weighted RMSE, for solid angles the discretised ``L^2(S^2)`` error per steradian

    RMSE_w = sqrt( sum_p w_p (f*(p) - f(p))^2 / sum_p w_p ).

On an equirect grid the plain RMSE over-weights the rows near the poles (their
pixels are small); the solid-angle-weighted one counts each direction once.
Both accept a trailing batch axis: ``estimate`` of shape ``(P,)`` or ``(P, k)``
against a ``reference`` of the same shape or ``(P,)`` (broadcast), giving a
float or ``(k,)``.

``relative_rmse`` divides by the (weighted) RMS of the reference, so scenes of
different brightness can be compared.

For SH coefficients (Section 5.3): ``Er(L)`` of eq 39 (:func:`error_ratio_curves`,
the ratio of squared norms over the first ``(L+1)^2`` coefficients, every ``L``
from one prefix sum) and ``E`` of eq 40 (:func:`relative_error`).
"""

from __future__ import annotations

import numpy as np

__all__ = ["rmse", "relative_rmse", "solid_angle_rmse", "prefix_sums", "error_ratio_curves", "relative_error"]


def _prepare(estimate, reference, weights):
    est = np.asarray(estimate, dtype=np.float64)
    ref = np.asarray(reference, dtype=np.float64)
    if est.ndim not in (1, 2) or est.shape[0] == 0:
        raise ValueError(f"estimate must have shape (P,) or (P, k) with P >= 1, got {est.shape}")
    if ref.shape != est.shape and ref.shape != est.shape[:1]:
        raise ValueError(f"reference must have shape {est.shape} or {est.shape[:1]}, got {ref.shape}")
    for name, a in (("estimate", est), ("reference", ref)):
        if not np.isfinite(a).all():
            raise ValueError(f"{name} has {int((~np.isfinite(a)).sum())} non-finite value(s)")
    if ref.ndim == 1 and est.ndim == 2:
        ref = ref[:, None]
    if weights is None:
        w = None
    else:
        w = np.asarray(weights, dtype=np.float64).reshape(-1)
        if w.shape[0] != est.shape[0]:
            raise ValueError(f"weights must have {est.shape[0]} entries (one per point), got {w.shape[0]}")
        if not np.isfinite(w).all() or np.any(w < 0) or not w.sum() > 0:
            raise ValueError("weights must be finite, >= 0 and not all zero")
        if est.ndim == 2:
            w = w[:, None]
    return est, ref, w


def _mean_square(values, w):
    if w is None:
        return np.mean(values, axis=0)
    return np.sum(w * values, axis=0) / np.sum(w, axis=0)


def _out(x):
    return float(x) if np.ndim(x) == 0 else np.asarray(x)


def rmse(estimate, reference, weights=None):
    """Root mean squared error, optionally weighted (module docstring)."""
    est, ref, w = _prepare(estimate, reference, weights)
    return _out(np.sqrt(_mean_square((est - ref) ** 2, w)))


def solid_angle_rmse(estimate, reference, height: int, width: int):
    """RMSE weighted by the solid angle of each pixel of an ``height x width`` equirect grid.

    ``estimate``/``reference`` hold the pixels in row-major order (``(H*W,)`` or
    ``(H*W, k)``), or as ``(H, W)`` images.
    """
    from .equirect import pixel_solid_angles

    est = np.asarray(estimate, dtype=np.float64)
    ref = np.asarray(reference, dtype=np.float64)
    if est.shape == (height, width):
        est, ref = est.reshape(-1), ref.reshape(-1)
    return rmse(est, ref, pixel_solid_angles(height, width).reshape(-1))


def relative_rmse(estimate, reference, weights=None):
    """``rmse(estimate, reference) / rms(reference)`` (same weights); ``ValueError`` for a zero reference."""
    est, ref, w = _prepare(estimate, reference, weights)
    scale = np.sqrt(_mean_square(np.broadcast_to(ref, est.shape) ** 2, w))
    if np.any(scale == 0):
        raise ValueError("reference is identically zero: relative RMSE undefined")
    return _out(np.sqrt(_mean_square((est - ref) ** 2, w)) / scale)


# ------------------------------------------------------------------ SH coefficient errors (eqs 39, 40)
def prefix_sums(squares, lmax: int) -> np.ndarray:
    """``S(L) = sum_{i < (L+1)^2} squares[i]`` for ``L = 0 .. lmax``; index axis first."""
    q = np.asarray(squares, dtype=np.float64)
    if q.ndim == 0 or q.shape[0] < (lmax + 1) ** 2:
        raise ValueError(f"squares must have at least (lmax+1)^2 = {(lmax + 1) ** 2} rows, got {q.shape}")
    ends = (np.arange(lmax + 1) + 1) ** 2 - 1
    return np.cumsum(q[: (lmax + 1) ** 2], axis=0)[ends]


def error_ratio_curves(estimate, reference, lmax: int | None = None) -> np.ndarray:
    """``Er(L) = sum_{i<M_L} (c*_i - c_i)^2 / sum_{i<M_L} c_i^2`` (eq 39), ``L = 0 .. lmax``.

    ``estimate`` and ``reference`` share the SH index as first axis (extra axes
    broadcast); ``lmax`` defaults to the degree of the shorter one. A squared
    ratio, not its square root: 0.3% means 0.003.
    """
    est = np.asarray(estimate, dtype=np.float64)
    ref = np.asarray(reference, dtype=np.float64)
    if lmax is None:
        lmax = int(round(np.sqrt(min(est.shape[0], ref.shape[0])))) - 1
    M = (lmax + 1) ** 2
    num = prefix_sums((est[:M] - ref[:M]) ** 2, lmax)
    den = prefix_sums(ref[:M] ** 2, lmax)
    if np.any(den <= 0.0):
        raise ValueError("reference has a zero-norm prefix; Er is undefined")
    return num / den


def relative_error(er_other, er_gp) -> np.ndarray:
    """``E = |Er_other - Er_GP| / Er_GP x 100`` (eq 40), in percent."""
    er_other, er_gp = np.asarray(er_other, float), np.asarray(er_gp, float)
    return np.abs(er_other - er_gp) / er_gp * 100.0
