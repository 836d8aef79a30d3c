"""Equirectangular (latitude-longitude) maps: pixel grid, solid angles, lookup.

Follows the convention of :mod:`gpcore.sphere`: row ``i`` of an ``H``-row map
sits at ``theta = (i + 0.5) pi / H``, column ``j`` at ``phi = (j + 0.5) 2 pi / W``.
"""

from __future__ import annotations

import numpy as np

from ._checks import check_unit_vectors
from .sphere import angles_from_directions, directions_from_angles

__all__ = [
    "pixel_angles",
    "pixel_directions",
    "pixel_solid_angles",
    "pixel_coordinates",
    "EquirectLookup",
    "luminance",
]

# Rec. 709 / sRGB primaries, linear light: the luminance Y of a linear RGB map
LUMINANCE_WEIGHTS = np.array([0.2126, 0.7152, 0.0722])


def luminance(rgb: np.ndarray) -> np.ndarray:
    """Linear luminance ``Y = 0.2126 R + 0.7152 G + 0.0722 B`` of an ``(..., 3)`` array."""
    rgb = np.asarray(rgb, dtype=np.float64)
    return rgb @ LUMINANCE_WEIGHTS


def pixel_angles(height: int, width: int) -> tuple[np.ndarray, np.ndarray]:
    """``(theta, phi)`` of pixel centres, each of shape ``(height, width)``."""
    theta = (np.arange(height) + 0.5) * (np.pi / height)
    phi = (np.arange(width) + 0.5) * (2.0 * np.pi / width)
    return np.meshgrid(theta, phi, indexing="ij")


def pixel_directions(height: int, width: int) -> np.ndarray:
    """Unit vectors of pixel centres, shape ``(height, width, 3)``."""
    theta, phi = pixel_angles(height, width)
    return directions_from_angles(theta, phi)


def pixel_solid_angles(height: int, width: int) -> np.ndarray:
    """Exact solid angle of each pixel, ``(height, width)``; they sum to ``4 pi``.

    A pixel of row ``i`` spans ``dphi (cos theta_i^top - cos theta_i^bottom)``.
    """
    edges = np.arange(height + 1) * (np.pi / height)
    band = np.cos(edges[:-1]) - np.cos(edges[1:])
    return np.repeat((band * (2.0 * np.pi / width))[:, None], width, axis=1)


def pixel_coordinates(dirs, height: int, width: int) -> tuple[np.ndarray, np.ndarray]:
    """Continuous pixel coordinates ``(row, col)`` of directions.

    Pixel centres sit at integer coordinates: the centre of pixel ``(i, j)``
    maps to ``(i, j)``; ``row`` lies in ``[-0.5, height - 0.5]`` and ``col``
    in ``[-0.5, width - 0.5)``.
    """
    theta, phi = angles_from_directions(dirs)
    return theta * (height / np.pi) - 0.5, phi * (width / (2.0 * np.pi)) - 0.5


class EquirectLookup:
    """Bilinear interpolation of an equirect map at arbitrary directions.

    Wraps in ``phi``. In the polar caps (above the first or below the last
    row of pixel centres) it interpolates linearly in ``theta`` between the
    row (bilinear in ``phi``) and the pole value, the mean of that row: the
    interpolant is continuous everywhere, single-valued at the poles, and
    exact for maps sampled from a function linear in ``theta`` between the
    outer row centres.

    Parameters
    ----------
    image : array ``(H, W)`` or ``(H, W, C)``
        Map values; ``W`` must be even (``W = 2 H`` for a standard map).
    """

    def __init__(self, image: np.ndarray):
        img = np.asarray(image, dtype=np.float64)
        if img.ndim not in (2, 3):
            raise ValueError(f"image must be (H, W) or (H, W, C), got shape {img.shape}")
        h, w = img.shape[:2]
        if w < 2 or h < 1:
            raise ValueError(f"image must be at least 1x2 pixels, got shape {img.shape}")
        self.height, self.width = h, w
        self._image = img
        self._poles = (img[0].mean(axis=0), img[-1].mean(axis=0))

    @property
    def image(self) -> np.ndarray:
        """The map's values, float64, ``(H, W)`` or ``(H, W, C)`` (read only: a view)."""
        view = self._image.view()
        view.flags.writeable = False
        return view

    @classmethod
    def stacked(cls, lookups) -> "EquirectLookup | None":
        """One lookup of ``(H, W, S)`` for ``S`` single-channel lookups of one size, or ``None``.

        ``stacked(lookups)(d)[:, s]`` equals ``lookups[s](d)`` up to the rounding
        of the pole means, and the pixel coordinates of ``d`` are computed once
        for all maps. ``None`` when a lookup is not a 2-D :class:`EquirectLookup`
        or the sizes differ.
        """
        lookups = list(lookups)
        if not lookups or not all(isinstance(f, cls) and f._image.ndim == 2 for f in lookups):
            return None
        if len({f._image.shape for f in lookups}) != 1:
            return None
        return cls(np.stack([f._image for f in lookups], axis=-1))

    def __call__(self, dirs) -> np.ndarray:
        d = check_unit_vectors(dirs, atol=1e-5)
        h, w, img = self.height, self.width, self._image
        row, col = pixel_coordinates(d, h, w)
        c0 = np.floor(col).astype(np.intp)
        fc = col - c0
        c0 %= w
        c1 = (c0 + 1) % w
        r0 = np.clip(np.floor(row).astype(np.intp), 0, max(h - 2, 0))
        r1 = np.minimum(r0 + 1, h - 1)
        fr = np.clip(row - r0, 0.0, 1.0)
        # blending weights toward the pole values inside the caps (0 elsewhere)
        north = np.clip(-2.0 * row, 0.0, 1.0)
        south = np.clip(2.0 * (row - (h - 1)), 0.0, 1.0)
        if img.ndim == 3:
            fc, fr, north, south = fc[:, None], fr[:, None], north[:, None], south[:, None]
        top = img[r0, c0] * (1 - fc) + img[r0, c1] * fc
        bot = img[r1, c0] * (1 - fc) + img[r1, c1] * fc
        value = top * (1 - fr) + bot * fr
        value = value * (1 - north) + self._poles[0] * north
        return value * (1 - south) + self._poles[1] * south
