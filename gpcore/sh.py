"""Real orthonormal spherical harmonics and inner-product integration (IPI).

Convention (checked in ``tests/test_sh.py`` against an independent Legendre
recurrence, against scipy's complex ``sph_harm_y`` and by the closed forms of
degree 1). With the direction convention of :mod:`gpcore.sphere`
(``x = (sin t cos p, sin t sin p, cos t)``, ``t`` from +z, ``p`` from +x
toward +y), for ``0 <= l``, ``-l <= m <= l``::

    Y_l^0        = N_l^0 P_l^0(cos t)
    Y_l^m        = sqrt(2) N_l^m P_l^m(cos t) cos(m p)      (m > 0)
    Y_l^{-m}     = sqrt(2) N_l^m P_l^m(cos t) sin(m p)      (m > 0)
    N_l^m        = sqrt((2 l + 1) / (4 pi) (l - m)! / (l + m)!)

where ``P_l^m`` is the associated Legendre function **without** the
Condon-Shortley phase, ``P_m^m(z) = (2m - 1)!! (1 - z^2)^(m/2) >= 0``.
So just off the north pole ``Y_l^m > 0`` at azimuth ``p = 0`` for ``m > 0``
and at ``p = pi / (2 |m|)`` for ``m < 0``; in degree 1,
``(Y_1^-1, Y_1^0, Y_1^1) = sqrt(3 / (4 pi)) (y, z, x)``. In terms of the
complex harmonics of ``scipy.special.sph_harm_y`` (which carry the
Condon-Shortley phase), ``Y_l^m = sqrt(2) (-1)^m Re Y_l^m`` for ``m > 0`` and
``Y_l^{-m} = sqrt(2) (-1)^m Im Y_l^m``. Real-SH conventions that keep the
Condon-Shortley phase differ from this one by ``(-1)^m``, which changes the sign
of odd-``m`` coefficients but neither orthonormality, the addition theorem nor
any error norm. The functions are orthonormal on the sphere and satisfy the
addition theorem (eq 28)::

    sum_m Y_l^m(x) Y_l^m(y) = (2 l + 1) / (4 pi) P_l(x . y).

Coefficient ``f_lm`` sits at the 0-based index ``i = l^2 + l + m`` (the paper's
``c_i`` with ``i = l^2 + l + m + 1``, eq 27), ``M = (L + 1)^2`` of them up to
degree ``L``. Because of this order the coefficients up to degree ``L`` are
a prefix of those up to any larger degree.

The basis is computed by sphericart (``SphericalHarmonics(lmax).compute``),
whose output is exactly this convention. A sphericart calculator holds
scratch buffers, so one is kept per ``lmax`` *per thread*. Large point sets
are processed in row blocks of about ``_BLOCK_BYTES`` of basis values, so no
function here materialises an ``(n, M)`` matrix larger than that except
:func:`real_sh`, which returns it.
"""

from __future__ import annotations

import threading

import numpy as np
import sphericart
from scipy.special import roots_legendre

from ._checks import (
    check_integer,
    check_rotation,
    check_sh_coefficients,
    check_unit_vectors,
    check_values,
    check_weights,
)
from .equirect import EquirectLookup
from .sphere import directions_from_angles, fibonacci_sphere

__all__ = [
    "n_coefficients",
    "sh_index",
    "degree_of_index",
    "real_sh",
    "ipi_coefficients",
    "evaluate",
    "reference_coefficients",
    "equirect_quadrature_coefficients",
]

# bytes of basis values built at once inside ipi_coefficients/evaluate/reference
_BLOCK_BYTES = 64 * 2**20

_local = threading.local()


def n_coefficients(lmax: int) -> int:
    """Number of SH coefficients up to degree ``lmax``: ``M = (lmax + 1)^2``."""
    return (check_integer(lmax, "lmax") + 1) ** 2


def sh_index(l, m):
    """0-based index ``l^2 + l + m`` of ``Y_l^m``; ``l`` and ``m`` may be arrays.

    Requires integers with ``l >= 0`` and ``|m| <= l``. Returns a Python
    ``int`` for scalar input and an integer array otherwise.
    """
    la, ma = np.asarray(l), np.asarray(m)
    for arr, name in ((la, "l"), (ma, "m")):
        if arr.dtype == bool or not np.issubdtype(arr.dtype, np.integer):
            raise ValueError(f"{name} must be integer, got dtype {arr.dtype}")
    if np.any(la < 0):
        raise ValueError("l must be >= 0")
    if np.any(np.abs(ma) > la):
        raise ValueError("m must satisfy |m| <= l")
    idx = la * la + la + ma
    return int(idx) if idx.ndim == 0 else idx.astype(np.intp)


def degree_of_index(lmax) -> np.ndarray:
    """Degree ``l`` of each of the ``(lmax + 1)^2`` indices (``l`` repeated ``2l + 1`` times)."""
    lmax = check_integer(lmax, "lmax")
    degrees = np.arange(lmax + 1)
    return np.repeat(degrees, 2 * degrees + 1)


def real_sh(lmax: int, dirs) -> np.ndarray:
    """Basis matrix ``B[j, i] = Y_i(x_j)``, shape ``(n, (lmax + 1)^2)``, float64.

    ``Y_i`` is the real orthonormal harmonic of index ``i = l^2 + l + m`` in
    the convention of the module docstring (the rows of the paper's ``B`` are
    ``b(x_j)^t``, eq 27). ``dirs`` must be ``(n, 3)`` unit vectors (to the
    tolerance of :func:`gpcore.sphere.check_unit_vectors`); they are promoted
    to float64 and ``Y`` is evaluated at ``x / |x|`` (sphericart normalises).
    Safe to call from several threads (one sphericart calculator per thread).
    """
    lmax = check_integer(lmax, "lmax")
    dirs = check_unit_vectors(dirs, "dirs")
    return _basis(lmax, dirs)


def ipi_coefficients(dirs, values, lmax, weights=None, basis=None) -> np.ndarray:
    """Inner-product integration: ``c_i = sum_j w_j f(x_j) Y_i(x_j)``.

    A quadrature of ``f_lm = int f Y_l^m dw``. ``weights`` defaults to the
    equal-area QMC weight ``4 pi / n``. ``values`` of shape ``(n,)`` gives
    ``((lmax + 1)^2,)`` coefficients; ``(n, k)`` gives ``((lmax + 1)^2, k)``,
    one column per column of ``values``. ``basis``, when the caller holds it,
    is ``real_sh(lmax, dirs)`` (then used whole instead of built by row blocks).
    """
    lmax = check_integer(lmax, "lmax")
    dirs = check_unit_vectors(dirs, "dirs", nonempty=True)
    n = len(dirs)
    values = check_values(values, n, "values")
    weights = check_weights(weights, n)
    out = np.zeros((n_coefficients(lmax),) + values.shape[1:])
    if basis is None:
        _accumulate(out, lmax, dirs, values, weights)
    elif np.shape(basis) != (n, len(out)):
        raise ValueError(f"basis must be real_sh(lmax, dirs), shape ({n}, {len(out)}), got {np.shape(basis)}")
    else:
        out += basis.T @ _weighted(values, weights)
    return out


def evaluate(coeffs, dirs) -> np.ndarray:
    """Synthesis ``f_L(x) = b(x)^t c = sum_i c_i Y_i(x)`` (eq 27).

    ``coeffs`` has ``M = (L + 1)^2`` rows (``(M,)`` or ``(M, k)``); returns
    ``(n,)`` or ``(n, k)``.
    """
    coeffs, lmax = check_sh_coefficients(coeffs, max_ndim=2)
    dirs = check_unit_vectors(dirs, "dirs")
    out = np.empty((len(dirs),) + coeffs.shape[1:])
    for rows in _row_blocks(len(dirs), lmax):
        out[rows] = _basis(lmax, dirs[rows]) @ coeffs
    return out


def reference_coefficients(lookup, lmax, n, chunk=100_000, rotation=None) -> np.ndarray:
    """QMC reference coefficients (Section 5.3): IPI on ``n`` spherical Fibonacci points.

    ``c_i = (4 pi / n) sum_j f(R x_j) Y_i(R x_j)`` with ``x_j`` the Fibonacci
    set of :func:`gpcore.sphere.fibonacci_sphere`, ``R = rotation`` (identity
    by default; rotating the set decorrelates it from the map's pixel grid)
    and ``f = lookup``, a callable mapping ``(m, 3)`` unit vectors to ``(m,)``
    (or ``(m, k)``) finite values, e.g. :class:`gpcore.equirect.EquirectLookup`.
    Points are generated, looked up and projected ``chunk`` at a time, so memory
    is bounded independently of ``n`` (the paper uses ``n = 1.5e6``, ``L = 50``).
    Equals ``ipi_coefficients(fibonacci_sphere(n) @ R.T, lookup(...), lmax)``
    up to rounding.
    """
    if not callable(lookup):
        raise ValueError("lookup must be callable (m, 3) -> (m,)")
    lmax = check_integer(lmax, "lmax")
    n = check_integer(n, "n", low=1, integral_float=True)
    chunk = check_integer(chunk, "chunk", low=1, integral_float=True)
    rotation = None if rotation is None else check_rotation(rotation, "rotation")
    weight = 4.0 * np.pi / n
    out = None
    for start in range(0, n, chunk):
        stop = min(n, start + chunk)
        pts = fibonacci_sphere(n, start, stop)
        if rotation is not None:
            pts = pts @ rotation.T
        vals = check_values(lookup(pts), stop - start, "lookup(dirs)")
        if out is None:
            out = np.zeros((n_coefficients(lmax),) + vals.shape[1:])
        elif vals.shape[1:] != out.shape[1:]:
            raise ValueError(
                f"lookup(dirs) changed shape between chunks: {vals.shape[1:]} vs {out.shape[1:]}"
            )
        _accumulate(out, lmax, pts, vals, np.full(stop - start, weight))
    return out


# --------------------------------------------------------------------------- helpers


def _calculator(lmax: int):
    """The sphericart calculator for ``lmax`` of the calling thread (cached)."""
    cache = getattr(_local, "calculators", None)
    if cache is None:
        cache = _local.calculators = {}
    calc = cache.get(lmax)
    if calc is None:
        calc = cache[lmax] = sphericart.SphericalHarmonics(lmax)
    return calc


def _basis(lmax: int, dirs: np.ndarray) -> np.ndarray:
    """sphericart on validated float64 unit vectors."""
    return _calculator(lmax).compute(np.ascontiguousarray(dirs, dtype=np.float64))


def _row_blocks(n: int, lmax: int):
    rows = max(1, _BLOCK_BYTES // (8 * (lmax + 1) ** 2))
    for start in range(0, n, rows):
        yield slice(start, min(n, start + rows))


def _weighted(values, weights):
    return values * (weights if values.ndim == 1 else weights[:, None])


def _accumulate(out, lmax, dirs, values, weights):
    """``out += B^T (w * values)`` over row blocks of ``dirs``."""
    wv = _weighted(values, weights)
    for rows in _row_blocks(len(dirs), lmax):
        out += _basis(lmax, dirs[rows]).T @ wv[rows]


def equirect_quadrature_coefficients(image, lmax: int, nodes: int = 2) -> np.ndarray:
    """SH coefficients of the bilinear interpolant of an equirect map (the reference's check).

    :class:`gpcore.equirect.EquirectLookup` is bilinear in ``(theta, phi)``
    between pixel centres (and across the poles), so integrating ``f Y_lm``
    with ``nodes`` Gauss-Legendre points per cell in ``theta`` (cells between
    row centres plus the two polar caps, weight ``sin theta``) and in ``phi``
    (cells between column centres) is exact up to the variation of ``Y_lm``
    within a cell. Separable: ``Y_l^m = Lambda_l^|m|(theta) trig_m(phi)``
    (module :mod:`gpcore.sh`), so ``c_lm = sum_k w_k Lambda(theta_k)
    sum_j w_j f(theta_k, phi_j) trig_m(phi_j)``; cost ``O(nodes^2 H W L)``.
    """
    img = np.asarray(image, dtype=np.float64)
    if img.ndim != 2 or not np.all(np.isfinite(img)):
        raise ValueError(f"image must be a finite (H, W) array, got shape {img.shape}")
    lmax = check_integer(lmax, "lmax")
    nodes = check_integer(nodes, "nodes", low=1, integral_float=True)
    lookup = EquirectLookup(img)
    H, W = img.shape
    g, gw = roots_legendre(nodes)

    def cells(edges):
        a, b = edges[:-1, None], edges[1:, None]
        return (0.5 * (a + b) + 0.5 * (b - a) * g).ravel(), (0.5 * (b - a) * gw).ravel()

    theta, wt = cells(np.concatenate([[0.0], (np.arange(H) + 0.5) * np.pi / H, [np.pi]]))
    phi, wp = cells((np.arange(W + 1) + 0.5) * 2.0 * np.pi / W)
    wt = wt * np.sin(theta)
    m = np.arange(lmax + 1)
    trig = np.concatenate([np.cos(np.outer(phi, m)), np.sin(np.outer(phi, m))], axis=1) * wp[:, None]
    fourier = np.empty((len(theta), 2 * (lmax + 1)))  # [cos | sin] projections per theta node
    rows = max(1, 2_000_000 // len(phi))
    for s in range(0, len(theta), rows):
        t = theta[s : s + rows]
        d = directions_from_angles(np.repeat(t, len(phi)), np.tile(phi, len(t)))
        fourier[s : s + rows] = lookup(d).reshape(len(t), len(phi)) @ trig
    deg = degree_of_index(lmax)
    order = np.arange(len(deg)) - deg * deg - deg
    lam = real_sh(lmax, directions_from_angles(theta, np.zeros_like(theta)))
    lam = lam[:, deg * deg + deg + np.abs(order)]  # Lambda_l^|m| (the m >= 0 column at phi = 0)
    col = np.where(order >= 0, np.abs(order), lmax + 1 + np.abs(order))
    return np.einsum("k,ki,ki->i", wt, lam, fourier[:, col])
