"""Hyperparameter learning (Section 5.1, Table 2): MLE optima over the whole box, RMSE near-optimal sets.

At one ``(kernel, N)`` every dataset (scene x rotation) lives on the same
base point set, so ``K(v)`` (``v`` = ``ls`` or ``sg``) and its band form are
shared by every dataset and every noise ratio ``sn'``
(:class:`gpstudy.evaluator.SharedEvaluator`). :func:`learn` therefore
evaluates every objective on one fixed lattice of the search box and refines
from there; a dataset's record depends on its own data alone, whichever other
datasets are learned beside it.

1. Scan (:func:`scan`). Eq 25 of every dataset on the lattice of
   ``settings.points`` values of ``v`` x ``settings.noise_ratios`` noise
   ratios, log-spaced with the bounds included (one band form per ``v``, a
   band Cholesky per noise ratio), and the RMSEs on its nested sub-lattice of
   ``settings.rmse_points`` per axis (one cross-kernel pass per ``v``).
2. MLE (:func:`gpstudy.refinement.refine_mle`). Each dataset's best scan
   point, and every other maximum of its profile along ``v`` close to it, is
   refined by a bracketed search between its neighbouring scan values (a
   guarded Cholesky per point), then in the noise ratio. The optimum is the
   best point evaluated, so it is never below the scan's best point
   (``benchmarks/bench_learned_optima.py`` checks it against a denser lattice).
   Its near-optimal set (:func:`gpstudy.refinement.near_optimal_set`) holds
   the points whose eq 25 lies within half a nat of the optimum's, which the
   data do not tell apart from it, summarised as an interval per hyperparameter.
3. RMSE (``rmse``: the paper's plain pixel RMSE of the eq 13 reconstruction on
   the ``learning.eval_resolution`` grid; ``rmse_clamped``: both images
   clamped at the scene's ``metrics.clamp_quantile``,
   :func:`gpcore.metrics.clamped_rmse`). The optimum is the best point of the
   RMSE lattice; its *near-optimal set* is every lattice point whose RMSE is
   within ``settings.near_optimal_rtol`` of it, summarised as an interval per
   hyperparameter. Near its minimum the RMSE is flat, so the argmin alone
   carries no information beyond that set.

Status of each learned parameter (a record's ``status``, :data:`STATUSES`):
``lower``/``upper`` when the optimum lies on that search bound (the objective
improves toward it: a censored value, "at most / at least the bound");
``unidentified`` when the data do not identify it: for MLE, when eq 25's
profile along the parameter varies by less than :data:`IDENTIFY_NATS` over
the whole box (the 95 % profile-likelihood interval covers the box; the
white-noise limit ``ls -> 0``, where ``K -> I`` and eq 25 no longer depends on
``sn'``, is such a case), for RMSE when the near-optimal set spans the box;
``interior`` otherwise. ``white_noise``: an MLE optimum less than
``settings.white_noise_nats`` above the white-noise model ``Q' = I``.

With a :class:`gpstudy.learning_cache.LearningCache` a job reuses the records
of every dataset whose data and settings are unchanged and learns only the
others, on an evaluator of their columns: the same records as learning them
among all datasets.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field

import numpy as np

from gpcore import kernels as _kernels
from gpcore.likelihood import profiled_log_likelihood_from_factor
from gpcore.linalg import CholeskyError, guarded_cholesky

from .evaluator import RMSE_FIELDS, SharedEvaluator
from .refinement import refine_mle

__all__ = [
    "CRITERIA",
    "IDENTIFY_NATS",
    "RECORD_FIELDS",
    "RMSE_CRITERIA",
    "STATUSES",
    "LearningResult",
    "LearningSettings",
    "Scan",
    "check_records",
    "learn",
    "mle_status",
    "rmse_optimum",
    "scan",
]

CRITERIA = ("mle", "rmse", "rmse_clamped")

#: the criteria evaluated on the eval grid (an RMSE of the eq 13 prediction: the PointValues field of that name)
RMSE_CRITERIA = ("rmse", "rmse_clamped")

#: what a learned parameter is (see the module docstring)
STATUSES = ("interior", "lower", "upper", "unidentified")

#: half the 95 % quantile of chi^2 with one degree of freedom: the profile-likelihood interval's depth in nats
IDENTIFY_NATS = 1.92

#: fields every result record carries (and the table scripts check)
RECORD_FIELDS = ("kernel", "n", "scene", "r", "criterion", "param", "value", "noise_ratio", "objective",
                 "log_likelihood", "white_noise_gain", "white_noise", "status", "near_optimal",
                 "near_optimal_points")


@dataclass(frozen=True)
class LearningSettings:
    """How :func:`learn` scans the search box and judges its optima.

    Parameters
    ----------
    criteria : tuple of str
        Of :data:`CRITERIA`.
    bounds : (float, float) or None
        Search bounds of the kernel parameter (``ls`` or ``sg``); ``None``: the
        kernel's ``gpcore.kernels.DEFAULT_BOUNDS``.
    noise_ratio_bounds : (float, float)
        Search bounds of ``sn'`` (``learning.noise_ratio_bounds``).
    points, noise_ratios : int
        Lattice points of the scan along ``ln v`` and ``ln sn'``, bounds included.
    rmse_points : int
        Points per axis of the RMSE lattice, nested in the scan: ``points - 1``
        and ``noise_ratios - 1`` must be multiples of ``rmse_points - 1``.
    near_optimal_rtol : float
        The near-optimal set of an RMSE criterion: lattice points whose RMSE is
        at most ``(1 + near_optimal_rtol)`` times the optimum's.
    white_noise_nats : float
        An MLE optimum less than this above the white-noise model ``Q' = I``
        is flagged ``white_noise`` (default 3: ``2 x 3 < chi2_2(0.95) = 5.99``).
    refine_steps : int
        Model steps (guarded Choleskys) per refined MLE maximum at most.
    refine_nats : float
        An MLE refinement stops when its model predicts less gain than this.
    """

    criteria: tuple = CRITERIA
    bounds: tuple | None = None
    noise_ratio_bounds: tuple = (1e-3, 3.0)
    points: int = 33
    noise_ratios: int = 49
    rmse_points: int = 17
    near_optimal_rtol: float = 0.01
    white_noise_nats: float = 3.0
    refine_steps: int = 6
    refine_nats: float = 3e-3

    def __post_init__(self):
        object.__setattr__(self, "criteria", tuple(self.criteria))
        bad = [c for c in self.criteria if c not in CRITERIA]
        if bad or not self.criteria or len(set(self.criteria)) != len(self.criteria):
            raise ValueError(f"criteria must be distinct names of {CRITERIA}, got {self.criteria}")
        for name, lo_hi in (("bounds", self.bounds), ("noise_ratio_bounds", self.noise_ratio_bounds)):
            if lo_hi is not None:
                lo, hi = (float(x) for x in lo_hi)
                if not (0 < lo < hi < np.inf):
                    raise ValueError(f"{name} must satisfy 0 < low < high < inf, got {lo_hi!r}")
                object.__setattr__(self, name, (lo, hi))
        for name in ("points", "noise_ratios", "rmse_points", "refine_steps"):
            x = getattr(self, name)
            if isinstance(x, bool) or int(x) != x or x < (0 if name == "refine_steps" else 3):
                raise ValueError(f"{name} must be an integer >= {0 if name == 'refine_steps' else 3}, got {x!r}")
        for name in ("points", "noise_ratios"):
            if (getattr(self, name) - 1) % (self.rmse_points - 1):
                raise ValueError(f"{name} - 1 must be a multiple of rmse_points - 1 (a nested RMSE lattice), "
                                 f"got {name} = {getattr(self, name)} and rmse_points = {self.rmse_points}")
        for name in ("near_optimal_rtol", "white_noise_nats", "refine_nats"):
            if not (np.isfinite(getattr(self, name)) and getattr(self, name) > 0):
                raise ValueError(f"{name} must be a positive number, got {getattr(self, name)!r}")

    @classmethod
    def from_config(cls, learning: dict) -> "LearningSettings":
        """The settings of the validated config's ``learning`` section."""
        scan = learning["scan"]
        return cls(criteria=tuple(learning["criteria"]), noise_ratio_bounds=tuple(learning["noise_ratio_bounds"]),
                   points=scan["points"], noise_ratios=scan["noise_ratios"], rmse_points=scan["rmse_points"],
                   near_optimal_rtol=learning["near_optimal_rtol"])

    def box(self, kernel: str) -> dict:
        """``{param: (low, high), "noise_ratio": (low, high)}`` of ``kernel``."""
        param = _kernels.HYPER_NAMES[_kernels.check_kernel_name(kernel)]
        bounds = self.bounds if self.bounds is not None else _kernels.DEFAULT_BOUNDS[kernel][param]
        return {param: tuple(float(b) for b in bounds), "noise_ratio": self.noise_ratio_bounds}

    def as_dict(self) -> dict:
        """The settings as JSON-able data (a result's ``meta``, the learning cache's key)."""
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}


# ------------------------------------------------------------------ the scan
@dataclass
class Scan:
    """Every dataset's objectives on the lattice of :func:`scan`.

    ``values (M,)`` of ``v`` and ``noise_ratios (S,)``; ``ll (M, S, D)`` eq 25;
    ``relative_jitter (M, S)``; ``rmse_rows``/``rmse_cols``: the indices of the
    RMSE lattice in ``values``/``noise_ratios``, and ``rmse[f] (Mr, Sr, D)``
    for each of :data:`gpstudy.evaluator.RMSE_FIELDS` there (empty without
    RMSE criteria).
    """

    values: np.ndarray
    noise_ratios: np.ndarray
    ll: np.ndarray
    relative_jitter: np.ndarray
    rmse_rows: np.ndarray
    rmse_cols: np.ndarray
    rmse: dict = field(default_factory=dict)

    def arrays(self) -> dict:
        """The scan as named arrays (a learn job's ``N{n}_points.npz``)."""
        return {"values": self.values, "noise_ratios": self.noise_ratios, "ll": self.ll,
                "relative_jitter": self.relative_jitter, "rmse_rows": self.rmse_rows,
                "rmse_cols": self.rmse_cols, **{f"rmse_{k}" if k != "rmse" else k: v for k, v in self.rmse.items()}}

    def column(self, d: int) -> dict:
        """Dataset ``d``'s values of the scan as named arrays (a learning cache entry's)."""
        return {"ll": self.ll[:, :, d], "relative_jitter": self.relative_jitter,
                **{f: v[:, :, d] for f, v in self.rmse.items()}}

    @classmethod
    def of_columns(cls, template: "Scan", columns: list) -> "Scan":
        """The scan of ``columns`` (:meth:`column` dicts, one per dataset) on ``template``'s lattice."""
        return cls(template.values, template.noise_ratios, np.stack([c["ll"] for c in columns], axis=2),
                   columns[0]["relative_jitter"], template.rmse_rows, template.rmse_cols,
                   {f: np.stack([c[f] for c in columns], axis=2) for f in template.rmse})


def _log_lattice(lo, hi, m) -> np.ndarray:
    """``m`` log-spaced points from ``lo`` to ``hi``, the bounds exactly."""
    x = np.exp(np.linspace(np.log(lo), np.log(hi), int(m)))
    x[0], x[-1] = lo, hi
    return x


def lattice(kernel: str, settings: LearningSettings, with_rmse: bool) -> Scan:
    """The scan's lattice for ``kernel`` (a :class:`Scan` of no dataset): its values of ``v`` and ``sn'``,
    log-spaced over the box with the bounds exactly, and the RMSE lattice's rows and columns in them."""
    box = settings.box(kernel)
    (vlo, vhi), (slo, shi) = box[_kernels.HYPER_NAMES[kernel]], box["noise_ratio"]
    values, noise = _log_lattice(vlo, vhi, settings.points), _log_lattice(slo, shi, settings.noise_ratios)
    stride_v = (settings.points - 1) // (settings.rmse_points - 1)
    stride_s = (settings.noise_ratios - 1) // (settings.rmse_points - 1)
    rows = np.arange(0, settings.points, stride_v) if with_rmse else np.arange(0)
    cols = np.arange(0, settings.noise_ratios, stride_s) if with_rmse else np.arange(0)
    shape = (values.size, noise.size)
    return Scan(values, noise, np.empty(shape + (0,)), np.zeros(shape), rows, cols,
                {f: np.empty((rows.size, cols.size, 0)) for f in RMSE_FIELDS} if with_rmse else {})


def _with_rmse(settings: LearningSettings) -> bool:
    return bool(set(RMSE_CRITERIA) & set(settings.criteria))


def scan(evaluator: SharedEvaluator, settings: LearningSettings, progress=None) -> Scan:
    """Eq 25 of every dataset on the scan lattice, the RMSEs on its RMSE sub-lattice (one row of ``v`` per call).

    ``progress(i, m)`` after row ``i`` of ``m``.
    """
    with_rmse = _with_rmse(settings)
    if with_rmse and not evaluator.data.has_rmse:
        raise ValueError(f"criteria {[c for c in settings.criteria if c in RMSE_CRITERIA]} need datasets "
                         "with eval_dirs/reference")
    grid = lattice(evaluator.kernel_name, settings, with_rmse)
    values, noise, rows, cols = grid.values, grid.noise_ratios, grid.rmse_rows, grid.rmse_cols
    D = evaluator.data.targets.shape[1]
    out = Scan(values, noise, np.empty((values.size, noise.size, D)), np.empty((values.size, noise.size)),
               rows, cols, {f: np.empty((rows.size, cols.size, D)) for f in RMSE_FIELDS} if with_rmse else {})
    for i, v in enumerate(values):
        row_rmse = i in set(rows.tolist())
        flags = [row_rmse and j in set(cols.tolist()) for j in range(noise.size)]
        pvs = evaluator.evaluate([(v, s) for s in noise], flags)
        for j, pv in enumerate(pvs):
            out.ll[i, j], out.relative_jitter[i, j] = pv.ll, pv.relative_jitter
        if row_rmse:
            ri = int(np.searchsorted(rows, i))
            for f in RMSE_FIELDS:
                out.rmse[f][ri] = np.array([getattr(pvs[j], f) for j in cols])
        if progress is not None:
            progress(i + 1, values.size)
    if not np.isfinite(out.ll).any(axis=(0, 1)).all():
        raise CholeskyError(f"{evaluator.kernel_name}: every point of the scan failed to factorise for some dataset")
    return out


# ------------------------------------------------------------------ records
def _bound_status(x, lo, hi) -> str:
    """``lower``/``upper`` for a value on a bound (to rounding), else ``interior``."""
    tiny = 1e-9 * max(abs(lo), abs(hi))
    return "lower" if x <= lo + tiny else "upper" if x >= hi - tiny else "interior"


def mle_status(sc: Scan, d: int, v: float, sn: float, box: dict, param: str, white_noise: bool) -> dict:
    """Status of an MLE optimum's two parameters (module docstring): a profile of eq 25 over the scan that
    varies by less than :data:`IDENTIFY_NATS` across the box leaves its parameter unidentified."""
    F = sc.ll[:, :, d]
    status = {}
    for key, x, profile in ((param, v, np.max(F, axis=1)), ("noise_ratio", sn, np.max(F, axis=0))):
        flat = np.ptp(profile[np.isfinite(profile)]) < IDENTIFY_NATS
        status[key] = "unidentified" if flat else _bound_status(x, *box[key])
    if white_noise:  # Q' ~ (1 + sn'^2) I: eq 25 no longer depends on the noise ratio
        status["noise_ratio"] = "unidentified"
    return status


def rmse_optimum(sc: Scan, d: int, crit: str, rtol: float, box: dict, param: str) -> dict:
    """The RMSE lattice's best point of dataset ``d`` by ``crit``, its near-optimal set and the statuses."""
    R = sc.rmse[crit][:, :, d]
    bi, bj = np.unravel_index(int(np.argmin(R)), R.shape)
    best = float(R[bi, bj])
    near = np.argwhere(R <= best + rtol * abs(best))
    v, s = sc.values[sc.rmse_rows], sc.noise_ratios[sc.rmse_cols]
    interval = {param: [float(v[near[:, 0]].min()), float(v[near[:, 0]].max())],
                "noise_ratio": [float(s[near[:, 1]].min()), float(s[near[:, 1]].max())]}
    status = {}
    for key, x in ((param, float(v[bi])), ("noise_ratio", float(s[bj]))):
        spans = interval[key][0] <= box[key][0] and interval[key][1] >= box[key][1]
        status[key] = "unidentified" if spans else _bound_status(x, *box[key])
    i, j = int(sc.rmse_rows[bi]), int(sc.rmse_cols[bj])
    return {"value": float(v[bi]), "noise_ratio": float(s[bj]), "objective": best,
            "log_likelihood": float(sc.ll[i, j, d]), "relative_jitter": float(sc.relative_jitter[i, j]),
            **{f: _finite_or_none(sc.rmse[f][bi, bj, d]) for f in RMSE_FIELDS},
            "status": status, "near_optimal": interval, "near_optimal_points": int(len(near))}


def _finite_or_none(x):
    return float(x) if np.isfinite(x) else None


def _white_noise_ll(evaluator) -> np.ndarray:
    """Eq 25 of every dataset under the white-noise model ``Q' = I`` (the ``ls -> 0`` limit)."""
    eye = guarded_cholesky(np.eye(evaluator.data.n), context="white-noise reference Q' = I")
    return np.atleast_1d(profiled_log_likelihood_from_factor(eye, evaluator.data.targets, evaluator.mean))


def _records(evaluator, sc: Scan, mle: list, settings: LearningSettings) -> dict:
    """``{(criterion, column): record}`` of every dataset of ``evaluator`` and criterion."""
    data, param, name = evaluator.data, evaluator.param, evaluator.kernel_name
    box = settings.box(name)
    white = _white_noise_ll(evaluator)
    out = {}
    for d, (scene, r) in enumerate(data.labels):
        head = {"kernel": name, "n": data.n, "scene": scene, "r": int(r), "param": param}
        for crit in settings.criteria:
            if crit == "mle":
                x, y, f, refined, near = mle[d]
                v, sn = float(np.exp(x)), float(np.exp(y))
                v, sn = (float(np.clip(a, *box[k])) for a, k in ((v, param), (sn, "noise_ratio")))
                interval = {k: [min(float(np.clip(np.exp(near[a][0]), *box[k])), u),
                                max(float(np.clip(np.exp(near[a][1]), *box[k])), u)]
                            for k, a, u in ((param, "x", v), ("noise_ratio", "y", sn))}
                rec = {"value": v, "noise_ratio": sn, "objective": f, "log_likelihood": f,
                       **dict.fromkeys(RMSE_FIELDS), "near_optimal": interval,
                       "near_optimal_points": near["points"], "near_optimal_model": near["model"],
                       "refined": bool(refined)}
            else:
                rec = rmse_optimum(sc, d, crit, settings.near_optimal_rtol, box, param)
            gain = float(rec["log_likelihood"] - white[d])
            wn = bool(crit == "mle" and gain < settings.white_noise_nats)
            if crit == "mle":
                rec["status"] = mle_status(sc, d, rec["value"], rec["noise_ratio"], box, param, wn)
            out[crit, d] = {**head, "criterion": crit, **rec, "white_noise_gain": gain, "white_noise": wn}
    return out


# ------------------------------------------------------------------ the learner
@dataclass
class LearningResult:
    """Records (one dict per dataset and criterion, datasets fastest), run metadata and the scan."""

    records: list
    meta: dict
    scan: Scan | None = field(repr=False, default=None)


def learn(evaluator: SharedEvaluator, settings: LearningSettings = LearningSettings(), cache=None,
          progress=None) -> LearningResult:
    """Learn ``(v, sn')`` of every dataset of ``evaluator`` by each criterion of ``settings``.

    Parameters
    ----------
    evaluator : SharedEvaluator
        The datasets of one ``(kernel, N)`` and their shared factorisations.
    settings : LearningSettings
    cache : gpstudy.learning_cache.LearningCache, optional
        Reuse the records of every dataset whose key is in it; learn the
        others (on an evaluator of their columns) and store theirs.
    progress : callable, optional
        ``progress(i, m)`` after scan row ``i`` of ``m``.

    Returns
    -------
    LearningResult
        ``records`` (:data:`RECORD_FIELDS`, per criterion then dataset),
        ``meta`` (settings, what was reused, what the work cost) and the scan
        of every dataset (a reused one's from the cache).
    """
    data, D = evaluator.data, evaluator.data.targets.shape[1]
    keys = cache.keys(evaluator, settings.as_dict()) if cache is not None else [None] * D
    reused = {d: entry for d in range(D)
              if (entry := _cached_entry(cache, keys[d], data.labels[d], settings.criteria)) is not None}
    todo = [d for d in range(D) if d not in reused]
    ev = evaluator if len(todo) in (0, D) else SharedEvaluator(
        evaluator.kernel_name, data.subset(todo), mean=evaluator.mean, band_min_points=evaluator.band_min_points,
        half_turn=evaluator.half_turn)
    t0 = time.perf_counter()
    sc = lattice(evaluator.kernel_name, settings, _with_rmse(settings))
    found, refined_points = {}, 0
    if todo:
        sc = scan(ev, settings, progress)
        mle, refined_points = refine_mle(ev, sc, settings) if "mle" in settings.criteria else ([], 0)
        found = _records(ev, sc, mle, settings)
    wall = time.perf_counter() - t0
    new = {(c, d): found[c, j] for j, d in enumerate(todo) for c in settings.criteria}
    for j, d in enumerate(todo if cache is not None else ()):
        cache.store(keys[d], data.labels[d], [new[c, d] for c in settings.criteria], sc.column(j))
    records = [reused[d][0][i] if d in reused else new[c, d] for i, c in enumerate(settings.criteria)
               for d in range(D)]
    columns = [reused[d][1] if d in reused else sc.column(todo.index(d)) for d in range(D)]
    meta = {"kernel": evaluator.kernel_name, "n": data.n, "param": evaluator.param, "mean": evaluator.mean,
            "settings": settings.as_dict(), "bounds": {k: list(v) for k, v in settings.box(ev.kernel_name).items()},
            "datasets": D, "cache": {"enabled": cache is not None, "reused": len(reused), "searched": len(todo),
                                     "searched_datasets": [[str(data.labels[d][0]), int(data.labels[d][1])]
                                                           for d in todo]},
            "scan_points": int(sc.ll.shape[0] * sc.ll.shape[1]) if todo else 0,
            "refine_points": refined_points, "seconds": wall,
            "seconds_per_dataset": wall / len(todo) if todo else 0.0, **_work(ev)}
    return LearningResult(records=records, meta=meta, scan=Scan.of_columns(sc, columns))


def _work(ev) -> dict:
    """What the evaluator's factorisations and passes cost."""
    return {"factorizations": ev.factorizations, "band_forms": ev.band_forms, "shift_factors": ev.shift_factors,
            "band_fallbacks": ev.band_fallbacks, "half_turn": ev.half_turn,
            "half_turn_fallbacks": ev.half_turn_fallbacks, "rmse_passes": ev.rmse_passes,
            "seconds_by_step": dict(ev.seconds)}


def _cached_entry(cache, key, label, criteria):
    """``(records, scan column)`` of one dataset from the cache, or ``None`` (no cache, no entry, or a malformed
    one: logged)."""
    if cache is None:
        return None
    entry = cache.load(key, label, criteria)
    if entry is None:
        return None
    try:
        return check_records(entry[0], source=str(cache.path(key))), entry[1]
    except ValueError as exc:
        cache.log.warning("learning cache: ignoring entry: %s", exc)
        return None


def _is_finite_number(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool) and bool(np.isfinite(x))


def _check_record(rec, where) -> None:
    """One record's fields (see :func:`check_records`)."""
    missing = [f for f in RECORD_FIELDS if f not in rec or rec[f] is None]
    if missing:
        raise ValueError(f"{where} lacks field(s) {missing}")
    if rec["criterion"] not in CRITERIA:
        raise ValueError(f"{where}: unknown criterion {rec['criterion']!r}")
    for f in ("value", "noise_ratio", "objective", "log_likelihood", "white_noise_gain"):
        if not _is_finite_number(rec[f]):
            raise ValueError(f"{where}: field {f!r} must be a finite number, got {rec[f]!r}")
    if not isinstance(rec["white_noise"], bool):
        raise ValueError(f"{where}: field 'white_noise' must be true or false, got {rec['white_noise']!r}")
    keys = {rec["param"], "noise_ratio"}
    if not isinstance(rec["status"], dict) or set(rec["status"]) != keys \
            or not set(rec["status"].values()) <= set(STATUSES):
        raise ValueError(f"{where}: field 'status' must map {sorted(keys)} to one of {STATUSES}, got {rec['status']!r}")
    crit = rec["criterion"]
    if crit in RMSE_CRITERIA and not _is_finite_number(rec.get(crit)):
        raise ValueError(f"{where}: a {crit!r} record needs a finite {crit!r}, got {rec.get(crit)!r}")
    near = rec["near_optimal"]
    ok = isinstance(near, dict) and set(near) == keys and all(
        isinstance(near[k], list) and len(near[k]) == 2 and near[k][0] <= rec["value" if k != "noise_ratio"
                                                                             else k] <= near[k][1]
        for k in keys)
    if not ok or not isinstance(rec["near_optimal_points"], int) or rec["near_optimal_points"] < 1:
        raise ValueError(f"{where}: a record needs a near_optimal interval per parameter holding the "
                         f"optimum and near_optimal_points >= 1, got {near!r}, {rec['near_optimal_points']!r}")


def check_records(records, source="results") -> list:
    """Validate learning records for the table scripts: every field present, numbers finite, statuses known.

    Raises ``ValueError`` naming ``source``, the record (kernel, n, scene, r,
    criterion) and the offending field.
    """
    if not isinstance(records, list) or not records:
        raise ValueError(f"{source}: no learning records")
    for i, rec in enumerate(records):
        if not isinstance(rec, dict):
            raise ValueError(f"{source}: record {i} is not a mapping")
        label = ", ".join(str(rec.get(k)) for k in ("kernel", "n", "scene", "r", "criterion"))
        _check_record(rec, f"{source}: record {i} ({label})")
    return records
