"""All datasets' objectives at a hyperparameter point from one factorisation.

``Q' = K(v) + sn'^2 I`` at a hyperparameter point ``(v, sn')`` (``v`` = ``ls``
or ``sg``) is the same for every dataset of a :class:`gpstudy.datasets.Datasets`
(one base point set), so one guarded Cholesky serves them all. When the base
set is half-turn symmetric (a spherical Fibonacci set, as every sample set of
the workflow), ``Q'`` is factorised in its two half-turn blocks instead
(:func:`gpcore.half_turn.half_turn_blocks`): a quarter of the Cholesky's and
the band reduction's work, the same likelihood to ~1e-10 nats (the blocks
leave out the set's ~1e-12 asymmetry; ``benchmarks/bench_half_turn_learning.py``).
:class:`SharedEvaluator` gives, at a batch of points, every dataset's profiled
log likelihood (eq 25, :func:`gpcore.likelihood.profiled_log_likelihood_from_whitened`)
and, where asked, four RMSEs of one reconstruction (eq 13) on the evaluation
grid: the plain (the paper's) and the solid-angle-weighted RMSE, the clamped
RMSE (:func:`gpcore.metrics.clamped_rmse`) and the log RMSE
(:func:`gpcore.metrics.log_rmse`), the last two with each dataset's scene
scales (``Datasets.clamp``, ``Datasets.log_floor``). The chordal distance
matrix is computed once, when the first kernel matrix needs it; ``K(v)`` once per ``v`` of a batch.

Reconstruction in the base frame: dataset ``(s, r)`` observes ``f_s(R_r x_i)``,
so its eq 13 prediction at a world pixel ``p`` is ``f_c + k(R_r^T p, X) alpha``.
The cross distances ``|R_r^T p - x_i|`` are cached once per distinct rotation, at the first RMSE pass
(unless they would exceed ``cache_bytes``; then they are recomputed per block);
the cross kernel is evaluated in cache-sized row blocks, once per ``v`` and
rotation, and applied to the ``alpha`` of every scene and noise ratio of that
``v`` in one product.
"""

from __future__ import annotations

import time
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

from gpcore import kernels as _kernels
from gpcore.half_turn import SYMMETRY_TOLERANCE, HalfTurnFactorization, half_turn_blocks, symmetry_gap
from gpcore.likelihood import profiled_log_likelihood_from_whitened
from gpcore.linalg import CholeskyError, guarded_cholesky
from gpcore.metrics import clamped_values, log_values
from gpcore.regression import check_mean, whitened_residuals
from gpcore.shifted_band import ShiftedBand
from gpcore.sphere import chordal_distances

from .datasets import Datasets

__all__ = ["PointValues", "SharedEvaluator", "RMSE_FIELDS", "rmse_values"]

# Row blocks of the kernel matrices (gpcore.kernels.kernel_matrix), in kernel values.
# The cross-kernel product K* @ alpha may round differently with other blocks, so its
# block stays fixed (reproducible RMSEs); K(v) is elementwise: its block only fits the cache.
_PRODUCT_BLOCK = 262_144
_KERNEL_BLOCK = _PRODUCT_BLOCK // 4

#: the steps of SharedEvaluator.seconds
STEPS = ("kernel", "factor", "solves", "rmse")

#: the RMSEs of a PointValues, all of the same prediction
RMSE_FIELDS = ("rmse", "rmse_sa", "rmse_clamped", "rmse_log")

#: noise ratios at one ``v`` from which the evaluator shares one band form: a reduction costs several
#: Choleskys, more when two jobs share the machine (it is more memory-bound than the Cholesky), so
#: only the longer rows pay (measured at N = 1000-4000: README, "How long it takes")
DEFAULT_BAND_MIN_POINTS = 6


# ------------------------------------------------------------------ evaluation
@dataclass
class PointValues:
    """Objectives of every dataset at one hyperparameter point.

    ``ll`` (D,) profiled log likelihood (eq 25; ``-inf`` if the factorisation
    failed), ``rmse``/``rmse_sa``/``rmse_clamped``/``rmse_log`` (D,) plain,
    solid-angle-weighted, clamped and log RMSE (:data:`RMSE_FIELDS`), or
    ``None`` when not asked; ``relative_jitter`` of the guarded Cholesky;
    ``seconds`` of wall time spent on the point, with an equal share of each
    step it shared with other points (``K(v)``, the band form, the RMSE
    pass).
    """

    v: float
    noise_ratio: float
    ll: np.ndarray
    rmse: np.ndarray | None = None
    rmse_sa: np.ndarray | None = None
    rmse_clamped: np.ndarray | None = None
    rmse_log: np.ndarray | None = None
    relative_jitter: float = 0.0
    failed: bool = False
    seconds: float = 0.0


class _StepTimer:
    """Wall seconds per step, in total (``totals``) and per point (``points``).

    ``with timer(step, points):`` adds the time of the block to
    ``totals[step]`` and an equal share of it to ``points[i]`` for each ``i``
    of ``points`` (the points the step served), also when the block raises.
    """

    def __init__(self, steps):
        self.totals = dict.fromkeys(steps, 0.0)
        self.points: dict = {}

    @contextmanager
    def __call__(self, step, points):
        t0 = time.perf_counter()
        try:
            yield
        finally:
            dt = time.perf_counter() - t0
            self.totals[step] += dt
            for i in points:
                self.points[i] = self.points.get(i, 0.0) + dt / len(points)



def rmse_values(pv: PointValues, d: int) -> dict:
    """Each of :data:`RMSE_FIELDS` of dataset ``d`` at a point, for a result file.

    ``rmse_log`` is ``None`` ("not applicable") where the scene has no log
    RMSE (a NaN log floor, :func:`gpcore.metrics.scene_scales`); any other
    non-finite value is kept, so that the JSON writers refuse it loudly.
    """
    out = {f: None if getattr(pv, f) is None else float(getattr(pv, f)[d]) for f in RMSE_FIELDS}
    if out["rmse_log"] is not None and np.isnan(out["rmse_log"]):
        out["rmse_log"] = None
    return out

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
    band_min_points : int
        A ``v`` asked at this many noise ratios or more in one call is reduced
        once to a band matrix (:class:`gpcore.shifted_band.ShiftedBand`) and
        each noise ratio then costs a band Cholesky plus the half solves;
        below it, one guarded Cholesky per point (default
        :data:`DEFAULT_BAND_MIN_POINTS`).
    half_turn : bool
        Factorise in the two half-turn blocks when the base set is symmetric
        to :data:`gpcore.half_turn.SYMMETRY_TOLERANCE` (default ``True``;
        :attr:`half_turn` tells whether it is used). A point whose blocks
        need jitter is factorised whole instead (``half_turn_fallbacks``), so
        its jitter is that of ``Q'`` itself.

    Counters: ``factorizations`` (guarded Choleskys), ``band_forms``,
    ``shift_factors`` (noise ratios factored from a band form),
    ``band_fallbacks`` (... that needed the guarded Cholesky instead),
    ``half_turn_fallbacks``, ``rmse_passes`` (each counts points, whether
    factorised whole or in blocks); ``seconds`` holds the wall seconds per step of
    :data:`STEPS`: kernel matrices, factorisations (Cholesky and band form),
    eq 25 and ``alpha`` solves, RMSE passes.
    """

    def __init__(self, kernel: str, data: Datasets, mean="gls", cache_bytes=3e9,
                 band_min_points=DEFAULT_BAND_MIN_POINTS, half_turn=True):
        self.param = _kernels.HYPER_NAMES[_kernels.check_kernel_name(kernel)]
        self.kernel_name, self.data, self.mean = kernel, data, check_mean(mean)
        if not isinstance(band_min_points, (int, np.integer)) or isinstance(band_min_points, bool) \
                or band_min_points < 1:
            raise ValueError(f"band_min_points must be an integer >= 1, got {band_min_points!r}")
        self.band_min_points = int(band_min_points)
        self._distances = self._kernel_buffer = None
        self.factorizations = self.band_forms = self.shift_factors = 0
        self.band_fallbacks = self.half_turn_fallbacks = self.rmse_passes = 0
        self.half_turn = bool(half_turn) and data.n >= 2 and symmetry_gap(data.X) <= SYMMETRY_TOLERANCE
        self._timer = _StepTimer(STEPS)
        self.seconds = self._timer.totals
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
        self._cache_cross = 8.0 * data.n * sum(len(p) for p in self._pixels) <= cache_bytes
        self._cross = None
        # the references as the clamped and the log RMSE compare them: fixed, so transformed once
        self._references = {}
        if data.has_rmse:
            self._references = {"rmse": data.reference, "rmse_clamped": clamped_values(data.reference, data.clamp),
                                "rmse_log": log_values(data.reference, data.log_floor)}
            for f, r in self._references.items():  # checked once here, not at every pass
                if not np.isfinite(r[:, ~np.isnan(data.log_floor)] if f == "rmse_log" else r).all():
                    raise ValueError(f"the {f} reference values of the datasets are not all finite")

    @property
    def distances(self) -> np.ndarray:
        """``|x_i - x_j|`` of the base set, computed at the first kernel matrix (an evaluator that only
        keys a learning cache, or hands its work to a subset of its columns, never pays for it)."""
        if self._distances is None:
            self._distances = chordal_distances(self.data.X)
        return self._distances

    def _cross_distances(self) -> list:
        """Per rotation group, ``|R^T p - x_i|`` (cached at the first RMSE pass), or ``None`` beyond ``cache_bytes``."""
        if self._cross is None:
            self._cross = [chordal_distances(p, self.data.X) if self._cache_cross else None for p in self._pixels]
        return self._cross

    def work_summary(self) -> str:
        """One line for a job's log: the factorisations by kind, the half-turn path and the seconds by step."""
        return (f"{self.band_forms} band forms, {self.shift_factors} noise ratios factored from them "
                f"({self.band_fallbacks} fell back to Cholesky), {self.factorizations} Choleskys, half-turn blocks "
                f"{self.half_turn} ({self.half_turn_fallbacks} points whole for jitter), {self.rmse_passes} RMSE "
                "passes; seconds by step: " + ", ".join(f"{k} {v:.1f}" for k, v in self.seconds.items()))

    def kernel(self, v: float) -> _kernels.Kernel:
        return _kernels.make(self.kernel_name, **{self.param: v})

    def evaluate(self, points, with_rmse, column=None) -> list:
        """:class:`PointValues` for each ``(v, noise_ratio)`` of ``points``.

        ``with_rmse[i]`` asks for the RMSEs at point ``i`` (needs RMSE data);
        the others get ``None`` there. Points sharing ``v`` share ``K(v)`` and
        one cross-kernel pass. ``column``: eq 25 of that dataset only (``ll``
        of shape ``(1,)``, no RMSE), the solves of one target instead of every
        dataset's (a refinement step reads one dataset's value).
        """
        points = [(float(v), float(s)) for v, s in points]
        with_rmse = [bool(w) for w in with_rmse]
        if len(with_rmse) != len(points):
            raise ValueError("with_rmse needs one flag per point")
        if any(with_rmse) and not self.data.has_rmse:
            raise ValueError("RMSE asked but the datasets carry no eval_dirs/reference")
        if column is not None and (any(with_rmse) or not 0 <= column < self.data.targets.shape[1]):
            raise ValueError(f"column {column!r} must index a dataset, and asks for eq 25 only (no RMSE)")
        by_v: dict = {}
        for i, (v, _) in enumerate(points):
            by_v.setdefault(v, []).append(i)
        out = [None] * len(points)
        self._timer.points.clear()
        for v, idx in by_v.items():
            self._evaluate_v(v, {i: points[i][1] for i in idx}, {i for i in idx if with_rmse[i]}, out, column)
        for i, values in enumerate(out):
            values.seconds = self._timer.points.get(i, 0.0)
        return out

    def _evaluate_v(self, v, noise_ratios, with_rmse, out, column=None):
        """``out[i]`` for every point ``i`` of ``noise_ratios`` (``{i: sn'}``), all at ``v``; RMSEs for ``i`` in ``with_rmse``."""
        kern, idx = self.kernel(v), list(noise_ratios)
        with self._timer("kernel", idx):
            K = self._lower_kernel_matrix(kern)
            blocks = half_turn_blocks(K) if self.half_turn else (K,)
        form = None
        if len(idx) >= self.band_min_points:
            with self._timer("factor", idx):
                where = f"kernel {kern!r}, n={len(K)}" + (", half-turn block of order {}" if self.half_turn else "")
                form = [ShiftedBand(b, context=where.format(len(b))) for b in blocks]
            self.band_forms += 1
        alphas = {}
        for i, sn in noise_ratios.items():
            out[i], alpha = self._point((K, blocks), form, kern, v, sn, i in with_rmse, i, column)
            if alpha is not None:
                alphas[i] = alpha
        if alphas:
            with self._timer("rmse", list(alphas)):
                self._rmse_pass(kern, alphas, out)

    def _lower_kernel_matrix(self, kern) -> np.ndarray:
        """``K(v)``, lower triangle only: the Cholesky, the band reduction and the half-turn blocks' lower
        triangles read nothing else.

        Every ``v`` writes into one ``(n, n)`` matrix of the evaluator (nothing keeps ``K`` past its ``v``:
        the factorisations and band forms copy it), so a new ``v`` costs no fresh memory; above the
        diagonal it holds zeros or an earlier ``v``'s values, finite and unread.
        """
        if self._kernel_buffer is None:
            self._kernel_buffer = np.zeros((self.data.n, self.data.n))
        return _kernels.kernel_matrix(kern, distances=self.distances, lower_only=True, out=self._kernel_buffer,
                                      block_elements=_KERNEL_BLOCK)

    def _point(self, matrices, form, kern, v, sn, with_rmse, i, column=None):
        """``(PointValues, alpha)`` at ``(v, sn)``; ``alpha = (Q'^-1 (t - f_c), f_c)`` when ``with_rmse``.

        ``matrices`` is ``(K, blocks)``, ``blocks`` ``(K,)`` or its two half-turn blocks.

        A failed factorisation gives ``ll = -inf`` (and ``rmse = inf``) and no ``alpha``.
        """
        targets = self.data.targets if column is None else self.data.targets[:, [column]]
        D = targets.shape[1]
        try:
            with self._timer("factor", [i]):
                fact = self._factor(*matrices, form, kern, sn)
        except CholeskyError:
            failed = PointValues(v, sn, np.full(D, -np.inf), failed=True)
            if with_rmse:
                for f in RMSE_FIELDS:
                    setattr(failed, f, np.full(D, np.inf))
            return failed, None
        with self._timer("solves", [i]):
            w = whitened_residuals(fact, targets, self.mean)  # one half solve for eq 25 and alpha
            ll = np.atleast_1d(profiled_log_likelihood_from_whitened(w, fact.logdet())[0])
            alpha = (fact.solve_upper(w.z) * w.scale, w.mean_value) if with_rmse else None
        return PointValues(v, sn, ll, relative_jitter=fact.info.relative_jitter), alpha

    def _factor(self, K, blocks, form, kern, sn):
        """Factor of ``K + sn^2 I``: per block (``blocks``, one or the two half-turn blocks), from the
        band form when there is one, else the guarded Cholesky.

        A shift the band factor rejects falls back to the guarded Cholesky
        (counted in ``band_fallbacks``); half-turn blocks that need jitter, to
        the guarded Cholesky of ``K`` itself (``half_turn_fallbacks``).
        """
        context = f"kernel {kern!r}, noise_ratio={sn:g}, n={len(K)}"
        factors, banded = [], True
        for j, b in enumerate(blocks):
            fact = None
            if form is not None:
                try:
                    fact = form[j].factor(sn * sn)
                except CholeskyError:
                    banded = False
            if fact is None:
                where = context if len(blocks) == 1 else f"{context}, half-turn block of order {len(b)}"
                fact = guarded_cholesky(b, shift=sn * sn, context=where)
                banded = False
            factors.append(fact)
        if form is not None:
            self.shift_factors += banded
            self.band_fallbacks += not banded
        self.factorizations += not banded  # a point some block of which took the guarded Cholesky
        if len(factors) == 1:
            return factors[0]
        if not any(f.info.jittered for f in factors):
            return HalfTurnFactorization(*factors)
        self.half_turn_fallbacks += 1
        return guarded_cholesky(K, shift=sn * sn, context=context)

    def _rmse_pass(self, kern, alphas, out):
        """Eq 13 at the rotated eval grid for every (noise ratio, dataset) of one ``v``; its four RMSEs."""
        self.rmse_passes += 1
        data, keys = self.data, list(alphas)
        D = data.targets.shape[1]
        errors = {(i, f): np.empty(D) for i in keys for f in RMSE_FIELDS}
        for members, pixels, cross in zip(self._groups, self._pixels, self._cross_distances()):
            A = np.concatenate([alphas[i][0][:, members] for i in keys], axis=1)
            if cross is None:
                pred = _kernels.kernel_matrix(kern, pixels, data.X, right=A, block_elements=_PRODUCT_BLOCK)
            else:
                pred = _kernels.kernel_matrix(kern, distances=cross, right=A, block_elements=_PRODUCT_BLOCK)
            pred += np.concatenate([alphas[i][1][members] for i in keys])
            e = self._prediction_errors(pred, members, len(keys))
            m = len(members)
            for j, i in enumerate(keys):
                for f in RMSE_FIELDS:
                    errors[i, f][members] = e[f][j * m : (j + 1) * m]
        for (i, f), values in errors.items():
            setattr(out[i], f, values)

    def _prediction_errors(self, pred, members, copies) -> dict:
        """The :data:`RMSE_FIELDS` of ``pred`` (P, copies x m): ``copies`` blocks of the ``m`` datasets ``members``.

        Each RMSE is :func:`gpcore.metrics.rmse` between the prediction and the
        reference transformed alike (``min(., c)`` for the clamped RMSE,
        ``log(max(., 0) + e)`` for the log RMSE: :func:`gpcore.metrics.clamped_rmse`
        and :func:`gpcore.metrics.log_rmse`), the references' once for all points.
        The same operations as those functions', on ``pred`` seen as
        ``(P, copies, m)`` against references broadcast over the copies (no
        tiled copies, one check of ``pred``, one squared error for the plain
        and the weighted RMSE): the same values bit for bit
        (``tests/test_learning.py``). A scene without a log RMSE (NaN floor)
        gets NaN there, as from :func:`gpcore.metrics.rmse_where_defined`.
        """
        data, P, m = self.data, len(pred), len(members)
        if not np.isfinite(pred).all():
            raise ValueError(f"the prediction has {int((~np.isfinite(pred)).sum())} non-finite value(s) "
                             f"(kernel {self.kernel_name!r}, n={data.n})")
        est = pred.reshape(P, copies, m)
        ref = {f: r[:, members][:, None, :] for f, r in self._references.items()}
        w = data.weights.reshape(-1)[:, None]  # as gpcore.metrics weighs the columns of a (P, k) matrix
        squared = np.square(est - ref["rmse"])
        clamped = np.minimum(est, data.clamp[members])
        logged = np.maximum(est, 0.0)
        logged += data.log_floor[members]
        np.log(logged, out=logged)
        values = {"rmse": np.mean(squared, axis=0),
                  "rmse_sa": np.sum(w[:, :, None] * squared, axis=0) / np.sum(w, axis=0),
                  "rmse_clamped": np.mean(np.square(clamped - ref["rmse_clamped"]), axis=0)}
        out = {f: np.sqrt(v).reshape(-1) for f, v in values.items()}
        # the log RMSE over the columns that have one, taken out as rmse_where_defined takes them (a column
        # selection, whose memory order sets the order of the sums)
        defined = ~np.isnan(np.tile(data.log_floor[members], copies))
        out["rmse_log"] = np.full(copies * m, np.nan)
        out["rmse_log"][defined] = np.sqrt(np.mean(np.square(logged - ref["rmse_log"]).reshape(P, -1)[:, defined],
                                                   axis=0))
        return out
