"""The scalar fed to the GP at each direction, computed from a luminance map (config key ``value``).

Two kinds:

* ``luminance`` -- the linear luminance ``Y`` itself (the paper's choice);
* ``log_luminance`` -- ``log(Y + eps * med(Y))``, where ``med`` is the median of
  ``Y`` weighted by the pixels' solid angles (the median luminance of the sphere,
  not of the pixel grid, whose rows crowd near the poles) and ``eps > 0`` sets the
  floor relative to it. The floor keeps black pixels finite and, being relative,
  makes the values independent of the map's exposure up to an additive constant.

The transform is applied to the map, before any lookup, so that samples,
reference images, RMSE grids and references all read the same function.
"""

from __future__ import annotations

import numpy as np

from .equirect import pixel_solid_angles

__all__ = ["VALUE_KINDS", "CONSTANT_RTOL", "solid_angle_median", "log_luminance", "map_values", "degenerate_reason"]

#: scalars a map can feed to the GP
VALUE_KINDS = ("luminance", "log_luminance")
#: a map whose luminance spread ``max - min`` is at most this fraction of ``max |Y|`` is constant
#: (float32 rounding of a constant map through a prefilter stays far below it)
CONSTANT_RTOL = 1e-6


def solid_angle_median(y: np.ndarray) -> float:
    """Median of an ``(H, W)`` equirect map weighted by pixel solid angle.

    The smallest pixel value ``v`` such that the pixels with values ``<= v``
    cover at least half of the sphere (``2 pi`` sr).
    """
    y = np.asarray(y, dtype=np.float64)
    if y.ndim != 2:
        raise ValueError(f"expected an (H, W) map, got shape {y.shape}")
    order = np.argsort(y, axis=None, kind="stable")
    covered = np.cumsum(pixel_solid_angles(*y.shape).ravel()[order])
    return float(y.ravel()[order][np.searchsorted(covered, 0.5 * covered[-1])])


def log_luminance(y: np.ndarray, eps: float) -> np.ndarray:
    """``log(Y + eps * med(Y))`` of an ``(H, W)`` luminance map (module docstring)."""
    if not (np.isfinite(eps) and eps > 0):
        raise ValueError(f"log_luminance: eps must be a positive number, got {eps!r}")
    y = np.asarray(y, dtype=np.float64)
    floor = eps * solid_angle_median(y)
    if not floor > 0:
        raise ValueError("log_luminance: the median luminance of the map is 0, so the floor eps * median is 0 "
                         "and black pixels would give log(0)")
    return np.log(y + floor)


def map_values(y: np.ndarray, kind: str = "luminance", eps: float | None = None) -> np.ndarray:
    """The GP's scalar map of kind ``kind`` from an ``(H, W)`` luminance map (``eps`` for ``log_luminance``)."""
    if kind == "luminance":
        return np.asarray(y, dtype=np.float64)
    if kind == "log_luminance":
        if eps is None:
            raise ValueError("value log_luminance needs eps (config key value_floor)")
        return log_luminance(y, eps)
    raise ValueError(f"value must be one of {VALUE_KINDS}, got {kind!r}")


def degenerate_reason(y: np.ndarray, rtol: float = CONSTANT_RTOL) -> str | None:
    """Why an ``(H, W)`` luminance map cannot be learned from, or ``None`` if it can.

    A map is degenerate when it is constant to the relative tolerance ``rtol``:
    ``max Y - min Y <= rtol * max |Y|``, which includes the all-black map. Every
    sample set of such a map is constant, so the profiled likelihood (eq 25) is
    unbounded and its RMSE aggregates say nothing about a kernel; its SH
    expansion is ``c_00`` alone. Non-finite values are a broken map, not a
    degenerate one: ``ValueError``.
    """
    y = np.asarray(y, dtype=np.float64)
    if y.ndim != 2 or not y.size:
        raise ValueError(f"expected a non-empty (H, W) map, got shape {y.shape}")
    if not np.isfinite(y).all():
        raise ValueError("the map has non-finite luminance values")
    if not (np.isfinite(rtol) and rtol >= 0):
        raise ValueError(f"rtol must be a non-negative number, got {rtol!r}")
    top = float(np.max(np.abs(y)))
    if top == 0.0:
        return "all-black map (luminance 0 everywhere)"
    spread = float(np.ptp(y))
    if spread <= rtol * top:
        return f"constant map (luminance {float(np.mean(y)):.6g}, relative spread {spread / top:.3g} <= {rtol:g})"
    return None
