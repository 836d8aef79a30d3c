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

A caller that holds ``K`` itself and needs ``ln |Q'|`` as well (the learners'
eq 25, :class:`gpstudy.evaluator.SharedEvaluator`) takes the exact diagonal
blocks of ``U^T K U`` instead (:func:`half_turn_blocks`, which averages ``A``
with ``K[p(I), p(I)]`` and ``B`` with ``B^T``) and factorises them
(:class:`HalfTurnFactorization`): the determinant is then that of ``Q'`` to
second order in the blocks' coupling ``C ~ 1e-12``, and the quadratic forms to
first order, ~1e-10 nats of likelihood where ``Q'`` is well conditioned.
"""

from __future__ import annotations

import numpy as np

from ._checks import check_kernel, check_nonnegative, check_square_matrix, check_unit_vectors
from .kernels import kernel_matrix
from .linalg import FactorizationInfo, guarded_cholesky
from .regression import covariance_matrix
from .sh import degree_of_index
from .sphere import GOLDEN_RATIO, rotation_about_z

try:  # gpcore/_half_turn.c: optional (setup.py); the numpy path gives the same blocks
    from . import _half_turn as _compiled
except ImportError:  # pragma: no cover - exercised where the extension is not built
    _compiled = None

__all__ = ["half_turn", "axis_azimuth", "parity", "symmetry_gap", "half_turn_vectors", "from_half_turn_vectors",
           "half_turn_blocks", "HalfTurnFactorization", "HalfTurnSolver"]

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


def symmetry_gap(X) -> float:
    """``max_i |x_(n-1-i) - H x_i|`` over the first half of ``X`` (``(n, 3)``): 0 for an exactly
    half-turn-symmetric set, ~1e-12 for :func:`gpcore.sphere.fibonacci_sphere`, ``inf`` for ``n < 2``."""
    X = check_unit_vectors(X, "X", nonempty=True)
    n, h = len(X), len(X) // 2
    if n < 2:
        return float("inf")
    return float(np.max(np.abs(X[::-1][:h] - X[:h] @ half_turn(n).T)))


def half_turn_vectors(b: np.ndarray) -> np.ndarray:
    """``U^T b`` (module docstring) for ``b`` ``(n,)`` or ``(n, k)``: the ``n - h`` coordinates of
    the ``+`` space (``(b_i + b_p(i)) / sqrt 2``, then the middle point's ``b`` for odd ``n``),
    then the ``h`` of the ``-`` space (``(b_i - b_p(i)) / sqrt 2``)."""
    b = np.asarray(b, dtype=np.float64)
    n = len(b)
    h = n // 2
    top, bottom = b[:h], b[::-1][:h]
    return np.concatenate([top + bottom, _ROOT2 * b[h : n - h], top - bottom]) / _ROOT2


def from_half_turn_vectors(c: np.ndarray) -> np.ndarray:
    """``U c``: the inverse of :func:`half_turn_vectors` (``U`` is orthogonal)."""
    c = np.asarray(c, dtype=np.float64)
    n = len(c)
    h = n // 2
    plus, minus = c[:h], c[n - h :]
    b = np.empty_like(c)
    b[:h] = (plus + minus) / _ROOT2
    b[::-1][:h] = (plus - minus) / _ROOT2
    b[h : n - h] = c[h : n - h]
    return b


def half_turn_blocks(K) -> tuple[np.ndarray, np.ndarray]:
    """``(Q+, Q-)``: the diagonal blocks of ``U^T K U`` for a symmetric ``K`` given whole or as its lower
    triangle with zeros above (:func:`gpcore.kernels.kernel_matrix` ``lower_only=True``).

    ``Q+ = (A + A~ + B + B^T) / 2`` and ``Q- = (A + A~ - B - B^T) / 2`` with
    ``A = K[I, I]``, ``A~ = K[p(I), p(I)]`` and ``B = K[I, p(I)]``, ``Q+``
    bordered for odd ``n`` by ``(K[mid, I] + K[mid, p(I)]) / sqrt 2`` and
    ``K[mid, mid]`` (module docstring). On an exactly symmetric set
    ``A~ = A`` and ``B = B^T``; on a computed Fibonacci set (symmetric to
    ~1e-12) these averages are the exact blocks of ``U^T K U``, whose
    off-diagonal coupling ``C`` (~1e-12) is what dropping it leaves out: the
    determinant ``|K| = |Q+| |Q-|`` then holds to second order in ``C``.
    Only the lower triangles of the blocks are the blocks' (their strict
    upper triangles hold finite values of no meaning, as in
    :class:`gpcore.linalg.Factorization`): that is all a Cholesky
    factorisation or a band reduction reads.
    ``K + s I`` has the blocks ``Q+- + s I``.
    """
    K = check_square_matrix(K, "matrix to split", finite=False)  # the blocks' factorisations check theirs
    n = len(K)
    if n < 2:
        raise ValueError(f"half-turn blocks need n >= 2, got n={n}")
    compiled = _compiled is not None and K.dtype == np.float64 and K.flags.c_contiguous
    plus, minus = _compiled_blocks(K) if compiled else _numpy_blocks(K)
    h = n // 2
    if n % 2:  # the middle point's border of Q+
        plus[h, :h] = (K[h, :h] + K[n - 1 : n - h - 1 : -1, h]) / _ROOT2
        plus[h, h] = K[h, h]
    return plus, minus


def _compiled_blocks(K) -> tuple[np.ndarray, np.ndarray]:
    """The ``(h, h)`` parts of :func:`half_turn_blocks` by ``gpcore/_half_turn.c``: the numpy steps of
    :func:`_numpy_blocks` element by element in one cache-blocked pass (the same values bit for bit,
    ``tests/test_half_turn.py``); zeros above the diagonals and in the odd middle row."""
    n = len(K)
    h = n // 2
    plus, minus = np.zeros((n - h, n - h)), np.zeros((h, h))
    _compiled.blocks(K, plus, minus)
    return plus, minus


def _numpy_blocks(K) -> tuple[np.ndarray, np.ndarray]:
    """The ``(h, h)`` parts of :func:`half_turn_blocks` in numpy (any float array); zeros in the odd middle row."""
    n = len(K)
    h = n // 2
    partners = slice(n - 1, n - h - 1, -1)  # p(i) = n - 1 - i for i < h (views, no copies)
    S = K[partners, :h]  # S_ij = K[p(i), j] = B_ji, all below the diagonal
    base = K[:h, :h] + K[partners, partners].T  # A + A~, A~_ij = K[p(j), p(i)]: valid where i >= j
    coupled = S + S.T
    plus = np.zeros((n - h, n - h))
    np.add(base, coupled, out=plus[:h, :h])
    plus[:h, :h] *= 0.5
    minus = np.subtract(base, coupled, out=base)
    minus *= 0.5
    return plus, minus


class HalfTurnFactorization:
    """``Q = S S^T`` with ``S = U diag(S+, S-)``, from factors of the two blocks of :func:`half_turn_blocks`.

    Same interface as :class:`gpcore.linalg.Factorization` (``n``, ``info``,
    ``solve_lower``, ``solve_upper``, ``solve``, ``logdet``): ``S`` is not
    triangular, but ``solve_upper(solve_lower(b)) = Q^-1 b`` and
    ``|S^-1 b|^2`` is the quadratic form, which is all the likelihood and the
    predictor use; ``solve_lower`` returns coordinates in the basis of
    :func:`half_turn_vectors`. ``plus`` and ``minus`` are any factorisations
    with that interface (guarded Cholesky or band factor) of orders
    ``n - h`` and ``h``; ``info`` is ``plus``'s with ``n`` the whole order and the
    attempts of both, and the blocks must carry the same absolute jitter
    (else they would not factorise ``Q + jitter I``: ``ValueError``).
    """

    def __init__(self, plus, minus):
        if plus.n - minus.n not in (0, 1) or minus.n < 1:
            raise ValueError(f"blocks of orders {plus.n} and {minus.n} are not the two halves of a set")
        if plus.info.jitter != minus.info.jitter:
            raise ValueError(f"the blocks carry different jitter ({plus.info.jitter:g}, {minus.info.jitter:g}): "
                             "they do not factorise one Q + jitter I")
        self.plus, self.minus = plus, minus
        self.info = FactorizationInfo(n=self.n, jitter=plus.info.jitter, relative_jitter=plus.info.relative_jitter,
                                      attempts=plus.info.attempts + minus.info.attempts)

    @property
    def n(self) -> int:
        return self.plus.n + self.minus.n

    def solve_lower(self, b: np.ndarray) -> np.ndarray:
        """``S^-1 b = diag(S+, S-)^-1 U^T b``, in the coordinates of :func:`half_turn_vectors`."""
        c = half_turn_vectors(b)
        m = self.plus.n
        return np.concatenate([self.plus.solve_lower(c[:m]), self.minus.solve_lower(c[m:])])

    def solve_upper(self, b: np.ndarray) -> np.ndarray:
        """``S^-T b = U diag(S+, S-)^-T b`` for ``b`` in the coordinates of :func:`half_turn_vectors`."""
        b = np.asarray(b, dtype=np.float64)
        m = self.plus.n
        return from_half_turn_vectors(np.concatenate([self.plus.solve_upper(b[:m]), self.minus.solve_upper(b[m:])]))

    def solve(self, b: np.ndarray) -> np.ndarray:
        """``Q^-1 b``."""
        return self.solve_upper(self.solve_lower(b))

    def logdet(self) -> float:
        """``ln |Q| = ln |Q+| + ln |Q-|``."""
        return self.plus.logdet() + self.minus.logdet()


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
        self._blocks = None if self.jittered else HalfTurnFactorization(self.plus, self.minus)

    @property
    def jittered(self) -> bool:
        """Whether either block needed jitter (then the blocks are not a factorisation of ``Q'``)."""
        return self.plus.info.jittered or self.minus.info.jittered

    def _block_solve(self, b: np.ndarray) -> np.ndarray:
        """``Qs^-1 b``: ``U diag(Q+, Q-)^-1 U^T b`` (:class:`HalfTurnFactorization`, built once)."""
        if self._blocks is None:
            raise ValueError("a half-turn block needed jitter, so the blocks do not factorise Q' + jitter I: "
                             "factorise Q' itself (see HalfTurnSolver.jittered)")
        return self._blocks.solve(b)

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
