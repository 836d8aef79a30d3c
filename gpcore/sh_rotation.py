"""Rotation of real SH coefficients, and the fast GP rotation of eq 35.

Convention. For a rotation matrix ``R`` let ``D(R)`` be the block-diagonal
orthogonal matrix with ``b(R x) = D(R) b(x)`` for the real SH vector ``b`` of
:mod:`gpcore.sh` (one ``(2l+1) x (2l+1)`` block ``D_l`` per degree, a real
Wigner-D matrix). If ``c`` are the coefficients of ``f`` then ``D(R) c`` are
those of the rotated function ``x -> f(R^T x)``; :func:`rotate` computes this.

Three ways to get ``D(R) c``:

- :func:`rotate_z` -- a rotation by ``angle`` about +z, closed form. With
  ``Y_l^{m} ~ cos(m phi)`` and ``Y_l^{-m} ~ sin(m phi)`` (``m > 0``), the pair
  ``(c_{l,m}, c_{l,-m})`` turns by ``m angle``::

      c'_{l,m}  = cos(m a) c_{l,m} - sin(m a) c_{l,-m}
      c'_{l,-m} = sin(m a) c_{l,m} + cos(m a) c_{l,-m}

- :func:`wigner_blocks` with ``method="recursion"``: the Ivanic-Ruedenberg
  recursion (J. Phys. Chem. 100, 6342, 1996; erratum 102, 9099, 1998),
  ``D_l`` from ``D_{l-1}`` and ``D_1`` in ``O(l^2)`` per band.
- :func:`wigner_blocks` with ``method="quadrature"``: the re-projection
  ``D_l = int b_l(R x) b_l(x)^T dw`` by a product Gauss-Legendre x uniform
  azimuth rule that is exact for polynomials of degree ``2 lmax`` (so ``D`` is
  exact up to rounding): an independent reference.

Eq 35 (:func:`fast_rotation_check`): for the GP estimate
``c* = c_bar + G B alpha`` rotating the *sample set* (``x_i -> R x_i``) with
``alpha`` kept gives the rotated coefficients without any Wigner matrix,
``D(R) c* = c_bar + G B(R X) alpha`` (``G`` is constant within a band and
``c_bar`` has only the rotation-invariant constant term).
"""

from __future__ import annotations

import time

import numpy as np
from scipy.special import roots_legendre

from . import sh, spectral
from ._checks import check_integer, check_rotation, check_sh_coefficients
from .sh_gp import coefficients_from_fit

__all__ = [
    "rotate_z",
    "wigner_blocks",
    "rotate",
    "exact_sphere_quadrature",
    "fast_rotation_check",
    "ROTATION_METHODS",
]

ROTATION_METHODS = ("recursion", "quadrature")


def rotate_z(coeffs, angles) -> np.ndarray:
    """Coefficients of ``f`` rotated by ``angles`` about +z (closed form, see module doc).

    ``coeffs`` has the SH index first, shape ``(M, ...)``. A scalar angle
    returns the shape of ``coeffs``; an array of angles ``(a,)`` appends an
    axis: ``out[..., j]`` is the rotation by ``angles[j]``.
    """
    c, lmax = check_sh_coefficients(coeffs)
    ang = np.asarray(angles, dtype=np.float64)
    if ang.ndim > 1 or not np.all(np.isfinite(ang)):
        raise ValueError(f"angles must be a finite scalar or 1-D array, got shape {ang.shape}")
    scalar = ang.ndim == 0
    ang = np.atleast_1d(ang)
    l = sh.degree_of_index(lmax)
    m = np.arange(c.shape[0]) - l * l - l
    partner = l * l + l - m  # index of (l, -m)
    mm = np.abs(m)[(slice(None),) + (None,) * (c.ndim - 1) + (None,)] * ang
    cos, sin = np.cos(mm), np.sin(mm)
    sign = np.where(m > 0, -1.0, 1.0)[(slice(None),) + (None,) * c.ndim]
    out = cos * c[..., None] + sign * sin * c[partner][..., None]
    return out[..., 0] if scalar else out


def exact_sphere_quadrature(degree: int) -> tuple[np.ndarray, np.ndarray]:
    """Nodes ``(q, 3)`` and weights ``(q,)`` integrating spherical polynomials of ``degree`` exactly.

    Gauss-Legendre in ``z = cos theta`` with ``floor(degree/2) + 1`` nodes
    (exact to degree ``degree + 1`` in ``z``) times ``degree + 1`` equispaced
    azimuths (exact for trigonometric polynomials of order ``degree``).
    """
    degree = check_integer(degree, "degree")
    z, wz = roots_legendre(degree // 2 + 1)
    nphi = degree + 1
    phi = 2.0 * np.pi * np.arange(nphi) / nphi
    s = np.sqrt(1.0 - z * z)
    dirs = np.stack(
        [np.outer(s, np.cos(phi)), np.outer(s, np.sin(phi)), np.repeat(z[:, None], nphi, 1)], axis=-1
    ).reshape(-1, 3)
    weights = np.repeat(wz * (2.0 * np.pi / nphi), nphi)
    return dirs, weights


def _band_one(R: np.ndarray) -> np.ndarray:
    """``D_1``: ``b_1 ~ (y, z, x)``, so ``D_1[i, j] = R[p_i, p_j]`` with ``p = (1, 2, 0)``."""
    p = [1, 2, 0]
    return R[np.ix_(p, p)]


def _ivanic_ruedenberg(R: np.ndarray, lmax: int) -> list[np.ndarray]:
    """Blocks ``D_0 .. D_lmax`` by the Ivanic-Ruedenberg recursion, vectorised per band."""
    blocks = [np.ones((1, 1))]
    if lmax == 0:
        return blocks
    r1 = _band_one(R)
    blocks.append(r1)
    for l in range(2, lmax + 1):
        prev = blocks[-1]  # rows/cols a, b in [-(l-1), l-1] at offset l-1
        # P_i[a, b] for i in (-1, 0, 1), a in [-(l-1), l-1], b in [-l, l]
        P = np.empty((3, 2 * l - 1, 2 * l + 1))
        for i in range(3):
            P[i, :, 1:-1] = r1[i, 1] * prev
            P[i, :, -1] = r1[i, 2] * prev[:, -1] - r1[i, 0] * prev[:, 0]
            P[i, :, 0] = r1[i, 2] * prev[:, 0] + r1[i, 0] * prev[:, -1]
        m = np.arange(-l, l + 1)
        n = np.arange(-l, l + 1)
        am = np.abs(m)
        d0 = (m == 0).astype(float)
        denom = np.where(np.abs(n) < l, (l + n) * (l - n), 2 * l * (2 * l - 1)).astype(float)
        u = np.sqrt(np.outer((l + m) * (l - m), 1.0 / denom))
        v = 0.5 * np.sqrt(np.outer((1 + d0) * (l + am - 1) * (l + am), 1.0 / denom)) * (1 - 2 * d0)[:, None]
        w = -0.5 * np.sqrt(np.outer(np.maximum(l - am - 1, 0) * (l - am), 1.0 / denom)) * (1 - d0)[:, None]

        def rows(a):  # P row for index a in [-(l-1), l-1], clipped where the coefficient is 0
            return np.clip(a, -(l - 1), l - 1) + (l - 1)

        U = P[1][rows(m)]
        d1, dm1 = (m == 1).astype(float), (m == -1).astype(float)
        # V: m == 0: P1[1] + P-1[-1]; m > 0: sqrt(1+d_m1) P1[m-1] - (1-d_m1) P-1[-m+1];
        #    m < 0: (1-d_m-1) P1[m+1] + sqrt(1+d_m-1) P-1[-m-1]
        ia = np.where(m == 0, 1, np.where(m > 0, m - 1, m + 1))
        ib = np.where(m == 0, -1, np.where(m > 0, -m + 1, -m - 1))
        ca = np.where(m == 0, 1.0, np.where(m > 0, np.sqrt(1 + d1), 1 - dm1))
        cb = np.where(m == 0, 1.0, np.where(m > 0, -(1 - d1), np.sqrt(1 + dm1)))
        V = ca[:, None] * P[2][rows(ia)] + cb[:, None] * P[0][rows(ib)]
        # W: m > 0: P1[m+1] + P-1[-m-1]; m < 0: P1[m-1] - P-1[-m+1] (w = 0 at m = 0)
        ja = np.where(m > 0, m + 1, m - 1)
        jb = np.where(m > 0, -m - 1, -m + 1)
        cw = np.where(m > 0, 1.0, -1.0)
        W = P[2][rows(ja)] + cw[:, None] * P[0][rows(jb)]
        blocks.append(u * U + v * V + w * W)
    return blocks


def _quadrature_blocks(R: np.ndarray, lmax: int) -> list[np.ndarray]:
    """``D_l = sum_q w_q b_l(R x_q) b_l(x_q)^T`` with an exact rule of degree ``2 lmax``."""
    x, wq = exact_sphere_quadrature(2 * lmax)
    B = sh.real_sh(lmax, x)
    BR = sh.real_sh(lmax, x @ R.T)
    blocks = []
    for l in range(lmax + 1):
        band = slice(l * l, (l + 1) * (l + 1))
        blocks.append((BR[:, band] * wq[:, None]).T @ B[:, band])
    return blocks


def wigner_blocks(lmax: int, R, method: str = "recursion") -> list[np.ndarray]:
    """Real Wigner-D blocks ``[D_0, ..., D_lmax]`` with ``b_l(R x) = D_l b_l(x)``.

    ``method="recursion"`` (Ivanic-Ruedenberg, fast) or ``"quadrature"``
    (exact re-projection, the reference). Each ``D_l`` is orthogonal.
    """
    lmax = check_integer(lmax, "lmax")
    R = check_rotation(R)
    if method == "recursion":
        return _ivanic_ruedenberg(R, lmax)
    if method == "quadrature":
        return _quadrature_blocks(R, lmax)
    raise ValueError(f"method must be one of {ROTATION_METHODS}, got {method!r}")


def rotate(coeffs, R=None, method: str = "recursion", blocks=None) -> np.ndarray:
    """``D(R) c``: coefficients of ``x -> f(R^T x)`` from those of ``f``, shape ``(M, ...)``.

    Pass precomputed ``blocks`` (from :func:`wigner_blocks`) instead of ``R``
    to rotate many coefficient sets by the same rotation.
    """
    c, lmax = check_sh_coefficients(coeffs)
    if blocks is None:
        if R is None:
            raise ValueError("rotate needs R or blocks")
        blocks = wigner_blocks(lmax, R, method)
    if len(blocks) < lmax + 1:
        raise ValueError(f"blocks cover degree {len(blocks) - 1} < lmax = {lmax}")
    out = np.empty_like(c)
    for l in range(lmax + 1):
        band = slice(l * l, (l + 1) * (l + 1))
        out[band] = np.tensordot(blocks[l], c[band], axes=(1, 0))
    return out


#: runs of each path per rotation, the least timed: a run preempted once (a rotation 3.5 times its
#: neighbours at L = 50 in a paper run) would otherwise decide the paired speed claim
TIMING_REPEATS = 3


def fast_rotation_check(gp, rotations, lmax_list) -> tuple[list[dict], list[dict]]:
    """Eq 35 against Wigner-D rotation of the GP coefficients, per ``L`` in ``lmax_list``: ``(rows, times)``.

    ``gp`` is a fitted :class:`gpcore.regression.GaussianProcess` (one data
    column). For each rotation ``R``: ``c*`` of the rotated sample set by eq 35
    (:func:`gpcore.sh_gp.coefficients_from_fit` with ``rotation=R``: ``alpha``
    kept, ``B`` recomputed at ``R X``) versus ``D(R) c*`` by the
    Ivanic-Ruedenberg recursion and by the exact quadrature. ``rows`` has one
    row per ``L``: the largest relative differences ``|a - b| / |c*|`` over the
    rotations and the median wall time per rotation of each path (the Wigner
    paths include building ``D(R)``); ``times`` one row per ``(L, rotation,
    method)`` with its wall time ``ms`` (the least of :data:`TIMING_REPEATS`
    runs), so that the paths can be compared paired over the rotations.
    """
    rows, timed = [], []
    rotations = [check_rotation(R) for R in rotations]
    for L in lmax_list:
        a = spectral.legendre_coefficients(gp.kernel, int(L))
        c = coefficients_from_fit(gp, int(L), coefficients=a)
        norm = np.linalg.norm(c)
        times = {m: [] for m in ("eq35",) + ROTATION_METHODS}
        diff = {"eq35_vs_recursion": 0.0, "eq35_vs_quadrature": 0.0, "recursion_vs_quadrature": 0.0}
        for R in rotations:
            out = {}
            for m in times:
                best = np.inf
                for _ in range(TIMING_REPEATS):
                    t0 = time.perf_counter()
                    if m == "eq35":
                        out[m] = coefficients_from_fit(gp, int(L), rotation=R, coefficients=a)
                    else:
                        out[m] = rotate(c, R, m)
                    best = min(best, time.perf_counter() - t0)
                times[m].append(best)
            for key in diff:
                p, q = key.split("_vs_")
                diff[key] = max(diff[key], float(np.linalg.norm(out[p] - out[q]) / norm))
        rows.append(
            {
                "L": int(L),
                "n": int(len(gp.X)),
                "rotations": len(rotations),
                **{f"rel_diff_{k}": v for k, v in diff.items()},
                **{f"ms_per_rotation_{k}": 1e3 * float(np.median(v)) for k, v in times.items()},
            }
        )
        timed += [{"L": int(L), "rotation": i, "method": m, "ms": 1e3 * v[i]}
                  for m, v in times.items() for i in range(len(rotations))]
    return rows, timed
