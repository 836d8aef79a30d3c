"""Batched hyperparameter learning (Section 5.1, Table 2) around one shared factorisation.

:func:`learn` runs one bounded pattern search per (dataset, criterion) in
``(ln v, ln sn')`` (``v`` = ``ls`` or ``sg``) on a shared nested lattice
(:mod:`gpstudy.search`): a coarse grid evaluated for everyone, then compass
polls whose union is de-duplicated and evaluated once per round, everything
memoised. One evaluation is one guarded Cholesky of ``K(v) + sn'^2 I`` that
gives the objectives of *all* datasets of the ``(kernel, N)`` and every criterion
(:class:`gpstudy.evaluator.SharedEvaluator`, wrapped for the search by
:class:`LatticeObjectives`): the criteria are the search's groups, the
datasets its columns. Bounds: ``kernel.bounds`` for ``v``,
``learning.noise_ratio_bounds`` for ``sn'``. MLE searches start from their
coarse-grid model's minimum one level finer (``model_start``) and end with a
polish (:mod:`gpstudy.polish`): a completion stencil, then the best of the
minima of a quadratic and of an axis-polynomial model of it. The likelihood is
sharply peaked (its curvature grows with N), so lattice quantisation costs it
most, and it is skewed along ``ln v``, where the parabola's vertex misses the
optimum and the axis polynomial (degree up to 4) does much better. RMSE
searches may stop one level coarser (``levels`` per criterion): the RMSE is
flat near its optimum.

Criteria. ``mle`` maximises the profiled likelihood (eq 25). ``rmse``
minimises the plain pixel RMSE (the paper's image RMSE) between the reference
-- the scene at the pixel centres of the ``learning.eval_resolution`` equirect
grid -- and the eq 13 reconstruction there; ``rmse_clamped`` minimises the
RMSE of the same reconstruction with both images clamped at the scene's
luminance quantile ``metrics.clamp_quantile`` (:func:`gpcore.metrics.clamped_rmse`),
which a source smaller than the sample spacing no longer dominates. Every RMSE
point gives all of them at once (and the solid-angle-weighted and the log RMSE,
reported beside them): the criteria share each prediction. Default evaluation grid 128 x 64 = 8192 pixels: twice the
largest N, pixel spacing 2.8 deg at the equator against 3.2 deg between N =
4000 samples, so the RMSE sees the reconstruction *between* the samples; a
finer grid costs proportionally more per RMSE evaluation.

A record per (dataset, criterion) gives the optimum, the objective there, the
likelihood (always) and the RMSEs (when evaluated) there, polls and attributed
evaluations and time, convergence, per-parameter ``at_lower``/``at_upper``
flags, the objective's spread over the final stencil per axis (``flat`` when it
is below ``flat_rtol`` relative: the white-noise limit ``ls -> 0``, where
``K -> I`` and eq 25 no longer depends on ``sn'``, shows up as flat *and* at
the lower ``ls`` bound), the jitter of the factorisation at the optimum and
the largest over its final stencil, and ``white_noise_gain``: eq 25 at the
optimum minus eq 25 of the white-noise model ``Q' = I`` (an MLE optimum less
than ``white_noise_nats`` above it is flagged ``white_noise``). ``flagged`` is
true for any bound hit, flat objective, white-noise MLE or unconverged search;
``flagged_value``/``flagged_noise_ratio`` say which learned parameter must not
enter an average (:func:`parameter_flags`): tables must not average those silently.

Product grids with the same evaluator (Figure 4, the Table 3 support rule) are
in :mod:`gpstudy.grids`.

Workflow note: all scenes and rotations of a ``(kernel, N)`` are learned in one
job, so that job reruns when *any* scene changes -- the price of sharing the
factorisations. With a :class:`gpstudy.learning_cache.LearningCache` the
rerun reuses the records of every dataset whose data and settings are
unchanged and searches only the others, on an evaluator of their columns.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from gpcore import kernels as _kernels
from gpcore.likelihood import profiled_log_likelihood_from_factor
from gpcore.linalg import CholeskyError, guarded_cholesky

from .evaluator import RMSE_FIELDS, SharedEvaluator, rmse_values
from .search import Lattice, lattice_search

__all__ = [
    "CRITERIA",
    "RMSE_CRITERIA",
    "RECORD_FIELDS",
    "LatticeObjectives",
    "LearningResult",
    "check_records",
    "learn",
    "parameter_flags",
]

CRITERIA = ("mle", "rmse", "rmse_clamped")

#: the criteria evaluated on the eval grid (an RMSE of the eq 13 prediction: the PointValues field of that name)
RMSE_CRITERIA = ("rmse", "rmse_clamped")

#: fields every result record carries (and the table scripts check)
RECORD_FIELDS = ("kernel", "n", "scene", "r", "criterion", "param", "value", "noise_ratio",
                 "objective", "log_likelihood", "white_noise_gain", "converged", "flagged",
                 "white_noise", "at_lower", "at_upper", "flat")


# ------------------------------------------------------------------ the learner
@dataclass
class LearningResult:
    """Records (one dict per dataset and criterion), run metadata and every evaluated point."""

    records: list
    meta: dict
    points: dict = field(repr=False, default_factory=dict)

    def memo_arrays(self) -> dict:
        """Evaluated points as arrays: ``v, noise_ratio, ll (m, D)``, each of ``RMSE_FIELDS`` (NaN = not evaluated).

        ``D`` counts the datasets searched (``meta["cache"]["searched_datasets"]``), none when all were reused.
        """
        pts = list(self.points.values())
        D = len(pts[0].ll) if pts else 0
        nan = np.full(D, np.nan)
        out = {
            "v": np.array([p.v for p in pts]),
            "noise_ratio": np.array([p.noise_ratio for p in pts]),
            "ll": np.array([p.ll for p in pts]).reshape(len(pts), D),
        }
        for f in RMSE_FIELDS:
            out[f] = np.array([nan if getattr(p, f) is None else getattr(p, f) for p in pts]).reshape(len(pts), D)
        out["rmse_evaluated"] = np.array([p.rmse is not None for p in pts], dtype=bool)
        out["relative_jitter"] = np.array([p.relative_jitter for p in pts])
        return out


class LatticeObjectives:
    """The search's ``evaluate``: lattice points to ``(v, sn')``, evaluated by a :class:`SharedEvaluator`.

    A lattice index (or the off-lattice point of a polish) is ``(ln v, ln sn')``
    on ``lattice``. Called with ``{point: set(criteria)}``, it evaluates every
    point in one :meth:`SharedEvaluator.evaluate` call (RMSEs where a criterion
    of :data:`RMSE_CRITERIA` is asked) and returns ``{(point, criterion):
    values over the datasets}``: ``-ll`` for ``mle`` (the search minimises) and
    the RMSE of that name for ``rmse`` and ``rmse_clamped`` wherever the
    evaluator computed the RMSEs (all of one prediction). ``points`` keeps the
    :class:`PointValues` of every point by lattice point; a point evaluated
    again without RMSEs keeps those it had.

    RMSE rows (``rmse_step``, the RMSE searches' finest step in lattice units,
    or ``None`` for none): an RMSE pass evaluates the cross kernel once per
    ``v``, and the RMSE searches come back to a ``v`` in a later round for the
    noise ratios next to the ones they asked (the ``+-`` steps of their
    compass), which costs that ``v`` a second pass. So where a call's row of
    one lattice ``v`` is long enough for a band form
    (``evaluator.band_min_points`` points) and wants RMSEs, the call also
    evaluates the RMSE-lattice neighbours of its RMSE points (``+- rmse_step``
    in noise ratio, at that ``v``; a band shift each, columns of the same
    pass: a whole row measured slower for the cheap kernels). Those
    extra points are kept in ``prefetched``, hidden from the search (its
    memo, jumps and models see a point only once it asks for it), and served
    from there when it does: a request without RMSE criteria gets the point's
    likelihood alone, and its RMSEs stay hidden until a request asks for them.
    ``prefetched_points`` and ``prefetch_served`` (RMSEs served) count them.
    """

    def __init__(self, evaluator: SharedEvaluator, lattice: Lattice, rmse_step: int | None = None):
        self.evaluator, self.lattice = evaluator, lattice
        if rmse_step is not None and (int(rmse_step) != rmse_step or rmse_step < 1):
            raise ValueError(f"rmse_step must be an integer >= 1 or None, got {rmse_step!r}")
        self.rmse_step = None if rmse_step is None else int(rmse_step)
        self.points: dict = {}
        self.prefetched: dict = {}
        self.prefetched_points = self.prefetch_served = 0

    def hyperparameters(self, index) -> np.ndarray:
        """``(v, sn')`` of a lattice point (or ``(m, 2)`` of an ``(m, 2)`` array of them)."""
        return np.exp(self.lattice.coords(index))

    def __call__(self, requests) -> dict:
        out = {}
        for k in [k for k in requests if k in self.prefetched]:
            if set(RMSE_CRITERIA) & set(requests[k]):
                self._deliver(k, self.prefetched.pop(k), out)
                self.prefetch_served += 1
            else:  # its likelihood alone: the RMSEs stay hidden until a request asks for them
                self._deliver(k, replace(self.prefetched[k], **dict.fromkeys(RMSE_FIELDS)), out)
        keys = [k for k in requests if (k, "mle") not in out]
        if not keys:
            return out
        asked = [bool(set(RMSE_CRITERIA) & set(requests[k])) for k in keys]
        extra = self._row_prefetch(keys, asked)
        xy = self.hyperparameters(np.array(keys + extra))
        vals = self.evaluator.evaluate([tuple(p) for p in xy], asked + [True] * len(extra))
        for k, pv in zip(keys, vals):
            self._deliver(k, pv, out)
        self.prefetched.update(zip(extra, vals[len(keys):]))
        self.prefetched_points += len(extra)
        return out

    def _deliver(self, k, pv, out):
        """Record ``pv`` as the values of point ``k`` and put its objectives in ``out``."""
        old = self.points.get(k)
        if old is not None and old.rmse is not None and pv.rmse is None:
            for f in RMSE_FIELDS:
                setattr(pv, f, getattr(old, f))
        self.points[k] = pv
        out[(k, "mle")] = -pv.ll
        if pv.rmse is not None:
            for c in RMSE_CRITERIA:
                out[(k, c)] = getattr(pv, c)

    def _row_prefetch(self, keys, asked) -> list:
        """The RMSE-lattice points to add to a call: see the class docstring (none without ``rmse_step``)."""
        if self.rmse_step is None:
            return []
        rows: dict = {}
        for k, a in zip(keys, asked):
            rows.setdefault(k[0], []).append((k[1], a))
        known = set(keys) | set(self.points) | set(self.prefetched)
        extra, top = [], int(self.lattice.size[1])
        for iv, pts in rows.items():
            if len(pts) >= self.evaluator.band_min_points and float(iv).is_integer():
                near = sorted({j + d for j, a in pts if a for d in (-self.rmse_step, self.rmse_step)})
                extra += [(iv, j) for j in near if 0 <= j <= top and float(j).is_integer() and (iv, j) not in known]
        return list(dict.fromkeys(extra))


def learn(evaluator: SharedEvaluator, criteria=CRITERIA, *, bounds=None, noise_ratio_bounds=(1e-3, 3.0),
          grid=5, levels=3, ftol=1e-6, flat_rtol=1e-8, white_noise_nats=3.0, max_rounds=200, jump=True,
          isolate=None, polish=("mle",), polish_atol=0.01, rmse_rows=True, exhaustive=(), cache=None,
          progress=None) -> LearningResult:
    """Learn ``(v, sn')`` per dataset by each criterion, sharing every factorisation.

    ``criteria``: ``"mle"`` maximises eq 25, ``"rmse"`` minimises the plain pixel
    RMSE of eq 13 on the evaluation grid, ``"rmse_clamped"`` its clamped RMSE
    (:func:`gpcore.metrics.clamped_rmse` with the datasets' ``clamp``). ``bounds``: ``(low, high)`` of ``v``
    (default ``kernels.DEFAULT_BOUNDS``); ``noise_ratio_bounds`` likewise.
    ``grid`` coarse points per axis (int or pair), ``levels`` step halvings
    (an int, or one per criterion): the final lattice step is
    ``ln(high / low) / ((grid - 1) 2^levels)`` per axis. ``ftol`` relative improvement to move; ``flat_rtol`` relative
    stencil spread under which an axis counts as flat (and a search stops).
    ``polish``: criteria whose searches end with off-lattice steps to the
    minima of local models of their final stencil (default MLE only: the
    likelihood is sharply peaked -- its curvature grows with N -- so lattice
    quantisation costs it most, while an RMSE polish point would cost a
    cross-kernel pass each for flat objectives).
    ``polish_atol``: the second polish candidate is evaluated only where the
    first missed its model's prediction by more than this (objective units:
    nats for ``mle``; the default 0.01 is a likelihood ratio of 1.01).
    ``white_noise_nats``: an MLE optimum whose eq 25 exceeds that of the
    white-noise model ``Q' = I`` by less than this is flagged ``white_noise``
    (default 3: the likelihood-ratio test of 2 extra parameters at 95 %,
    ``2 x 3 < chi2_2(0.95) = 5.99``, cannot tell it from white noise).
    ``isolate``: ``None`` (default) lets every search read every point (the
    jump and the local models use what other searches paid for);
    ``"scene"`` lets the searches of one scene's datasets (every rotation and
    criterion) read only the points they asked for (the ``circles`` of
    :class:`gpstudy.search.SearchOptions`), so that a scene's records do not
    depend on which other scenes are learned beside it, and ``"dataset"``
    isolates every dataset likewise (see :mod:`gpstudy.learning_cache` for why
    the default shares). ``rmse_rows``: evaluate the RMSE-lattice neighbours of
    the RMSE points of a band-form row in the pass that asks for them, and keep them for later
    requests (:class:`LatticeObjectives`; the optima are the same, the RMSE
    passes fewer; ``benchmarks/bench_rmse_rows.py``). ``exhaustive``: criteria
    whose optimum is the best point of their whole final lattice (every point
    evaluated, a row of noise ratios per call so that each row shares a band
    form and one RMSE pass; :class:`gpstudy.search.SearchOptions`
    ``dense_start`` at the final step) instead of a pattern search's: the
    RMSE surfaces have local minima a search can stop in
    (``benchmarks/bench_learned_optima.py``). ``cache``
    (:class:`gpstudy.learning_cache.LearningCache`): reuse the records of every
    dataset whose key is in it, search only the others (all their criteria)
    and store their records; ``meta["cache"]`` counts both.
    """
    criteria = tuple(criteria)
    name, param = evaluator.kernel_name, evaluator.param
    lattice, box, lv = _checked_lattice(evaluator, criteria, bounds, noise_ratio_bounds, grid, levels)
    top = lattice.levels
    settings = {
        "criteria": list(criteria), "param": param, "mean": evaluator.mean,
        "bounds": box, "grid": [int(x) for x in lattice.grid], "levels": lv, "ftol": ftol,
        "flat_rtol": flat_rtol, "white_noise_nats": white_noise_nats, "max_rounds": int(max_rounds),
        "jump": bool(jump), "isolate": isolate, "polish": list(polish), "polish_atol": polish_atol,
        "rmse_rows": bool(rmse_rows), "exhaustive": list(exhaustive),
    }
    if set(exhaustive) - set(criteria):
        raise ValueError(f"exhaustive must name criteria of {criteria}, got {exhaustive!r}")
    min_step = {c: 2 ** (top - lv[c]) for c in criteria}
    options = dict(ftol=ftol, max_rounds=max_rounds, jump=jump, flat_rtol=flat_rtol, polish=polish,
                   polish_atol=polish_atol, model_start=True, min_step=min_step,
                   dense_start={c: min_step[c] for c in exhaustive if lv[c] > 0})
    data, D = evaluator.data, evaluator.data.targets.shape[1]
    keys = cache.keys(evaluator, settings) if cache is not None else [None] * D
    reused, todo = _split_by_cache(cache, keys, data, criteria, isolate)
    # the searched datasets only: the solves and RMSE passes scale with the columns evaluated
    ev = evaluator if len(todo) in (0, D) else SharedEvaluator(
        name, data.subset(todo), mean=evaluator.mean, band_min_points=evaluator.band_min_points,
        half_turn=evaluator.half_turn)
    rmse_steps = [options["min_step"][c] for c in criteria if c in RMSE_CRITERIA]
    objectives = LatticeObjectives(ev, lattice, rmse_step=min(rmse_steps) if rmse_steps and rmse_rows else None)
    options["circles"] = _circles(ev.data, isolate)
    found, outcome, wall = _search(ev, objectives, lattice, criteria, range(len(todo)), options,
                                   white_noise_nats, progress)
    new = {(c, d): found[c, j] for j, d in enumerate(todo) for c in criteria}
    for d in todo if cache is not None else ():
        cache.store(keys[d], data.labels[d], [new[c, d] for c in criteria])
    records = [reused[d][i] if d in reused else new[c, d] for i, c in enumerate(criteria) for d in range(D)]
    meta = {"kernel": name, "n": data.n, **settings,
            "final_step_ln": {c: (lattice.unit * options["min_step"][c]).tolist() for c in criteria},
            **_run_meta(data, ev, outcome, wall, todo, len(reused), cache is not None),
            "rmse_prefetched_points": objectives.prefetched_points, "rmse_prefetch_served": objectives.prefetch_served}
    return LearningResult(records=records, meta=meta, points=objectives.points)


def _checked_lattice(evaluator, criteria, bounds, noise_ratio_bounds, grid, levels):
    """The search lattice of :func:`learn` in ``(ln v, ln sn')``, its box and levels per criterion, checked.

    Returns ``(lattice, box, levels)``: ``box`` ``{param: [low, high], "noise_ratio": [low, high]}``
    and ``levels`` ``{criterion: int}``; the lattice nests ``max(levels)`` halvings.
    """
    bad = [c for c in criteria if c not in CRITERIA]
    if bad or not criteria:
        raise ValueError(f"criteria must be a non-empty subset of {CRITERIA}, got {criteria}")
    grid_criteria = [c for c in criteria if c in RMSE_CRITERIA]
    if grid_criteria and not evaluator.data.has_rmse:
        raise ValueError(f"criteria {grid_criteria} need datasets with eval_dirs/reference")
    param = evaluator.param
    lo, hi = bounds if bounds is not None else _kernels.DEFAULT_BOUNDS[evaluator.kernel_name][param]
    nlo, nhi = noise_ratio_bounds
    for what, a, b in ((param, lo, hi), ("noise_ratio", nlo, nhi)):
        if not (0 < a < b and np.isfinite(b)):
            raise ValueError(f"bounds of {what} must satisfy 0 < low < high < inf, got ({a}, {b})")
    g = (grid, grid) if np.isscalar(grid) else tuple(grid)
    lv = dict(levels) if isinstance(levels, dict) else {c: levels for c in criteria}
    if set(criteria) - set(lv):
        raise ValueError(f"levels must be one integer or one per criterion of {criteria}, got {levels!r}")
    lv = {c: int(lv[c]) for c in criteria}
    lattice = Lattice((np.log(lo), np.log(nlo)), (np.log(hi), np.log(nhi)), g, max(lv.values()))
    box = {param: [float(lo), float(hi)], "noise_ratio": [float(nlo), float(nhi)]}
    return lattice, box, lv


def _run_meta(data, ev, outcome, wall, todo, reused, cached) -> dict:
    """What a :func:`learn` run cost and what it searched (``todo``: the searched datasets of ``data``)."""
    return {
        "datasets": data.targets.shape[1],
        "cache": {"enabled": cached, "reused": reused, "searched": len(todo),
                  "searched_datasets": [[str(data.labels[d][0]), int(data.labels[d][1])] for d in todo]},
        "unique_points": outcome.unique_points if outcome else 0, "factorizations": ev.factorizations,
        "rmse_passes": ev.rmse_passes, "rounds": outcome.rounds if outcome else 0, "seconds": wall,
        "seconds_by_step": dict(ev.seconds), "band_forms": ev.band_forms,
        "shift_factors": ev.shift_factors, "band_fallbacks": ev.band_fallbacks, "half_turn": ev.half_turn,
        "half_turn_fallbacks": ev.half_turn_fallbacks,
        "seconds_per_dataset": wall / len(todo) if todo else 0.0,
    }


def _circles(data, isolate):
    """``{column: label}`` of :class:`gpstudy.search.SearchOptions` for ``isolate``, or ``None``."""
    if isolate is None:
        return None
    if isolate not in ("scene", "dataset"):
        raise ValueError(f"isolate must be 'scene', 'dataset' or None, got {isolate!r}")
    return {d: (label[0] if isolate == "scene" else label) for d, label in enumerate(data.labels)}


def _split_by_cache(cache, keys, data, criteria, isolate):
    """``({d: cached records}, [datasets to search])``: a circle of ``isolate`` is searched whole or not at all."""
    D = len(data.labels)
    reused = {}
    for d in range(D):
        recs = _cached_records(cache, keys[d], data.labels[d], criteria)
        if recs is not None:
            reused[d] = recs
    circle = _circles(data, isolate) or {d: d for d in range(D)}
    redo = {circle[d] for d in range(D) if d not in reused}
    todo = [d for d in range(D) if circle[d] in redo]
    return {d: recs for d, recs in reused.items() if d not in todo}, todo


def _cached_records(cache, key, label, criteria):
    """The cached records of one dataset, or ``None`` (no cache, no entry, or a malformed one: logged)."""
    if cache is None:
        return None
    records = cache.load(key, label, criteria)
    if records is None:
        return None
    try:
        return check_records(records, source=str(cache.path(key)))
    except ValueError as exc:
        cache.log.warning("learning cache: ignoring entry: %s", exc)
        return None


def _search(evaluator, objectives, lattice, criteria, columns, options, white_noise_nats, progress):
    """Search datasets ``columns`` of ``evaluator`` by every criterion: ``({(criterion, d): record}, outcome, seconds)``.

    Nothing is evaluated when ``columns`` is empty (``outcome`` is then ``None``).
    """
    columns = list(columns)
    if not columns:
        return {}, None, 0.0
    # the white-noise model Q' = I (the ls -> 0 limit of eq 25): an MLE optimum must beat it clearly
    eye = guarded_cholesky(np.eye(evaluator.data.n), context="white-noise reference Q' = I")
    ll_white = np.atleast_1d(profiled_log_likelihood_from_factor(eye, evaluator.data.targets, evaluator.mean))
    del eye
    groups = [c for c in criteria for _ in columns]
    t0 = time.perf_counter()
    outcome = lattice_search(objectives, lattice, groups, list(columns) * len(criteria), progress=progress,
                             **options)
    wall = time.perf_counter() - t0
    found = {(res.group, res.column): _record(evaluator, objectives, res, options["flat_rtol"],
                                              ll_white[res.column], white_noise_nats)
             for res in outcome.results}
    return found, outcome, wall


def _record(ev, objectives, res, flat_rtol, ll_white, white_noise_nats) -> dict:
    """The record of one search: ``res.group`` is its criterion, ``res.column`` its dataset."""
    crit, d = res.group, res.column
    scene, r = ev.data.labels[d]
    points = objectives.points
    pv = points[res.index]
    v, sn = (float(x) for x in objectives.hyperparameters(res.index))
    spreads = res.stencil_spread
    tiny = flat_rtol * max(abs(res.value), np.finfo(float).tiny)
    flat = [bool(np.isfinite(s) and s <= tiny) for s in spreads]
    jit = [points[q].relative_jitter for q in res.stencil if q in points]
    at_lower = {ev.param: res.at_lower[0], "noise_ratio": res.at_lower[1]}
    at_upper = {ev.param: res.at_upper[0], "noise_ratio": res.at_upper[1]}
    if not np.isfinite(res.value):
        raise CholeskyError(f"{ev.kernel_name}: every point of search ({scene}, {r}, {crit}) failed to factorise")
    rec = {
        "kernel": ev.kernel_name, "n": ev.data.n, "scene": scene, "r": int(r), "criterion": crit,
        "param": ev.param, "value": v, "noise_ratio": sn,
        "objective": float(-res.value if crit == "mle" else res.value),
        "log_likelihood": float(pv.ll[d]),
        **rmse_values(pv, d),
        "polls": int(res.polls), "evaluations": float(res.evaluations), "seconds": float(res.seconds),
        "rounds": int(res.rounds), "converged": bool(res.converged), "polished": bool(res.polished),
        "at_lower": at_lower, "at_upper": at_upper,
        "stencil_spread": {ev.param: _finite_or_none(spreads[0]), "noise_ratio": _finite_or_none(spreads[1])},
        "flat": {ev.param: flat[0], "noise_ratio": flat[1]},
        "relative_jitter": float(pv.relative_jitter),
        "max_relative_jitter_near": float(max(jit + [pv.relative_jitter])),
    }
    rec["white_noise_gain"] = float(pv.ll[d] - ll_white)
    rec["white_noise"] = bool(crit == "mle" and rec["white_noise_gain"] < white_noise_nats)
    rec["flagged_value"], rec["flagged_noise_ratio"] = parameter_flags(rec)
    rec["flagged"] = rec["flagged_value"] or rec["flagged_noise_ratio"]
    return rec


def parameter_flags(rec) -> tuple[bool, bool]:
    """Whether a record's learned ``value`` and ``noise_ratio`` may enter an average.

    A parameter is flagged when it sits on a search bound or the objective is
    flat along it; both are flagged for a white-noise MLE optimum or an
    unconverged search. (A noise ratio on its lower bound with a flat plateau
    below it -- noise-free data, eq 25 rising as ``sn' -> 0`` -- leaves the
    length-scale a valid maximiser within the box.)
    """
    both = rec["white_noise"] or not rec["converged"]
    out = []
    for key in (rec["param"], "noise_ratio"):
        out.append(bool(both or rec["at_lower"][key] or rec["at_upper"][key] or rec["flat"][key]))
    return out[0], out[1]


def _is_finite_number(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool) and bool(np.isfinite(x))


def _finite_or_none(x):
    return float(x) if np.isfinite(x) else None


def check_records(records, source="results") -> list:
    """Validate learning records for the table scripts: every field present, numbers finite.

    Raises ``ValueError`` naming ``source``, the record (kernel, n, scene, r,
    criterion) and the offending field.
    """
    if not isinstance(records, list) or not records:
        raise ValueError(f"{source}: no learning records")
    for i, rec in enumerate(records):
        if not isinstance(rec, dict):
            raise ValueError(f"{source}: record {i} is not a mapping")
        missing = [f for f in RECORD_FIELDS if f not in rec or rec[f] is None]
        label = ", ".join(str(rec.get(k)) for k in ("kernel", "n", "scene", "r", "criterion"))
        where = f"{source}: record {i} ({label})"
        if missing:
            raise ValueError(f"{where} lacks field(s) {missing}")
        for f in ("value", "noise_ratio", "objective", "log_likelihood", "white_noise_gain"):
            x = rec[f]
            if isinstance(x, bool) or not isinstance(x, (int, float)) or not np.isfinite(x):
                raise ValueError(f"{where}: field {f!r} must be a finite number, got {x!r}")
        for f in ("converged", "flagged", "white_noise"):
            if not isinstance(rec[f], bool):
                raise ValueError(f"{where}: field {f!r} must be true or false, got {rec[f]!r}")
        for f in ("at_lower", "at_upper", "flat"):
            if not isinstance(rec[f], dict) or set(rec[f]) != {rec["param"], "noise_ratio"}:
                raise ValueError(f"{where}: field {f!r} must map {rec['param']!r} and 'noise_ratio' to flags")
        if rec["criterion"] not in CRITERIA:
            raise ValueError(f"{where}: unknown criterion {rec['criterion']!r}")
        crit = rec["criterion"]
        if crit in RMSE_CRITERIA and not _is_finite_number(rec.get(crit)):
            raise ValueError(f"{where}: a {crit!r} record needs a finite {crit!r}, got {rec.get(crit)!r}")
    return records
