"""Spectral (Legendre) expansion of the isotropic kernels, Section 4.1.

An isotropic kernel on the sphere expands as (eq 16)

    k_z(z) = sum_l a_l (2l + 1) / (4 pi) P_l(z),     z = cos(theta) = x . y,

with the spectral density (eq 18)

    a_l = 2 pi int_{-1}^{1} k_z(z) P_l(z) dz,        k_z(z) = k(sqrt(2 - 2 z)).

``a_l >= 0`` for every ``l`` is what makes ``k`` positive semi-definite on the
sphere. How each kernel's ``a_l`` are computed:

- ``ks``: eq 19, ``a_l = 2 pi e^-g sqrt(2 pi / g) I_{l+1/2}(g)``, ``g = 1/ls^2``,
  through the exponentially scaled Bessel function (``ive``), so that small
  ``ls`` neither overflows nor loses precision. For large ``l`` the values
  underflow to exactly 0.
- ``kgd``: eqs 20, 21, ``a_0 = 0`` and for ``l >= 1``
  ``a_l = -4 pi G(1 - sg + l) G(1 + sg) / (G(1 + sg + l) G(1 - sg))``, evaluated
  in log space (``gammaln``) with the sign of ``G(1 - sg) < 0`` carried apart,
  accurate for ``l`` in the thousands. Asymptotically ``a_l ~ l^(-2 sg)``.
- ``kp0``, ``kp1``: no closed form (the paper integrates eq 18 numerically).
  With ``z = 1 - r^2/2``, ``a_l = 2 pi int_0^R k(r) P_l(1 - r^2/2) r dr``,
  ``R = min(ls, 2)``: the integrand is a polynomial in ``r`` of degree
  ``2l + 3`` (kp0) or ``2l + 6`` (kp1), so Gauss-Legendre with ``lmax + 6``
  nodes on ``[0, R]`` is exact up to rounding; every ``P_l`` comes from one
  three-term recurrence at the nodes. The absolute error is ~1e-15 of
  ``a_0``, so ``a_l`` far below that (kp1 past l ~ 1000) is rounding noise.

Use::

    >>> from gpcore import kernels, spectral
    >>> a = spectral.legendre_coefficients(kernels.make("kgd", sg=1.5), 200)
    >>> spectral.asymptotic_slope(a, 100, 200)      # ~ 2 sg = 3 (Figure 3)
"""

from __future__ import annotations

from collections import deque

import numpy as np
from numpy.polynomial import legendre as npleg
from scipy import special

from ._checks import check_integer, check_kernel, check_vector
from .kernels import Kernel

__all__ = ["legendre_coefficients", "legendre_series", "asymptotic_slope"]

# extra Gauss-Legendre nodes beyond lmax for kp0/kp1 (exactness needs lmax + 4)
_KP_EXTRA_NODES = 6
# most Newton steps for the Gauss-Legendre nodes (convergence is quadratic: a few suffice)
_NEWTON_MAX_STEPS = 20


def _ks_coefficients(ls: float, lmax: int) -> np.ndarray:
    """Eq 19 with ``e^-g I_nu(g) = ive(nu, g)``."""
    gamma = 1.0 / (ls * ls)
    nu = np.arange(lmax + 1) + 0.5
    return 2.0 * np.pi * np.sqrt(2.0 * np.pi / gamma) * special.ive(nu, gamma)


def _kgd_coefficients(sg: float, lmax: int) -> np.ndarray:
    """Eqs 20, 21 in log space; every Gamma argument but ``1 - sg`` is positive."""
    a = np.zeros(lmax + 1)
    l = np.arange(1, lmax + 1, dtype=np.float64)
    log_abs = (
        np.log(4.0 * np.pi)
        + special.gammaln(1.0 - sg + l)
        - special.gammaln(1.0 + sg + l)
        + special.gammaln(1.0 + sg)
        - special.gammaln(1.0 - sg)
    )
    a[1:] = -special.gammasgn(1.0 - sg) * np.exp(log_abs)
    return a


def _legendre_polynomials(z: np.ndarray, lmax: int):
    """Yield ``P_0(z), ..., P_lmax(z)``: ``(l + 1) P_{l+1} = (2l + 1) z P_l - l P_{l-1}``."""
    p_prev, p = np.ones_like(z), z
    yield p_prev
    for l in range(1, lmax + 1):
        yield p
        p_prev, p = p, ((2 * l + 1) * z * p - l * p_prev) / (l + 1)


def _gauss_legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    """``n``-point Gauss-Legendre nodes (ascending) and weights on ``[-1, 1]``.

    Newton's method on ``P_n`` from the usual cosine guesses, weights
    ``2 / ((1 - x^2) P_n'(x)^2)``: O(n^2) work. The worst (edge) weights
    are accurate to ~2e-11 relative at n = 1200 (against a long-double
    reference), where ``numpy.polynomial.legendre.leggauss`` (O(n^3) work)
    and ``scipy.special.roots_legendre`` give ~1e-8; the kp ``a_l`` are the
    more accurate for it (``test_kp0_on_whole_sphere_is_scaled_kgd``).
    """
    x = np.cos(np.pi * (np.arange((n + 1) // 2) + 0.75) / (n + 0.5))  # positive half
    for _ in range(_NEWTON_MAX_STEPS):
        p_nm1, p_n = deque(_legendre_polynomials(x, n), maxlen=2)
        dp = n * (x * p_n - p_nm1) / (x * x - 1.0)
        step = p_n / dp
        x = x - step
        if np.max(np.abs(step)) <= 4.0 * np.finfo(np.float64).eps:
            break
    odd = n % 2
    if odd:
        x[-1] = 0.0  # the middle root, exactly
    p_nm1, p_n = deque(_legendre_polynomials(x, n), maxlen=2)
    dp = n * (x * p_n - p_nm1) / (x * x - 1.0)
    w = 2.0 / ((1.0 - x * x) * dp * dp)
    return np.concatenate([-x, x[::-1][odd:]]), np.concatenate([w, w[::-1][odd:]])


def _kp_coefficients(kernel: Kernel, lmax: int) -> np.ndarray:
    """``2 pi int_0^R k(r) P_l(1 - r^2/2) r dr`` by exact Gauss-Legendre in ``r``."""
    R = min(kernel.value, 2.0)
    x, w = _gauss_legendre(lmax + _KP_EXTRA_NODES)
    r = 0.5 * R * (x + 1.0)
    f = (np.pi * R) * w * kernel(r) * r  # 2 pi * (R/2) w_j k(r_j) r_j
    z = 1.0 - 0.5 * r * r
    return np.array([f @ p for p in _legendre_polynomials(z, lmax)])


def legendre_coefficients(kernel: Kernel, lmax: int) -> np.ndarray:
    """Spectral density ``a_0 .. a_lmax`` of ``kernel`` (eqs 18-21), shape ``(lmax + 1,)``.

    ``a_l = 2 pi int_{-1}^{1} k(sqrt(2 - 2 z)) P_l(z) dz`` (eq 18); see the
    module docstring for how each kernel is evaluated.
    """
    kernel = check_kernel(kernel)
    lmax = check_integer(lmax, "lmax")
    if kernel.name == "ks":
        a = _ks_coefficients(kernel.value, lmax)
    elif kernel.name == "kgd":
        a = _kgd_coefficients(kernel.value, lmax)
    elif kernel.name in ("kp0", "kp1"):
        a = _kp_coefficients(kernel, lmax)
    else:
        raise ValueError(f"kernel: no spectral density for {kernel.name!r}")
    if not np.all(np.isfinite(a)):
        raise FloatingPointError(f"non-finite Legendre coefficients for {kernel!r}, lmax={lmax}")
    return a


def legendre_series(a, z) -> np.ndarray:
    """``sum_l a_l (2l + 1) / (4 pi) P_l(z)`` (eq 16) at ``z = cos(theta)``, any shape.

    With ``a = legendre_coefficients(k, L)`` this is the degree-``L`` partial
    sum of ``k_z(z)``. ``z`` must lie in ``[-1, 1]``; Clenshaw summation.
    """
    a = check_vector(a, "a")
    z = np.asarray(z, dtype=np.float64)
    if not np.all(np.isfinite(z)) or np.any(np.abs(z) > 1.0 + 1e-12):
        raise ValueError("z must be finite and lie in [-1, 1]")
    z = np.clip(z, -1.0, 1.0)
    l = np.arange(a.size)
    return npleg.legval(z, a * (2 * l + 1) / (4.0 * np.pi))


def asymptotic_slope(a, lmin: int, lmax: int) -> float:
    """Decay rate ``beta = -d ln a_l / d ln l``, least-squares over ``lmin <= l <= lmax``.

    The slope of the log-log plot of Figure 3: ``a_l ~ C l^(-beta)``. Needs
    ``1 <= lmin < lmax < len(a)`` and ``a_l > 0`` over the range.
    """
    a = np.asarray(a, dtype=np.float64)
    if a.ndim != 1:
        raise ValueError(f"a must be a 1-D array, got shape {a.shape}")
    lmin = check_integer(lmin, "lmin", low=1)
    lmax = check_integer(lmax, "lmax", low=lmin + 1)
    if lmax >= a.size:
        raise ValueError(f"lmax must be < len(a) = {a.size}, got {lmax}")
    seg = a[lmin : lmax + 1]
    if not np.all(np.isfinite(seg)) or np.any(seg <= 0.0):
        raise ValueError(f"a must be finite and > 0 over [lmin, lmax] = [{lmin}, {lmax}]")
    l = np.arange(lmin, lmax + 1, dtype=np.float64)
    slope = np.polyfit(np.log(l), np.log(seg), 1)[0]
    return float(-slope)

