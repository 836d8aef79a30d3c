"""Many bounded pattern searches that share every evaluation, on one nested lattice.

The learner of :mod:`gpstudy.learning` minimises one objective per (dataset,
criterion) -- dozens of them -- over the same box, and evaluating *one* point
gives the objective of *every* dataset at once (one factorisation of ``K +
sn'^2 I`` serves them all). This module is the generic part: it knows nothing
of GPs.

Lattice. The box ``[lower, upper]`` (given in whatever coordinates the caller
searches in; the learner uses ``ln`` of the hyperparameters) is cut into a
coarse grid of ``grid[k]`` points per axis, bounds included; each of ``levels``
halvings of the step nests a finer lattice inside the coarser one. Points are
integer index tuples on the finest lattice, so two searches asking for "the
same" point ask for exactly the same key and it is evaluated once.

Search (compass / pattern search on the lattice, Torczon 1997; Kolda, Lewis,
Torczon 2003). Every search starts at its best point of the coarse grid with
half the coarse step, then repeats: poll the ``2 d`` neighbours ``c +- s e_k``
that lie in the box; move to the best of them if it improves on the centre by
more than ``ftol |f(c)|``, else halve ``s``; stop when ``s`` would drop below
the finest lattice step (converged) or after ``max_rounds`` rounds (not
converged). Each round gathers the polls of *all* active searches,
de-duplicates them, evaluates the missing ones in one call of ``evaluate``
and memoises everything. Because lattices nest, searches whose optima are
close poll the same points and share their cost.

The result of a search records where it ended, its value, how many point
values it read (``polls``) and how many new evaluations it caused (shared ones
split between the searches that asked), whether it hit a bound per axis, the
spread of the objective over its final stencil (0 for a flat objective), and
the evaluation time attributed to it.
"""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass, field

import numpy as np

from .polish import polish_searches, shifted, start_from_models

__all__ = ["Lattice", "SearchResult", "SearchOutcome", "lattice_search"]


@dataclass(frozen=True)
class Lattice:
    """Nested lattice on the box ``[lower, upper]`` (one entry per axis).

    ``grid[k] >= 2`` coarse points per axis (bounds included) and ``levels >= 0``
    halvings: axis ``k`` has finest step ``(upper - lower) / ((grid - 1) 2^levels)``
    and integer indices ``0 .. (grid - 1) 2^levels``.
    """

    lower: tuple
    upper: tuple
    grid: tuple
    levels: int

    def __post_init__(self):
        lo, hi = np.asarray(self.lower, float), np.asarray(self.upper, float)
        g = np.asarray(self.grid)
        if lo.ndim != 1 or lo.shape != hi.shape or g.shape != lo.shape or lo.size == 0:
            raise ValueError(
                f"lower, upper and grid must be 1-d of equal length, got {lo.shape}, {hi.shape}, {g.shape}"
            )
        if not (np.isfinite(lo).all() and np.isfinite(hi).all()) or np.any(hi <= lo):
            raise ValueError(f"need finite lower < upper on every axis, got {self.lower} and {self.upper}")
        if np.any(g < 2) or np.any(g != np.round(g)):
            raise ValueError(f"grid must hold integers >= 2, got {self.grid}")
        if int(self.levels) != self.levels or self.levels < 0:
            raise ValueError(f"levels must be an integer >= 0, got {self.levels!r}")

    @property
    def ndim(self) -> int:
        return len(self.lower)

    @property
    def coarse_step(self) -> int:
        """Coarse grid step in finest-lattice index units (``2^levels``)."""
        return 2 ** int(self.levels)

    @property
    def size(self) -> np.ndarray:
        """Largest index per axis."""
        return (np.asarray(self.grid) - 1) * self.coarse_step

    @property
    def unit(self) -> np.ndarray:
        """Finest step per axis, in the box's coordinates."""
        return (np.asarray(self.upper, float) - np.asarray(self.lower, float)) / self.size

    def coords(self, index) -> np.ndarray:
        """Box coordinates of an index tuple (or ``(m, d)`` array of them)."""
        idx = np.asarray(index, dtype=float)
        return np.asarray(self.lower, float) + idx * self.unit

    def coarse_points(self) -> list:
        """Every point of the coarse grid, as index tuples."""
        axes = [range(0, int(s) + 1, self.coarse_step) for s in self.size]
        return [tuple(p) for p in itertools.product(*axes)]

    def inside(self, index) -> bool:
        idx = np.asarray(index)
        return bool(np.all(idx >= 0) and np.all(idx <= self.size))

    def nearest(self, coords) -> tuple:
        """Index tuple of the lattice point nearest to box coordinates ``coords`` (clipped to the box)."""
        idx = np.rint((np.asarray(coords, float) - np.asarray(self.lower, float)) / self.unit)
        return tuple(int(i) for i in np.clip(idx, 0, self.size))


@dataclass
class SearchResult:
    """Where one search ended and how it got there (see the module docstring)."""

    index: tuple
    value: float
    polls: int = 0
    evaluations: float = 0.0
    seconds: float = 0.0
    rounds: int = 0
    converged: bool = False
    stopped_flat: bool = False
    polished: bool = False
    at_lower: tuple = ()
    at_upper: tuple = ()
    stencil_spread: float = np.nan
    stencil: list = field(default_factory=list)


@dataclass
class SearchOutcome:
    """All searches' results plus the shared memo ``{(point, group): values}``."""

    results: list
    memo: dict
    rounds: int
    unique_points: int
    seconds: float


def lattice_search(evaluate, lattice: Lattice, groups, columns, *, ftol=1e-10, max_rounds=200,
                   start=None, jump=True, flat_rtol=0.0, polish=(), polish_atol=0.0, min_step=None,
                   model_start=False, progress=None) -> SearchOutcome:
    """Run ``len(groups)`` pattern searches sharing every evaluation; minimise.

    Parameters
    ----------
    evaluate : callable
        ``evaluate(requests) -> {(point, group): values}`` where ``requests`` is a
        dict ``{point: set(groups)}``; ``values`` is a 1-d float array indexed by
        ``columns`` (the objectives of every search of that group at that point).
        Must return finite values for every requested pair (use ``inf`` for a
        point that cannot be evaluated; it is never chosen unless all are).
    lattice : Lattice
    groups, columns : sequences of equal length
        Search ``s`` minimises ``values[(point, groups[s])][columns[s]]``.
    ftol : float or dict
        A move needs an improvement larger than ``ftol * |f(centre)|``; a dict
        gives one value per group.
    max_rounds : int
        Rounds after the coarse grid before stopping unconverged.
    flat_rtol : float
        If > 0, a poll whose values all lie within ``flat_rtol |f(centre)|`` of
        the centre ends the search there (``stopped_flat``): a flat objective
        would otherwise be polled down to the finest step for nothing.
    jump : bool
        Before polling, move each search to the best memoised point on its
        current lattice (free: other searches paid for it).
    min_step : dict, optional
        ``{group: step}`` (a power of 2 in finest-lattice units, default 1):
        searches of that group stop once their step would drop below it, i.e.
        they use a coarser final lattice.
    polish : collection of groups
        Searches of these groups, once converged, poll a completion stencil
        (both corners on the diagonal through the separable vertex) -- a better point there means
        the compass stopped across a tilted valley, and the search resumes from
        it -- then end with off-lattice steps to the minima of two local models
        (:func:`gpstudy.polish.polish_searches`; ``polished`` when one improved). Their result
        ``index`` is then a tuple of floats, while the bound flags and the
        stencil refer to the last lattice centre.
    model_start : bool
        After the coarse grid, move each search to the lattice point (step
        ``H / 4`` of the coarse step ``H``) nearest to the minimum of its
        coarse-grid model (:func:`gpstudy.polish.start_from_models`) and start polling at ``H / 4``:
        one level fewer (N = 2000, MLE: 7-20 % fewer factorisations for ks, kp0,
        kp1; kgd, whose coarse models are poorer, 7 % more).
    polish_atol : float
        The second (quadratic) polish candidate is evaluated only where the
        first (axis-polynomial) one came out more than this above its model's
        prediction (objective units).
    progress : callable, optional
        ``progress(round, active_searches, new_points)`` after each round.
    start : sequence of index tuples, optional
        Start points (default: each search's best coarse-grid point, found by
        evaluating the coarse grid for every group first).
    """
    groups, columns = list(groups), [int(c) for c in columns]
    if len(groups) != len(columns) or not groups:
        raise ValueError(f"groups and columns must be non-empty and of equal length, got {len(groups)}, {len(columns)}")
    tol = dict(ftol) if isinstance(ftol, dict) else {g: ftol for g in set(groups)}
    if set(groups) - set(tol) or not all(t >= 0 for t in tol.values()):
        raise ValueError(f"ftol must be >= 0 (one value, or one per group of {sorted(set(groups))}), got {ftol!r}")
    ftols = [float(tol[g]) for g in groups]
    ms = dict(min_step or {})
    if any(int(v) != v or v < 1 or (int(v) & (int(v) - 1)) for v in ms.values()):
        raise ValueError(f"min_step values must be powers of 2 >= 1, got {min_step!r}")
    min_steps = [int(ms.get(g, 1)) for g in groups]
    S = len(groups)
    memo: dict = {}
    results = [SearchResult(index=(), value=np.inf) for _ in range(S)]
    t_start = time.perf_counter()

    def run(requests: dict, askers: dict):
        """Evaluate what is not memoised; split the time and count among the askers."""
        todo = {p: {g for g in gs if (p, g) not in memo} for p, gs in requests.items()}
        todo = {p: gs for p, gs in todo.items() if gs}
        if not todo:
            return
        t0 = time.perf_counter()
        out = evaluate(todo)
        dt = time.perf_counter() - t0
        for p, gs in todo.items():
            missing = [g for g in gs if (p, g) not in out]
            if missing:
                raise ValueError(f"evaluate() returned no value for point {p}, group {missing[0]!r}")
        for (p, g), vals in out.items():  # extra groups evaluated on the way are memoised too
            vals = np.asarray(vals, dtype=np.float64)
            if vals.ndim != 1 or np.isnan(vals).any():
                raise ValueError(f"evaluate() returned NaN or a non-vector at point {p}, group {g!r}")
            memo.setdefault((p, g), vals)
        share = dt / len(todo)
        for p in todo:
            who = askers.get(p, ())
            for s in who:
                results[s].evaluations += 1.0 / len(who)
                results[s].seconds += share / len(who)

    def f(s, p):
        return float(memo[(p, groups[s])][columns[s]])

    # ---- start points
    if start is None:
        coarse = lattice.coarse_points()
        gset = set(groups)
        run({p: set(gset) for p in coarse}, {p: range(S) for p in coarse})
        centres = []
        for s in range(S):
            vals = [f(s, p) for p in coarse]
            results[s].polls += len(coarse)
            centres.append(coarse[int(np.argmin(vals))])
        step0 = lattice.coarse_step // 2
        if model_start and lattice.coarse_step >= 4:
            step0 = start_from_models(run, f, lattice, groups, centres, results, ftols, min_steps)
    else:
        centres = [tuple(int(i) for i in p) for p in start]
        if len(centres) != S or not all(lattice.inside(p) and len(p) == lattice.ndim for p in centres):
            raise ValueError("start must give one in-box lattice index tuple per search")
        run({p: {groups[s] for s in range(S) if centres[s] == p} for p in set(centres)},
            {p: [s for s in range(S) if centres[s] == p] for p in set(centres)})
        step0 = lattice.coarse_step // 2
    steps = [step0[s] if isinstance(step0, list) else step0 for s in range(S)]
    active = [steps[s] >= min_steps[s] for s in range(S)]
    final_step = [max(1, st) for st in steps]
    for s in range(S):
        results[s].converged = not active[s]

    def neighbours(p, step):
        return [q for k in range(lattice.ndim) for q in (shifted(p, k, -step), shifted(p, k, step))
                if lattice.inside(q)]

    def completion(p, step, s):
        """The polish stencil beyond the compass poll: both corners on the diagonal through the
        separable vertex (points two steps out along the axes are used when known: usually the
        previous level's poll)."""
        out = []
        slope = np.zeros(lattice.ndim)
        for k in range(lattice.ndim):
            lo, hi = shifted(p, k, -step), shifted(p, k, step)
            if lattice.inside(lo) and lattice.inside(hi):
                slope[k] = f(s, hi) - f(s, lo)
        if lattice.ndim == 2:
            sign = np.where(slope > 0, -1, 1)
            for q in (tuple(int(c + si * step) for c, si in zip(p, sign)),
                      tuple(int(c - si * step) for c, si in zip(p, sign))):
                if lattice.inside(q):
                    out.append(q)
        return out

    rounds = 0
    last_stencil = [[] for _ in range(S)]
    completing = [False] * S  # polish searches poll their completion stencil once before stopping
    while any(active) and rounds < max_rounds:
        rounds += 1
        requests, askers, polls = {}, {}, {}
        for s in range(S):
            if not active[s]:
                continue
            if jump and not completing[s]:
                centres[s] = _best_on_lattice(memo, groups[s], columns[s], centres[s], steps[s], ftols[s])
            polls[s] = completion(centres[s], final_step[s], s) if completing[s] else neighbours(centres[s], steps[s])
            for q in polls[s]:
                requests.setdefault(q, set()).add(groups[s])
                if (q, groups[s]) not in memo:
                    askers.setdefault(q, []).append(s)
        n_new = sum(1 for q, gs in requests.items() if any((q, g) not in memo for g in gs))
        run(requests, askers)
        if progress is not None:
            progress(rounds, len(polls), n_new)
        for s, poll in polls.items():
            results[s].polls += len(poll)
            results[s].rounds += 1
            fc = f(s, centres[s])
            if poll:
                vals = np.array([f(s, q) for q in poll])
                best = int(np.argmin(vals))
            if poll and vals[best] < fc - ftols[s] * abs(fc):
                # a better point: move there (a completion stencil found the compass stopped across a
                # tilted valley: resume polling at the final step)
                centres[s] = poll[best]
                if completing[s]:
                    completing[s], steps[s] = False, final_step[s]
                    results[s].converged = False
                continue
            if completing[s]:
                active[s], completing[s] = False, False
                continue
            last_stencil[s] = poll
            final_step[s] = steps[s]
            steps[s] //= 2
            flat = bool(poll) and flat_rtol > 0 and np.max(np.abs(vals - fc)) <= flat_rtol * abs(fc)
            if steps[s] < min_steps[s] or flat:
                results[s].converged = True
                results[s].stopped_flat = flat
                completing[s] = groups[s] in polish and not flat
                active[s] = completing[s]

    size = lattice.size
    lattice_centres = list(centres)
    if polish:
        polish_searches(run, f, lattice, groups, polish, centres, results, ftols, final_step, polish_atol)
    for s in range(S):
        r, c = results[s], centres[s]
        r.index, r.value = c, f(s, c)
        r.at_lower = tuple(bool(i == 0) for i in lattice_centres[s])
        r.at_upper = tuple(bool(i == m) for i, m in zip(lattice_centres[s], size))
        r.stencil = [lattice_centres[s]] + list(last_stencil[s])
        if last_stencil[s]:
            r.stencil_spread = float(max(abs(f(s, q) - r.value) for q in last_stencil[s]))
    return SearchOutcome(results=results, memo=memo, rounds=rounds,
                         unique_points=len({p for p, _ in memo}), seconds=time.perf_counter() - t_start)


def _best_on_lattice(memo, group, column, centre, step, ftol):
    """The best memoised point of ``group`` on the lattice of ``step`` through ``centre``.

    The "search step" of a generalised pattern search: points other searches
    had evaluated cost nothing, and any lattice point may be tried.
    """
    c = np.asarray(centre)
    best, fbest = centre, float(memo[(centre, group)][column])
    for (p, g), vals in memo.items():
        if g != group:
            continue
        x = float(vals[column])
        if x < fbest - ftol * abs(fbest) and all((pi - ci) % step == 0 for pi, ci in zip(p, c)):
            best, fbest = p, x
    return best
