"""Tone-mapped previews of HDR equirect maps: PNG files and a titled contact sheet.

The operator is global (the same curve for every pixel), so previews of
different maps are comparable and nothing is hidden by local adaptation:

* exposure ``a = 0.18 / Y_key``, ``Y_key`` the log-average luminance
  ``exp(mean log Y)`` over pixels between the 1st and 99th percentile of the
  positive luminances (robust to a black background and to a sun);
* Reinhard et al. (2002) eq. 4 on luminance, ``Y_d = Y (1 + Y / Y_w^2) / (1 + Y)``
  with ``Y = a Y_in`` and the white point ``Y_w`` the scaled 99.9th percentile
  (at least 1), applied to RGB by the ratio ``Y_d / Y`` (hue preserved);
* clip to ``[0, 1]``, sRGB transfer function, 8 bits.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from gpcore.equirect import luminance

__all__ = ["tonemap", "write_preview", "contact_sheet", "auto_exposure", "dynamic_range"]

_KEY = 0.18


def _check_rgb(rgb) -> np.ndarray:
    a = np.asarray(rgb, dtype=np.float64)
    if a.ndim != 3 or a.shape[2] != 3:
        raise ValueError(f"rgb must have shape (H, W, 3), got {a.shape}")
    bad = ~np.isfinite(a)
    if bad.any():
        raise ValueError(f"rgb has {int(bad.sum())} non-finite value(s)")
    return a


def auto_exposure(y: np.ndarray) -> float:
    """``0.18 / exp(mean log Y)`` over positive luminances within their 1st..99th percentile (1 if none)."""
    y = y[y > 0]
    if y.size == 0:
        return 1.0
    lo, hi = np.percentile(y, [1.0, 99.0])
    core = y[(y >= lo) & (y <= hi)]
    return float(_KEY / np.exp(np.mean(np.log(core))))


def dynamic_range(rgb) -> float:
    """Peak-to-median luminance ratio (``inf`` if the median is 0 and the peak is not)."""
    y = luminance(_check_rgb(rgb))
    peak, med = float(y.max()), float(np.median(y))
    if med > 0:
        return peak / med
    return np.inf if peak > 0 else 1.0


def _srgb_oetf(v: np.ndarray) -> np.ndarray:
    """IEC 61966-2-1: ``12.92 v`` below 0.0031308, else ``1.055 v^(1/2.4) - 0.055``."""
    return np.where(v <= 0.0031308, 12.92 * v, 1.055 * np.power(v, 1.0 / 2.4) - 0.055)


def tonemap(rgb: np.ndarray, exposure: float | None = None) -> np.ndarray:
    """Tone-map linear RGB ``(H, W, 3)`` to sRGB ``uint8`` (see module docstring).

    Negative values are treated as 0. ``exposure`` multiplies the radiance
    before the curve; ``None`` picks it from the luminance (:func:`auto_exposure`).
    """
    a = np.maximum(_check_rgb(rgb), 0.0)
    y_in = luminance(a)
    if exposure is None:
        exposure = auto_exposure(y_in)
    elif not (np.isfinite(exposure) and exposure > 0):
        raise ValueError(f"exposure must be positive and finite, got {exposure!r}")
    y = np.minimum(exposure * y_in, 1e150)  # keeps Y / Y_w^2 finite for absurd inputs
    white = max(1.0, float(np.percentile(y, 99.9)))
    ratio = exposure * (1.0 + y / white**2) / (1.0 + y)  # Y_d / Y_in, finite at Y = 0
    out = np.clip(a * ratio[..., None], 0.0, 1.0)
    return np.round(255.0 * _srgb_oetf(out)).astype(np.uint8)


def write_preview(rgb: np.ndarray, path) -> None:
    """Write the tone-mapped map as an 8-bit RGB PNG at ``path`` (one pixel per map pixel)."""
    from matplotlib.image import imsave

    imsave(Path(path), tonemap(rgb), format="png")


def contact_sheet(items: list[tuple[str, np.ndarray]], path, ncols: int = 4) -> None:
    """Save a PNG grid of tone-mapped maps, each titled ``name`` and ``peak/median`` luminance.

    ``items`` is a non-empty list of ``(name, rgb)``; each map gets its own
    auto exposure.
    """
    if not items:
        raise ValueError("items must hold at least one (name, rgb) pair")
    if isinstance(ncols, bool) or int(ncols) != ncols or ncols < 1:
        raise ValueError(f"ncols must be a positive integer, got {ncols!r}")
    ncols = min(int(ncols), len(items))
    nrows = -(-len(items) // ncols)
    fig = Figure(figsize=(4.0 * ncols, 2.35 * nrows), dpi=150)
    FigureCanvasAgg(fig)
    for k, (name, rgb) in enumerate(items):
        ax = fig.add_subplot(nrows, ncols, k + 1)
        ax.imshow(tonemap(rgb), interpolation="nearest")
        ax.set_title(f"{name}   peak/median {dynamic_range(rgb):.3g}", fontsize=9)
        ax.set_axis_off()
    fig.tight_layout()
    fig.savefig(Path(path), format="png")
