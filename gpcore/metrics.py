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
"""

from __future__ import annotations

import numpy as np

__all__ = ["rmse", "relative_rmse", "solid_angle_rmse"]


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
