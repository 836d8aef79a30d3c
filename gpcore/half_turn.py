"""The half-turn symmetry of the spherical Fibonacci set: ``Q' = K + sn'^2 I`` as two half-size blocks.

In the set of :func:`gpcore.sphere.fibonacci_sphere` (``z_i = 1 - (2 i + 1) / n``,
``phi_i = 2 pi frac(i / Phi)``) point ``p(i) = n - 1 - i`` is the image of point
``i`` under the half turn ``H`` about the horizontal axis at azimuth
``beta = pi frac((n - 1) / Phi)``: ``z_p(i) = -z_i`` and
``phi_p(i) = 2 beta - phi_i (mod 2 pi)`` (for odd ``n`` the middle point lies on
the axis). ``H`` is an isometry, so a kernel matrix ``K_ij = k(|x_i - x_j|)``
commutes with the permutation ``i -> p(i)``. With ``h = floor(n / 2)``, the
first half ``I = 0 .. h-1`` and the orthonormal vectors
``u_i^+- = (e_i +- e_p(i)) / sqrt 2`` (and ``e_mid`` for odd ``n``),

    U^T Q' U = diag(Q+, Q-),   Q+- = A +- B,   A = Q'[I, I],   B = K[I, p(I)],

``Q+`` bordered for odd ``n`` by the middle point's row ``sqrt 2 K[mid, I]`` and
``Q'[mid, mid]``. Two Cholesky factorisations of order ``n / 2`` cost a quarter of
one of order ``n``, a block solve half a solve of ``Q'``, and the blocks need
half the kernel values of ``Q'``'s triangle.

The computed set is symmetric only to about ``1e-12`` (``frac(i / Phi)`` of
``i`` up to 1e4 is rounded there), so ``Q' = Qs + E`` with ``Qs`` the block form
and a tiny ``E``. :meth:`HalfTurnSolver.solve` therefore refines once,

    x1 = Qs^-1 b,   x = x1 + Qs^-1 (b - Q' x1),

with ``Q' x1`` from the kernel's row blocks (``Q'`` is never stored): the error
of ``x`` is that of ``x1`` times ``|Qs^-1 E|``, so ``x`` is the solve of ``Q'``
itself up to rounding. The step costs a product with ``Q'`` (every kernel value
once, no storage) and a second block solve, so the whole is cheaper than the
plain Cholesky where the ``O(n^3)`` factorisation dominates the ``O(n^2)`` kernel
values (a few thousand points and more).
"""

from __future__ import annotations

import numpy as np

from ._checks import check_kernel, check_nonnegative, check_unit_vectors
from .kernels import kernel_matrix
from .linalg import guarded_cholesky
from .regression import covariance_matrix
from .sh import degree_of_index
from .sphere import GOLDEN_RATIO, rotation_about_z

__all__ = ["half_turn", "axis_azimuth", "parity", "HalfTurnSolver"]

#: largest distance |x_p(i) - H x_i| accepted as the half-turn symmetry of a set
SYMMETRY_TOLERANCE = 1e-9

_ROOT2 = float(np.sqrt(2.0))


def axis_azimuth(n: int) -> float:
    """Azimuth ``beta = pi frac((n - 1) / Phi)`` of the half-turn axis of ``fibonacci_sphere(n)``."""
    return float(np.pi * np.mod((int(n) - 1) / GOLDEN_RATIO, 1.0))


def half_turn(n: int) -> np.ndarray:
    """The rotation ``H`` (``(3, 3)``) mapping point ``i`` of ``fibonacci_sphere(n)`` to point ``n - 1 - i``.

    The half turn about the horizontal axis at azimuth ``beta`` (:func:`axis_azimuth`):
    ``H = R_z(beta) diag(1, -1, -1) R_z(-beta)``.
    """
    Rz = rotation_about_z(axis_azimuth(n))
    return Rz @ np.diag([1.0, -1.0, -1.0]) @ Rz.T


def parity(lmax: int) -> np.ndarray:
    """Sign ``s_lm`` of each real SH under the half turn about +x: ``Y_lm(x, -y, -z) = s_lm Y_lm(x, y, z)``.

    ``(theta, phi) -> (pi - theta, -phi)`` gives ``P_l^m(-z) = (-1)^(l+m) P_l^m(z)``
    and ``sin(-m phi) = -sin(m phi)``: ``s_lm = (-1)^(l+|m|)`` for ``m >= 0`` and
    ``-(-1)^(l+|m|)`` for ``m < 0``; shape ``((lmax + 1)^2,)``, index ``l^2 + l + m``.
    In the frame turned by ``-beta`` about z the half turn of a Fibonacci set is
    this one, so the normal matrix of a least-squares fit (:mod:`gpcore.sh_lsq`)
    has no block between the two signs beyond the set's rounding.
    """
    l = degree_of_index(lmax)
    m = np.arange(len(l)) - l * l - l
    return np.where(m >= 0, 1, -1) * (-1) ** (l + np.abs(m))


class HalfTurnSolver:
    """Solves with ``Q' = K + sn'^2 I`` on a half-turn-symmetric set (module docstring).

    ``X`` must be a set whose point ``n - 1 - i`` is ``H x_i`` (:func:`half_turn`)
    to :data:`SYMMETRY_TOLERANCE`, e.g. ``fibonacci_sphere(n)``, ``n >= 2``; else
    ``ValueError``. Each block goes through :func:`gpcore.linalg.guarded_cholesky`;
    :attr:`jittered` tells whether either needed jitter, in which case the blocks
    are not those of ``Q' + jitter I`` and a caller should factorise ``Q'`` itself.
    """

    def __init__(self, kernel, noise_ratio, X):
        self.kernel = check_kernel(kernel)
        self.noise_ratio = check_nonnegative(noise_ratio, "noise_ratio")
        X = check_unit_vectors(X, "X", nonempty=True)
        n = self.n = len(X)
        if n < 2:
            raise ValueError(f"a half-turn-symmetric set needs at least 2 points, got {n}")
        h = self.h = n // 2
        partners = X[::-1][:h]  # x_p(i), i < h
        gap = float(np.max(np.abs(partners - X[:h] @ half_turn(n).T)))
        if gap > SYMMETRY_TOLERANCE:
            raise ValueError(f"X is not half-turn symmetric like fibonacci_sphere({n}): "
                             f"|x_(n-1-i) - H x_i| reaches {gap:.3g} > {SYMMETRY_TOLERANCE:g}")
        self.X = X
        plus = covariance_matrix(self.kernel, self.noise_ratio, X[: n - h], lower_only=True)  # A, bordered if n odd
        minus = kernel_matrix(self.kernel, X[:h], partners, lower_only=True)  # B, then A - B in place
        np.subtract(plus[:h, :h], minus, out=minus)
        top = plus[:h, :h]
        top *= 2.0
        top -= minus  # 2 A - (A - B) = A + B up to rounding, which the refinement absorbs
        if n % 2:
            plus[h, :h] *= _ROOT2  # u_mid^T Q' u_i^+ = sqrt 2 K[mid, i]
        context = f"kernel {self.kernel!r}, noise_ratio={self.noise_ratio:g}, n={n} (half-turn block"
        self.plus = guarded_cholesky(plus, context=context + " +)")
        self.minus = guarded_cholesky(minus, context=context + " -)")

    @property
    def jittered(self) -> bool:
        """Whether either block needed jitter (then the blocks are not a factorisation of ``Q'``)."""
        return self.plus.info.jittered or self.minus.info.jittered

    def _block_solve(self, b: np.ndarray) -> np.ndarray:
        """``Qs^-1 b``: ``U diag(Q+, Q-)^-1 U^T b``."""
        h = self.h
        top, bottom = b[:h], b[::-1][:h]  # rows i and p(i)
        plus = np.concatenate([top + bottom, _ROOT2 * b[h : self.n - h]]) / _ROOT2
        xp = self.plus.solve(plus)
        xm = self.minus.solve((top - bottom) / _ROOT2)
        x = np.empty_like(b)
        x[:h] = (xp[:h] + xm) / _ROOT2
        x[::-1][:h] = (xp[:h] - xm) / _ROOT2
        x[h : self.n - h] = xp[h:]
        return x

    def solve(self, b) -> np.ndarray:
        """``Q'^-1 b`` for ``b`` of shape ``(n,)`` or ``(n, k)``: the block solve, refined once."""
        b = np.asarray(b, dtype=np.float64)
        if b.shape[:1] != (self.n,) or b.ndim > 2:
            raise ValueError(f"b must have shape ({self.n},) or ({self.n}, k), got {b.shape}")
        b2 = b.reshape(self.n, -1)
        x = self._block_solve(b2)
        residual = b2 - kernel_matrix(self.kernel, self.X, right=x) - self.noise_ratio**2 * x
        x += self._block_solve(residual)
        return x.reshape(b.shape)
