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

Two variants that are not swamped by sources smaller than the sample spacing
(a sun of a few pixels between the samples is missed by any reconstruction, and
its squared error alone can make up the plain RMSE):

* :func:`clamped_rmse`, the RMSE of ``min(f*, c) - min(f, c)`` with ``c`` a
  high quantile of the scene's luminance (:func:`solid_angle_quantile`);
* :func:`log_rmse`, the RMSE of ``log(max(f*, 0) + e) - log(max(f, 0) + e)``
  with a floor ``e`` proportional to the scene's median luminance.

:func:`scene_scales` gives a scene's ``c`` and ``e`` from its full-resolution map.

For SH coefficients (Section 5.3): ``Er(L)`` of eq 39 (:func:`error_ratio_curves`,
the ratio of squared norms over the first ``(L+1)^2`` coefficients, every ``L``
from one prefix sum) and ``E`` of eq 40 (:func:`relative_error`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["rmse", "rmse_where_defined", "relative_rmse", "solid_angle_rmse", "clamped_values", "log_values", "clamped_rmse", "log_rmse",
           "weighted_quantile",
           "solid_angle_quantile", "SceneScales", "scene_scales", "DEFAULT_CLAMP_QUANTILE", "DEFAULT_LOG_FLOOR",
           "prefix_sums", "error_ratio_curves", "relative_error"]

#: defaults of the config's ``metrics.clamp_quantile`` and ``metrics.log_floor`` (the schema repeats them;
#: tests/test_metrics.py checks that they agree)
DEFAULT_CLAMP_QUANTILE = 0.999
DEFAULT_LOG_FLOOR = 0.01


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


def rmse_where_defined(estimate, reference, weights=None):
    """:func:`rmse` per column, NaN for a column the metric is not defined on.

    Such a column is NaN throughout in both ``estimate`` and ``reference`` (the
    log RMSE of a scene without a log floor, :func:`scene_scales`); any other
    non-finite value is a ``ValueError`` as in :func:`rmse`.
    """
    est = np.asarray(estimate, dtype=np.float64)
    ref = np.asarray(reference, dtype=np.float64)
    if est.ndim != 2 or ref.shape != est.shape:
        return rmse(est, ref, weights)
    undefined = np.isnan(est).all(axis=0) & np.isnan(ref).all(axis=0)
    out = np.full(est.shape[1], np.nan)
    if (~undefined).any():
        out[~undefined] = rmse(est[:, ~undefined], ref[:, ~undefined], weights)
    return out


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


# ------------------------------------------------------------------ RMSE variants for small bright sources
def _per_column(value, est, name, allow_nan=False):
    """A scalar or one value per column of ``est`` (``(k,)``), shaped to broadcast against ``est``.

    Finite, or NaN where ``allow_nan`` (a column without the metric); never infinite.
    """
    a = np.asarray(value, dtype=np.float64)
    cols = est.shape[1:] if est.ndim == 2 else ()
    if a.ndim == 0 or (a.shape == cols and cols):
        if not (np.isfinite(a) | (allow_nan & np.isnan(a))).all():
            raise ValueError(f"{name} must be finite, got {value!r}")
        return a
    raise ValueError(f"{name} must be a scalar or have shape {cols} (one per column), got {a.shape}")


def clamped_values(values, clamp):
    """``min(f, c)``: ``f`` clamped at ``c`` (a scalar or one per column), as :func:`clamped_rmse` compares it."""
    v = np.asarray(values, dtype=np.float64)
    return np.minimum(v, _per_column(clamp, v, "clamp"))


def log_values(values, floor):
    """``log(max(f, 0) + e)`` with ``e > 0`` (a scalar or one per column), as :func:`log_rmse` compares them.

    A NaN ``e`` (a scene without a log RMSE, :func:`scene_scales`) gives NaN in its column.
    """
    v = np.asarray(values, dtype=np.float64)
    e = _per_column(floor, v, "floor", allow_nan=True)
    if np.any(e <= 0):
        raise ValueError(f"floor must be > 0, got {floor!r}")
    out = np.maximum(v, 0.0)
    out += e  # in place: a fresh temporary per step costs more than the log here
    return np.log(out, out=out)


def clamped_rmse(estimate, reference, clamp, weights=None):
    """RMSE of the luminance clamped at ``c``: ``sqrt( mean_p (min(f*(p), c) - min(f(p), c))^2 )``.

    ``c`` (``clamp``) is a scalar or one value per column of a ``(P, k)``
    estimate, typically the scene's :func:`solid_angle_quantile` at 0.999
    (:func:`scene_scales`): pixels brighter than ``c`` in both images count as
    equal, so a source smaller than the sample spacing, which no interpolant of
    the samples can place, contributes at most ``c^2`` per pixel instead of its
    full peak. With ``c >= max(f*, f)`` it is :func:`rmse`; never larger than
    it (``min(., c)`` is 1-Lipschitz). ``weights`` as there.
    """
    est, ref, _ = _prepare(estimate, reference, weights)
    return rmse(clamped_values(est, clamp), clamped_values(np.broadcast_to(ref, est.shape), clamp), weights)


def log_rmse(estimate, reference, floor, weights=None):
    """RMSE of log luminance: ``sqrt( mean_p (log(max(f*(p), 0) + e) - log(max(f(p), 0) + e))^2 )``.

    ``e`` (``floor``, > 0) is a scalar or one value per column, typically
    ``log_floor x`` the scene's solid-angle-weighted median luminance
    (:func:`scene_scales`): it keeps dark pixels and negative predictions (an
    interpolant overshoots next to a bright source; ``max(., 0)``) from
    dominating. A relative measure: 0.1 is an error of about 10 % where
    ``f >> e``, whatever the scene's brightness.
    """
    est, ref, _ = _prepare(estimate, reference, weights)
    if est.ndim == 1:
        return float("nan") if np.isnan(floor) else rmse(log_values(est, floor), log_values(ref, floor), weights)
    return rmse_where_defined(log_values(est, floor), log_values(np.broadcast_to(ref, est.shape), floor), weights)


def weighted_quantile(values, weights, q):
    """The ``q`` quantile of ``values`` under ``weights``: the smallest ``v`` with ``W(values <= v) >= q W``.

    ``W`` sums the weights (the lower inverse of the weighted distribution
    function, no interpolation): ``q = 1`` is the largest value of positive
    weight, ``q = 0.5`` the weighted median. A sequence of ``q`` gives an
    array of quantiles from one sort (the sort is the cost: a map's values).
    """
    v = np.asarray(values, dtype=np.float64).reshape(-1)
    w = np.asarray(weights, dtype=np.float64).reshape(-1)
    if v.shape != w.shape or v.size == 0:
        raise ValueError(f"values and weights must have the same non-zero size, got {v.size} and {w.size}")
    if not (np.isfinite(v).all() and np.isfinite(w).all()) or np.any(w < 0) or not w.sum() > 0:
        raise ValueError("values and weights must be finite, weights >= 0 and not all zero")
    qs = np.asarray(q, dtype=np.float64)
    if qs.ndim > 1 or not np.all((qs >= 0.0) & (qs <= 1.0)):
        raise ValueError(f"quantile q must lie in [0, 1] (a number or a sequence of them), got {q!r}")
    order = np.argsort(v, kind="stable")
    cum = np.cumsum(w[order])
    i = np.minimum(np.searchsorted(cum, qs * cum[-1], side="left"), v.size - 1)
    return float(v[order][i]) if qs.ndim == 0 else v[order][i]


def solid_angle_quantile(image, q):
    """The ``q`` quantile (or quantiles, :func:`weighted_quantile`) of an ``(H, W)`` equirect map, each pixel
    weighted by its solid angle."""
    from .equirect import pixel_solid_angles

    img = np.asarray(image, dtype=np.float64)
    if img.ndim != 2:
        raise ValueError(f"image must be an (H, W) map, got shape {img.shape}")
    return weighted_quantile(img, pixel_solid_angles(*img.shape), q)


@dataclass(frozen=True)
class SceneScales:
    """A scene's ``clamp`` (``c`` of :func:`clamped_rmse`) and ``log_floor`` (``e`` of :func:`log_rmse`)."""

    clamp: float
    log_floor: float


def scene_scales(image, clamp_quantile: float = DEFAULT_CLAMP_QUANTILE,
                 log_floor: float = DEFAULT_LOG_FLOOR) -> SceneScales:
    """``c = Q_q(Y)`` and ``e = log_floor x Q_0.5(Y)`` of a scene's map (:func:`solid_angle_quantile`).

    ``image`` is the scene's full-resolution ``(H, W)`` luminance map, so that
    ``c`` and ``e`` do not depend on the grid an RMSE is evaluated on;
    ``0.5 < clamp_quantile <= 1`` (1: the peak, no clamping), ``log_floor > 0``.
    A map whose median is not positive (a mostly black map, or values that are
    already logarithms, ``value: log_luminance``) has no log RMSE: its ``e`` is
    NaN, and :func:`log_values` / :func:`log_rmse` give NaN for it, which the
    writers of results record as "not applicable" (``None``).
    """
    if not 0.5 < clamp_quantile <= 1.0:
        raise ValueError(f"clamp_quantile must satisfy 0.5 < q <= 1, got {clamp_quantile!r}")
    if not log_floor > 0:
        raise ValueError(f"log_floor must be > 0, got {log_floor!r}")
    median, clamp = solid_angle_quantile(image, [0.5, clamp_quantile])  # one sort of the map for both
    floor = float(log_floor) * float(median) if median > 0 else math.nan
    return SceneScales(float(clamp), floor)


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
