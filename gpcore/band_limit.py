"""Band-limiting and resampling of equirect maps: a scene's prefilter and resample options.

A prefilter of angular width ``d`` (degrees) smooths a map on the sphere, so
that a scene can be made as smooth as a study needs; the map then carries
little power above degree ``l ~ 180 / d``. Two kernels of the geodesic
distance ``s``:

* ``gaussian``: ``exp(-s^2 / (2 d^2))`` (``d`` is the standard deviation);
* ``box``: 1 for ``s <= d / 2`` (``d`` is the full width).

Each output pixel is the normalised, solid-angle-weighted mean of the kernel
over the input pixels, with the geodesic distance taken in the local metric
``s^2 = dtheta^2 + sin theta_i sin theta_j dphi^2`` (exact to second order in
the offsets, so widths of a few degrees are filtered isotropically); a
constant map stays constant and the total power ``sum Y Omega`` is kept to
that order. Near the poles the kernel wraps around the short rows, and across
a pole a column continues half a turn away in ``phi``.

:func:`resample` changes the resolution: an integer downscale averages blocks
of pixels by solid angle (the power is kept); any other size looks the map
up bilinearly at the new pixel centres (:class:`gpcore.equirect.EquirectLookup`).

:func:`coefficient_band_limit` reads the band limit off a map's SH coefficients:
the lowest degree above which they carry (almost) no energy.
"""

from __future__ import annotations

import numpy as np

from ._checks import check_integer, check_nonnegative
from .equirect import EquirectLookup, pixel_directions, pixel_solid_angles
from .metrics import prefix_sums

__all__ = ["FILTER_KINDS", "prefilter", "resample", "coefficient_band_limit"]

FILTER_KINDS = ("gaussian", "box")
# the Gaussian is cut at this many standard deviations
_GAUSS_REACH = 4.0


def _profile(kind: str, s: np.ndarray, width: float) -> np.ndarray:
    """Kernel weights at geodesic distances ``s`` (radians) for a filter of angular ``width`` (radians)."""
    if kind == "gaussian":
        return np.exp(-0.5 * (s / width) ** 2) * (s <= _GAUSS_REACH * width)
    return (s <= 0.5 * width).astype(np.float64)


def _reach(kind: str, width: float) -> float:
    return _GAUSS_REACH * width if kind == "gaussian" else 0.5 * width


def _as_channels(image) -> tuple[np.ndarray, bool]:
    """``(H, W, C)`` float64 view of an ``(H, W)`` or ``(H, W, C)`` equirect map; whether it was 2-D."""
    img = np.asarray(image, dtype=np.float64)
    flat = img.ndim == 2
    img = img[..., None] if flat else img
    if img.ndim != 3 or img.shape[1] != 2 * img.shape[0] or img.shape[0] < 1:
        raise ValueError(f"image must be an (H, 2H) or (H, 2H, C) equirect map, got shape {np.shape(image)}")
    if not np.isfinite(img).all():
        raise ValueError(f"image has {int((~np.isfinite(img)).sum())} non-finite value(s)")
    return img, flat


def _filtered(img: np.ndarray, kind: str, width: float) -> np.ndarray:
    """Every pixel's kernel-weighted mean over its neighbourhood on the sphere (module docstring).

    For output row ``i`` and each row offset ``o`` within the kernel's reach,
    the weights of row ``j = i + o`` are ``k(s) Omega_j`` with the local
    distance ``s^2 = (o dtheta)^2 + sin theta_i sin theta_j dphi^2``; the sum
    over the row is a circular convolution along ``phi`` (one FFT per offset).
    Rows beyond a pole continue half a turn away in ``phi``.
    """
    H, W, _ = img.shape
    dtheta, dphi = np.pi / H, 2.0 * np.pi / W
    reach = min(H, int(np.ceil(_reach(kind, width) / dtheta)))
    # row -m continues as row m - 1 and row H - 1 + m as row H - m, each turned by pi in phi
    beyond = np.r_[np.arange(reach - 1, -1, -1), np.arange(H - 1, H - reach - 1, -1)].astype(int)
    turned = np.roll(img, W // 2, axis=1)[beyond]
    rows = np.fft.rfft(np.concatenate([turned[:reach], img, turned[reach:]], axis=0), axis=1)
    theta = (np.arange(H) + 0.5) * dtheta
    k = np.arange(W)
    arc = np.minimum(k, W - k) * dphi  # circular column offsets
    num = np.zeros_like(img)
    den = np.zeros((H, 1, 1))
    for off in range(-reach, reach + 1):
        sin_j = np.abs(np.sin(theta + off * dtheta))
        s2 = (off * dtheta) ** 2 + (np.sin(theta) * sin_j)[:, None] * arc[None, :] ** 2
        weights = _profile(kind, np.sqrt(s2), width) * sin_j[:, None]  # kernel x row solid angle
        if not weights.any():
            continue
        spectrum = np.fft.rfft(weights, axis=1)[:, :, None]
        num += np.fft.irfft(spectrum * rows[reach + off : reach + off + H], n=W, axis=1)
        den += weights.sum(axis=1)[:, None, None]
    return num / den


def prefilter(image, kind: str, degrees: float) -> np.ndarray:
    """The map smoothed by a ``kind`` filter of angular width ``degrees`` (module docstring).

    ``image`` is ``(H, 2H)`` or ``(H, 2H, C)`` (each channel filtered alike);
    the result has its shape, float64. ``degrees = 0`` returns a copy.
    """
    if kind not in FILTER_KINDS:
        raise ValueError(f"prefilter kind must be one of {FILTER_KINDS}, got {kind!r}")
    degrees = check_nonnegative(degrees, "degrees")
    img, flat = _as_channels(image)
    if degrees == 0.0:
        out = img.copy()
    else:
        out = _filtered(img, kind, np.radians(degrees))
        if not np.any(img < 0):  # the weights are >= 0: only FFT rounding can go below 0
            np.maximum(out, 0.0, out=out)
    return out[..., 0] if flat else out


def resample(image, height: int) -> np.ndarray:
    """The map at ``height`` rows (``2 height`` columns): solid-angle block averages or a bilinear lookup."""
    img, flat = _as_channels(image)
    height = check_integer(height, "height", low=1)
    H, W, C = img.shape
    if height == H:
        out = img.copy()
    elif height < H and H % height == 0:
        k = H // height
        w = pixel_solid_angles(H, W)[..., None]
        num = (img * w).reshape(height, k, 2 * height, k, C).sum(axis=(1, 3))
        out = num / w.reshape(height, k, 2 * height, k, 1).sum(axis=(1, 3))
    else:
        d = pixel_directions(height, 2 * height).reshape(-1, 3)
        out = np.stack([EquirectLookup(img[..., c])(d).reshape(height, 2 * height) for c in range(C)], axis=-1)
    return out[..., 0] if flat else out


def coefficient_band_limit(coefficients, tolerance: float) -> np.ndarray:
    """The band limit ``B`` of SH coefficients: the smallest ``l`` whose higher degrees hold no energy.

    With ``E(l) = sum_{l' <= l} sum_m c_{l'm}^2`` (prefix sums over the degrees
    ``0 .. lmax`` of the ``(lmax+1)^2`` rows of ``coefficients``), ``B`` is the
    smallest ``l`` with ``E(lmax) - E(l) <= tolerance * E(lmax)``: the relative
    energy of the degrees above ``B`` is at most ``tolerance``. A constant map
    has ``B = 0``; so has an all-zero one (no energy anywhere). ``B = lmax``
    means no band limit was found up to the reference's degree. Extra axes of
    ``coefficients`` (e.g. one column per scene) give one ``B`` each.
    """
    c = np.asarray(coefficients, dtype=np.float64)
    lmax = int(round(np.sqrt(c.shape[0] if c.ndim else 0))) - 1
    if c.ndim == 0 or lmax < 0 or (lmax + 1) ** 2 != c.shape[0] or not np.isfinite(c).all():
        raise ValueError(f"coefficients must be finite with (lmax+1)^2 rows, got shape {c.shape}")
    if not (np.isfinite(tolerance) and 0 <= tolerance < 1):
        raise ValueError(f"tolerance must lie in [0, 1), got {tolerance!r}")
    energy = prefix_sums(c**2, lmax)  # (lmax+1, ...)
    above = energy[-1] - energy  # energy of the degrees above l
    return np.argmax(above <= tolerance * energy[-1], axis=0)
