"""All datasets' objectives at a hyperparameter point from one factorisation.

``Q' = K(v) + sn'^2 I`` at a hyperparameter point ``(v, sn')`` (``v`` = ``ls``
or ``sg``) is the same for every dataset of a :class:`gpstudy.datasets.Datasets`
(one base point set), so one guarded Cholesky serves them all.
:class:`SharedEvaluator` gives, at a batch of points, every dataset's profiled
log likelihood (eq 25, :func:`gpcore.likelihood.profiled_log_likelihood_from_whitened`)
and, where asked, the plain and the solid-angle-weighted RMSE of the
reconstruction (eq 13). The chordal distance matrix is computed once; ``K(v)``
once per ``v`` of a batch.

Reconstruction in the base frame: dataset ``(s, r)`` observes ``f_s(R_r x_i)``,
so its eq 13 prediction at a world pixel ``p`` is ``f_c + k(R_r^T p, X) alpha``.
The cross distances ``|R_r^T p - x_i|`` are cached once per distinct rotation
(unless they would exceed ``cache_bytes``; then they are recomputed per block);
the cross kernel is evaluated in cache-sized row blocks, once per ``v`` and
rotation, and applied to the ``alpha`` of every scene and noise ratio of that
``v`` in one product.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from gpcore import kernels as _kernels
from gpcore.likelihood import profiled_log_likelihood_from_whitened
from gpcore.linalg import CholeskyError, ShiftedTridiagonal, guarded_cholesky
from gpcore.metrics import rmse as _rmse
from gpcore.regression import check_mean, whitened_residuals
from gpcore.sphere import chordal_distances

from .datasets import Datasets

__all__ = ["PointValues", "SharedEvaluator"]

# Row blocks of the kernel matrices (gpcore.kernels.kernel_matrix), in kernel values.
# The cross-kernel product K* @ alpha may round differently with other blocks, so its
# block stays fixed (reproducible RMSEs); K(v) is elementwise: its block only fits the cache.
_PRODUCT_BLOCK = 262_144
_KERNEL_BLOCK = _PRODUCT_BLOCK // 4


# ------------------------------------------------------------------ evaluation
@dataclass
class PointValues:
    """Objectives of every dataset at one hyperparameter point.

    ``ll`` (D,) profiled log likelihood (eq 25; ``-inf`` if the factorisation
    failed), ``rmse``/``rmse_sa`` (D,) plain and solid-angle-weighted RMSE or
    ``None`` when not asked; ``relative_jitter`` of the guarded Cholesky.
    """

    v: float
    noise_ratio: float
    ll: np.ndarray
    rmse: np.ndarray | None = None
    rmse_sa: np.ndarray | None = None
    relative_jitter: float = 0.0
    failed: bool = False
    seconds: float = 0.0


class SharedEvaluator:
    """All datasets' objectives at hyperparameter points; one factorisation per point.

    Parameters
    ----------
    kernel : str
        ``ks``, ``kp0``, ``kp1`` or ``kgd``.
    data : Datasets
    mean : "gls", "sample" or float
        Constant prior mean ``f_c`` (as :class:`gpcore.regression.GaussianProcess`).
    cache_bytes : float
        Largest memory for the cached cross distances (``8 P n`` bytes per
        distinct rotation); beyond it they are recomputed block by block.
    tridiagonal_min_points : int
        A ``v`` asked at this many noise ratios or more in one call is
        tridiagonalised once (:class:`gpcore.linalg.ShiftedTridiagonal`, ~4.4
        Choleskys at n = 2000 here) and each noise ratio then costs ``O(n)`` plus
        the half solves; below it, one guarded Cholesky per point.
    """

    def __init__(self, kernel: str, data: Datasets, mean="gls", cache_bytes=3e9, tridiagonal_min_points=6):
        self.param = _kernels.HYPER_NAMES[_kernels.check_kernel_name(kernel)]
        self.kernel_name, self.data, self.mean = kernel, data, check_mean(mean)
        if int(tridiagonal_min_points) < 1:
            raise ValueError(f"tridiagonal_min_points must be >= 1, got {tridiagonal_min_points!r}")
        self.tridiagonal_min_points = int(tridiagonal_min_points)
        self.distances = chordal_distances(data.X)
        self.factorizations = 0  # guarded Choleskys
        self.tridiagonal_forms = 0  # K = Q T Q^T, one per v with many noise ratios
        self.shift_factors = 0  # noise ratios factored from a tridiagonal form
        self.tridiagonal_fallbacks = 0  # ... that needed the guarded Cholesky instead
        self.rmse_passes = 0
        #: wall seconds per step: kernel matrices, factorisations (Cholesky and tridiagonal),
        #: eq 25 + alpha solves, RMSE passes
        self.seconds = {"kernel": 0.0, "factor": 0.0, "solves": 0.0, "rmse": 0.0}
        self._groups = []
        if data.has_rmse:
            R = data.rotations
            for d in range(len(R)):
                for members in self._groups:
                    if np.array_equal(R[members[0]], R[d]):
                        members.append(d)
                        break
                else:
                    self._groups.append([d])
        # world pixels p in the base frame of each rotation: rows of P @ R are (R^T p)^T
        self._pixels = [data.eval_dirs @ R[m[0]] for m in self._groups]
        cache = 8.0 * data.n * sum(len(p) for p in self._pixels) <= cache_bytes
        self._cross = [chordal_distances(p, data.X) if cache else None for p in self._pixels]

    def kernel(self, v: float) -> _kernels.Kernel:
        return _kernels.make(self.kernel_name, **{self.param: v})

    def evaluate(self, points, with_rmse) -> list:
        """:class:`PointValues` for each ``(v, noise_ratio)`` of ``points``.

        ``with_rmse[i]`` asks for the RMSEs at point ``i`` (needs RMSE data).
        Points sharing ``v`` share ``K(v)`` and one cross-kernel pass; when a
        ``v`` has a pass anyway, every point of that ``v`` gets its RMSEs (the
        extra columns cost little next to the pass and save refactorising later).
        """
        points = [(float(v), float(s)) for v, s in points]
        with_rmse = [bool(w) for w in with_rmse]
        if len(with_rmse) != len(points):
            raise ValueError("with_rmse needs one flag per point")
        if any(with_rmse) and not self.data.has_rmse:
            raise ValueError("RMSE asked but the datasets carry no eval_dirs/reference")
        T, n = self.data.targets, self.data.n
        out = [None] * len(points)
        by_v: dict = {}
        for i, (v, _) in enumerate(points):
            by_v.setdefault(v, []).append(i)
        for v, idx in by_v.items():
            kern = self.kernel(v)
            t0 = time.perf_counter()
            # lower triangle only (zeros above): the Cholesky and the tridiagonal form read nothing else
            K = _kernels.kernel_matrix(kern, distances=self.distances, lower_only=True, block_elements=_KERNEL_BLOCK)
            self.seconds["kernel"] += time.perf_counter() - t0
            t_k = (time.perf_counter() - t0) / len(idx)
            rmse_here = any(with_rmse[i] for i in idx)
            alphas = {}
            tri = None
            if len(idx) >= self.tridiagonal_min_points:
                t0 = time.perf_counter()
                tri = ShiftedTridiagonal(K, context=f"kernel {kern!r}, n={n}")
                self.tridiagonal_forms += 1
                self.seconds["factor"] += time.perf_counter() - t0
            for i in idx:
                t0 = time.perf_counter()
                sn = points[i][1]
                try:
                    fact = self._factor(K, tri, kern, sn)
                except CholeskyError:
                    out[i] = PointValues(v, sn, np.full(T.shape[1], -np.inf), failed=True)
                    if rmse_here:
                        out[i].rmse = out[i].rmse_sa = np.full(T.shape[1], np.inf)
                    continue
                t1 = time.perf_counter()
                self.seconds["factor"] += t1 - t0
                w = whitened_residuals(fact, T, self.mean)  # one half solve for eq 25 and alpha
                ll = np.atleast_1d(profiled_log_likelihood_from_whitened(w, fact.logdet())[0])
                out[i] = PointValues(v, sn, ll, relative_jitter=fact.info.relative_jitter)
                if rmse_here:
                    alphas[i] = (fact.solve_upper(w.z) * w.scale, w.mean_value)
                self.seconds["solves"] += time.perf_counter() - t1
                out[i].seconds = time.perf_counter() - t0 + t_k
            if alphas:
                t0 = time.perf_counter()
                self._rmse_pass(kern, alphas, out)
                self.seconds["rmse"] += time.perf_counter() - t0
                dt = (time.perf_counter() - t0) / len(alphas)
                for i in alphas:
                    out[i].seconds += dt
        return out

    def _factor(self, K, tri, kern, sn):
        """Factor of ``K + sn^2 I``: from the tridiagonal form when there is one, else the guarded Cholesky.

        A shift the tridiagonal factor rejects falls back to the guarded
        Cholesky (counted in ``tridiagonal_fallbacks``).
        """
        if tri is not None:
            try:
                fact = tri.factor(sn * sn)
                self.shift_factors += 1
                return fact
            except CholeskyError:
                self.tridiagonal_fallbacks += 1
        fact = guarded_cholesky(K, shift=sn * sn, context=f"kernel {kern!r}, noise_ratio={sn:g}, n={len(K)}")
        self.factorizations += 1
        return fact

    def _rmse_pass(self, kern, alphas, out):
        """Eq 13 at the rotated eval grid for every (noise ratio, dataset) of one ``v``."""
        self.rmse_passes += 1
        data, keys = self.data, list(alphas)
        D = data.targets.shape[1]
        rm = {i: np.empty(D) for i in keys}
        rs = {i: np.empty(D) for i in keys}
        for members, pixels, cross in zip(self._groups, self._pixels, self._cross):
            A = np.concatenate([alphas[i][0][:, members] for i in keys], axis=1)
            if cross is None:
                pred = _kernels.kernel_matrix(kern, pixels, data.X, right=A, block_elements=_PRODUCT_BLOCK)
            else:
                pred = _kernels.kernel_matrix(kern, distances=cross, right=A, block_elements=_PRODUCT_BLOCK)
            pred += np.concatenate([alphas[i][1][members] for i in keys])
            ref = np.tile(data.reference[:, members], len(keys))
            e, e_sa = _rmse(pred, ref), _rmse(pred, ref, data.weights)
            m = len(members)
            for j, i in enumerate(keys):
                rm[i][members] = e[j * m : (j + 1) * m]
                rs[i][members] = e_sa[j * m : (j + 1) * m]
        for i in keys:
            out[i].rmse, out[i].rmse_sa = rm[i], rs[i]
