"""The one guarded Cholesky factorisation every GP solve goes through.

Pattern shared by GPy/GPyTorch: try the plain factorisation; on failure add a
relative jitter ``eps * mean(diag(A))`` to the diagonal, escalating ×10 a few
times; record what was done; raise a clear error when even the largest jitter
fails. Nothing here returns NaN silently.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

__all__ = [
    "CholeskyError",
    "FactorizationInfo",
    "Factorization",
    "guarded_cholesky",
    "JITTER_STEPS",
]

#: relative jitters tried in order after a failed plain factorisation
JITTER_STEPS = (1e-12, 1e-11, 1e-10, 1e-9, 1e-8, 1e-7, 1e-6)


class CholeskyError(np.linalg.LinAlgError):
    """The matrix could not be factorised even with the largest jitter."""


@dataclass(frozen=True)
class FactorizationInfo:
    """What the guarded Cholesky did.

    ``jitter`` is the absolute value added to the diagonal (0.0 when none),
    ``relative_jitter`` the same divided by the mean diagonal, ``attempts``
    the number of factorisations tried.
    """

    n: int
    jitter: float
    relative_jitter: float
    attempts: int

    @property
    def jittered(self) -> bool:
        return self.jitter > 0.0

    def as_dict(self) -> dict:
        return {
            "n": self.n,
            "jitter": self.jitter,
            "relative_jitter": self.relative_jitter,
            "attempts": self.attempts,
        }


@dataclass(frozen=True)
class Factorization:
    """Lower Cholesky factor ``L`` of ``A + jitter I`` and how it was obtained."""

    L: np.ndarray
    info: FactorizationInfo

    def solve(self, b: np.ndarray) -> np.ndarray:
        """``(A + jitter I)^{-1} b`` for ``b`` of shape ``(n,)`` or ``(n, k)``."""
        return scipy.linalg.cho_solve((self.L, True), b, check_finite=False)

    def solve_lower(self, b: np.ndarray) -> np.ndarray:
        """``L^{-1} b`` (half solve), e.g. for variances and quadratic forms."""
        return scipy.linalg.solve_triangular(self.L, b, lower=True, check_finite=False)

    def logdet(self) -> float:
        """``ln |A + jitter I| = 2 sum ln diag(L)``."""
        return 2.0 * float(np.sum(np.log(np.diagonal(self.L))))


def guarded_cholesky(A: np.ndarray, *, context: str = "", start_jitter: float = 0.0) -> Factorization:
    """Factorise symmetric ``A`` as ``L L^T``, adding escalating jitter if needed.

    Parameters
    ----------
    A : (n, n) array
        Symmetric, expected positive definite up to rounding. Must be finite.
        It is not modified.
    context : str
        Words naming the caller's kernel, hyperparameters and n; they are put
        in the error message when the factorisation fails.
    start_jitter : float
        Smallest relative jitter to try first (0: the plain factorisation).
        A caller that evaluates many nearby matrices and knows they need
        jitter skips the failed attempts this way; what was used is recorded.

    Returns
    -------
    Factorization
        with ``.L`` and ``.info`` (jitter used, attempts).

    Raises
    ------
    ValueError
        ``A`` is not square or holds NaN/Inf.
    CholeskyError
        no jitter in :data:`JITTER_STEPS` made ``A`` numerically positive definite.
    """
    A = np.asarray(A, dtype=np.float64)
    if A.ndim != 2 or A.shape[0] != A.shape[1]:
        raise ValueError(f"guarded_cholesky needs a square matrix, got shape {A.shape}")
    n = A.shape[0]
    where = context or f"n={n}"
    if not np.isfinite(A).all():
        raise ValueError(f"matrix to factorise has non-finite entries ({where})")
    scale = float(np.mean(np.diagonal(A))) if n else 1.0
    if not scale > 0.0:
        raise CholeskyError(f"matrix diagonal mean is {scale:g} <= 0, not positive definite ({where})")
    steps = [rel for rel in (0.0,) + JITTER_STEPS if rel >= start_jitter] or [JITTER_STEPS[-1]]
    for attempt, rel in enumerate(steps, start=1):
        if rel == 0.0:
            M, overwrite = A, False
        else:
            M, overwrite = A.copy(order="K"), True
            M[np.diag_indices(n)] += rel * scale
        try:
            L = scipy.linalg.cholesky(M, lower=True, overwrite_a=overwrite, check_finite=False)
        except np.linalg.LinAlgError:
            continue
        d = np.diagonal(L)
        if np.isfinite(d).all() and np.all(d > 0.0):
            info = FactorizationInfo(n=n, jitter=rel * scale, relative_jitter=rel, attempts=attempt)
            return Factorization(L=L, info=info)
    raise CholeskyError(
        f"Cholesky failed even with relative jitter {JITTER_STEPS[-1]:g} "
        f"({where}; mean diagonal {scale:g})"
    )
