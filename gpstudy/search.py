"""Many bounded pattern searches that share every evaluation, on one nested lattice.

Many searches minimise different objectives over the same box, and one
evaluation at a point gives the objectives of every search of a *group* at
once: the caller's ``evaluate`` returns one vector per ``(point, group)``,
one entry per search of the group. Running the searches together lets each
point be evaluated once however many searches ask for it.

Lattice. The box ``[lower, upper]`` (in whatever coordinates the caller
searches in) is cut into a coarse grid of ``grid[k]`` points per axis, bounds
included; each of ``levels`` halvings of the step nests a finer lattice inside
the coarser one. Points are integer index tuples on the finest lattice, so two
searches asking for "the same" point ask for exactly the same key and it is
evaluated once.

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

Pieces. :class:`Search` is one search's state (centre, step, phase) and its
counters; :class:`Memo` holds every evaluated ``(point, group)``, evaluates
only what is missing and attributes each new evaluation, and its time, to the
searches that asked for it; :func:`lattice_search` is the driver. The local
models of a search's stencil (the model start and the polish) are in
:mod:`gpstudy.polish`.

The result of a search (:class:`SearchResult`) records where it ended, its
value, how many point values it read (``polls``) and how many new evaluations
it caused (shared ones split between the searches that asked), whether it hit
a bound per axis, the spread of the objective over its final stencil per axis
(0 for a flat objective), and the evaluation time attributed to it.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Collection, Hashable, Mapping
from dataclasses import dataclass, field

import numpy as np

from .polish import polish_searches, shifted, start_from_models

__all__ = ["Lattice", "Memo", "Search", "SearchOptions", "SearchOutcome", "SearchResult", "lattice_search"]

#: phases of a :class:`Search`
COMPASS, COMPLETION, DONE = "compass", "completion", "done"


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

    def points(self, step) -> list:
        """Every point of the lattice of ``step`` (finest-lattice units), as index tuples, first axis slowest."""
        axes = [range(0, int(s) + 1, int(step)) for s in self.size]
        return [tuple(p) for p in itertools.product(*axes)]

    def coarse_points(self) -> list:
        """Every point of the coarse grid, as index tuples."""
        return self.points(self.coarse_step)

    def inside(self, index) -> bool:
        idx = np.asarray(index)
        return bool(np.all(idx >= 0) and np.all(idx <= self.size))

    def neighbours(self, index, step) -> list:
        """The compass stencil ``index +- step e_k`` that lies in the box, axis by axis."""
        return [q for k in range(self.ndim) for q in (shifted(index, k, -step), shifted(index, k, step))
                if self.inside(q)]

    def nearest(self, coords) -> tuple:
        """Index tuple of the lattice point nearest to box coordinates ``coords`` (clipped to the box)."""
        idx = np.rint((np.asarray(coords, float) - np.asarray(self.lower, float)) / self.unit)
        return tuple(int(i) for i in np.clip(idx, 0, self.size))


@dataclass(frozen=True)
class SearchOptions:
    """How the searches run; every field is also a keyword of :func:`lattice_search`.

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
    model_start : bool
        After the coarse grid, move each search to the lattice point (step
        ``H / 4`` of the coarse step ``H``) nearest to the minimum of its
        coarse-grid model (:func:`gpstudy.polish.start_from_models`) and start
        polling at ``H / 4``: one level fewer.
    polish : collection of groups
        Searches of these groups, once converged, poll a completion stencil
        (both corners on the diagonal through the separable vertex) -- a better
        point there means the compass stopped across a tilted valley, and the
        search resumes from it -- then end with off-lattice steps to the minima
        of two local models (:func:`gpstudy.polish.polish_searches`;
        ``polished`` when one improved). Their result ``index`` is then a tuple
        of floats, while the bound flags and the stencil refer to the last
        lattice centre.
    polish_atol : float
        The second (quadratic) polish candidate is evaluated only where the
        first (axis-polynomial) one came out more than this above its model's
        prediction (objective units).
    dense_start : dict, optional
        ``{group: step}`` (a power of 2 in finest-lattice units, at least the
        group's ``min_step`` and below the coarse step): after the coarse grid,
        searches of that group evaluate every lattice point of that step
        (one row of the first axis per call, so the caller can share a
        factorisation along it), start at their best one and poll from half
        that step, instead of the model start. At ``step == min_step`` the
        search is exhaustive on its final lattice: it ends at that lattice's
        best point without a poll. Costs ``((grid - 1) H / step + 1)^2`` points.
    circles : mapping, optional
        ``{column: label}``: a search reads only the values at points asked
        for by searches (of any group) whose column has its label -- the
        coarse grid, polls, model starts and polish points of its circle --
        never those other circles paid for. The jump and the local models of
        the model start and the polish then see the same points whichever
        other circles run beside it, so a circle's results depend on its own
        columns alone (what a result cache per circle needs,
        :mod:`gpstudy.learning_cache`); evaluations are still shared. Default:
        one circle.
    """

    ftol: float | Mapping = 1e-10
    max_rounds: int = 200
    flat_rtol: float = 0.0
    jump: bool = True
    min_step: Mapping | None = None
    model_start: bool = False
    polish: Collection = ()
    polish_atol: float = 0.0
    circles: Mapping | None = None
    dense_start: Mapping | None = None

    def __post_init__(self):
        for name in ("min_step", "dense_start"):
            steps = dict(getattr(self, name) or {})
            if any(int(v) != v or v < 1 or (int(v) & (int(v) - 1)) for v in steps.values()):
                raise ValueError(f"{name} values must be powers of 2 >= 1, got {getattr(self, name)!r}")
        low = {g: s for g, s in (self.dense_start or {}).items() if s < (self.min_step or {}).get(g, 1)}
        if low:
            raise ValueError(f"dense_start steps must not be below their group's min_step, got {low!r}")

    def searches(self, groups, columns) -> list:
        """One :class:`Search` per ``(groups[s], columns[s])``, with its group's settings."""
        groups, columns = list(groups), [int(c) for c in columns]
        if len(groups) != len(columns) or not groups:
            raise ValueError(
                f"groups and columns must be non-empty and of equal length, got {len(groups)}, {len(columns)}"
            )
        tol = dict(self.ftol) if isinstance(self.ftol, Mapping) else {g: self.ftol for g in set(groups)}
        if set(groups) - set(tol) or not all(t >= 0 for t in tol.values()):
            raise ValueError(
                f"ftol must be >= 0 (one value, or one per group of {sorted(set(groups))}), got {self.ftol!r}"
            )
        steps = dict(self.min_step or {})
        circle = dict(self.circles) if self.circles is not None else {}
        if self.circles is not None and set(columns) - set(circle):
            raise ValueError(f"circles must label every column, got {self.circles!r} for columns {columns}")
        return [Search(g, c, ftol=float(tol[g]), min_step=int(steps.get(g, 1)), polish=g in self.polish,
                       flat_rtol=self.flat_rtol, circle=circle.get(c)) for g, c in zip(groups, columns)]


@dataclass(eq=False)
class Search:
    """One pattern search: what it minimises, where it stands, and what it has cost.

    The search minimises entry ``column`` of its ``group``'s values. Its
    ``phase`` is ``"compass"`` (polling ``centre +- step e_k``),
    ``"completion"`` (converged; polls the completion stencil once before
    the polish) or ``"done"``. ``final_step`` is the step of the last compass
    poll that found no better point (the final lattice step once converged),
    ``last_stencil`` that poll's points and ``circle`` the label of the
    searches whose points it sees (:class:`SearchOptions`). ``polished_point`` is the off-lattice
    point the polish moved to, if any; ``centre`` stays the last lattice
    centre. Compared by identity, so that a search can key a dict.
    """

    group: Hashable
    column: int
    ftol: float
    min_step: int = 1
    polish: bool = False
    flat_rtol: float = 0.0
    centre: tuple = ()
    step: int = 0
    final_step: int = 1
    phase: str = COMPASS
    last_stencil: list = field(default_factory=list)
    circle: Hashable = None
    polished_point: tuple | None = None
    polls: int = 0
    evaluations: float = 0.0
    seconds: float = 0.0
    rounds: int = 0
    converged: bool = False
    stopped_flat: bool = False

    @property
    def active(self) -> bool:
        return self.phase != DONE

    @property
    def polished(self) -> bool:
        return self.polished_point is not None

    @property
    def point(self) -> tuple:
        """Where the search stands: the polish point if there is one, else the lattice centre."""
        return self.centre if self.polished_point is None else self.polished_point

    def begin(self, step: int):
        """Start polling around ``centre`` at ``step``; a step below ``min_step`` means done (converged)."""
        self.step, self.final_step = step, max(1, step)
        self.phase = COMPASS if step >= self.min_step else DONE
        self.converged = self.phase == DONE

    def poll_points(self, lattice: Lattice, memo: Memo) -> list:
        """This round's poll: the compass stencil, or the completion stencil in that phase."""
        if self.phase == COMPLETION:
            return self._completion_stencil(lattice, memo)
        return lattice.neighbours(self.centre, self.step)

    def take_poll(self, poll: list, memo: Memo):
        """Move to the best point of ``poll`` if it improves enough; else halve the step or finish."""
        self.polls += len(poll)
        self.rounds += 1
        fc = memo.value(self, self.centre)
        vals = np.array([memo.value(self, q) for q in poll])
        if poll:
            best = int(np.argmin(vals))
            if vals[best] < fc - self.ftol * abs(fc):
                self._move(poll[best])
                return
        if self.phase == COMPLETION:
            self.phase = DONE
            return
        self._halve(poll, vals, fc)

    def _move(self, point):
        """A better point: move there. Found by the completion stencil, it means the compass stopped
        across a tilted valley: resume compass polling at the final step."""
        self.centre = point
        if self.phase == COMPLETION:
            self.phase, self.step, self.converged = COMPASS, self.final_step, False

    def _halve(self, poll, vals, fc):
        """No better point: halve the step; converged below ``min_step`` or on a flat poll."""
        self.last_stencil = poll
        self.final_step = self.step
        self.step //= 2
        flat = bool(poll) and self.flat_rtol > 0 and bool(np.max(np.abs(vals - fc)) <= self.flat_rtol * abs(fc))
        if self.step < self.min_step or flat:
            self.converged, self.stopped_flat = True, flat
            self.phase = COMPLETION if self.polish and not flat else DONE

    def _completion_stencil(self, lattice, memo) -> list:
        """Both corners on the diagonal through the separable vertex (2-D only; nothing otherwise).

        The separable vertex lies, per axis, on the downhill side of the
        centre's compass poll at ``final_step``; the corners ``c + h (s_1,
        s_2)`` towards it and away from it are the ones a tilted valley can
        make better than every axis neighbour.
        """
        if lattice.ndim != 2:
            return []
        p, h = self.centre, self.final_step
        slope = np.zeros(lattice.ndim)
        for k in range(lattice.ndim):
            lo, hi = shifted(p, k, -h), shifted(p, k, h)
            if lattice.inside(lo) and lattice.inside(hi):
                slope[k] = memo.value(self, hi) - memo.value(self, lo)
        sign = np.where(slope > 0, -1, 1)
        corners = (tuple(int(c + si * h) for c, si in zip(p, sign)), tuple(int(c - si * h) for c, si in zip(p, sign)))
        return [q for q in corners if lattice.inside(q)]

    def result(self, lattice: Lattice, memo: Memo) -> SearchResult:
        """The :class:`SearchResult` of this search as it stands."""
        c, value = self.centre, memo.value(self, self.point)
        spread = tuple(max((abs(memo.value(self, q) - value) for q in self.last_stencil if q[k] != c[k]),
                           default=np.nan) for k in range(lattice.ndim))
        return SearchResult(
            group=self.group, column=self.column, index=self.point, value=value, polls=self.polls,
            evaluations=self.evaluations, seconds=self.seconds, rounds=self.rounds, converged=self.converged,
            stopped_flat=self.stopped_flat, polished=self.polished,
            at_lower=tuple(bool(i == 0) for i in c), at_upper=tuple(bool(i == m) for i, m in zip(c, lattice.size)),
            stencil=[c] + list(self.last_stencil), stencil_spread=spread)


@dataclass(frozen=True)
class SearchResult:
    """Where one search ended and how it got there (see the module docstring).

    ``index`` is the end point (float coordinates after a polish move) and
    ``value`` the objective there. ``at_lower``/``at_upper`` (per axis) and
    ``stencil`` (the last lattice centre, then its final compass poll) refer
    to the last lattice centre. ``stencil_spread[k]`` is the largest
    ``|f(q) - value|`` over the stencil points off the centre along axis ``k``
    (NaN if there are none).
    """

    group: Hashable
    column: int
    index: tuple
    value: float
    polls: int
    evaluations: float
    seconds: float
    rounds: int
    converged: bool
    stopped_flat: bool
    polished: bool
    at_lower: tuple
    at_upper: tuple
    stencil: list
    stencil_spread: tuple


class Memo(Mapping):
    """Every evaluated ``(point, group)`` and its values: a read-only mapping that evaluates what is missing.

    ``evaluate(requests) -> {(point, group): values}`` is the caller's
    function (see :func:`lattice_search`). :meth:`evaluate` passes it only
    the pairs not memoised yet, and splits each new point's evaluation and its
    share of the call's time equally between the searches that asked for it.
    ``isolated``: :meth:`known` and :meth:`best_on_lattice` show a search only
    the points its circle asked for (``Search.circle``; see :class:`SearchOptions`).
    """

    def __init__(self, evaluate, isolated=False):
        self._evaluate = evaluate
        self._values: dict = {}
        self.isolated = bool(isolated)
        self._seen: dict = {}

    def __getitem__(self, key):
        return self._values[key]

    def __iter__(self):
        return iter(self._values)

    def __len__(self):
        return len(self._values)

    @property
    def unique_points(self) -> int:
        """Distinct points evaluated (for any group)."""
        return len({p for p, _ in self._values})

    def value(self, search: Search, point) -> float:
        """``search``'s objective at ``point`` (``KeyError`` if not evaluated)."""
        return float(self._values[(point, search.group)][search.column])

    def visible(self, search: Search, point) -> bool:
        """Whether ``search`` may read ``point``: always, unless isolated and its circle never asked for it."""
        return not self.isolated or point in self._seen.get(search.circle, ())

    def known(self, search: Search, point) -> float:
        """``search``'s objective at ``point``, NaN if not evaluated (or not visible to it)."""
        if not self.visible(search, point):
            return np.nan
        try:
            return self.value(search, point)
        except KeyError:
            return np.nan

    def evaluate(self, asks: Mapping) -> int:
        """Evaluate, in one call, the points of ``asks`` ``{search: [points]}`` not memoised for their group.

        Returns the number of points evaluated. A point's evaluation is split
        between the searches whose value there was missing.
        """
        requests = {}
        for s, points in asks.items():
            self._seen.setdefault(s.circle, set()).update(points)
            for p in points:
                requests.setdefault(p, []).append(s)
        todo, askers = {}, {}
        for p, who in requests.items():
            missing = [s for s in who if (p, s.group) not in self._values]
            if missing:
                todo[p], askers[p] = {s.group for s in missing}, missing
        if not todo:
            return 0
        t0 = time.perf_counter()
        out = self._evaluate(todo)
        share = (time.perf_counter() - t0) / len(todo)
        self._store(todo, out)
        for who in askers.values():
            for s in who:
                s.evaluations += 1.0 / len(who)
                s.seconds += share / len(who)
        return len(todo)

    def _store(self, todo, out):
        """Check ``evaluate``'s answer and memoise it (extra groups evaluated on the way too)."""
        for p, gs in todo.items():
            missing = [g for g in gs if (p, g) not in out]
            if missing:
                raise ValueError(f"evaluate() returned no value for point {p}, group {missing[0]!r}")
        for (p, g), vals in out.items():
            vals = np.asarray(vals, dtype=np.float64)
            if vals.ndim != 1 or np.isnan(vals).any():
                raise ValueError(f"evaluate() returned NaN or a non-vector at point {p}, group {g!r}")
            self._values.setdefault((p, g), vals)

    def best_on_lattice(self, search: Search) -> tuple:
        """The best memoised point of ``search`` on the lattice of its step through its centre.

        The "search step" of a generalised pattern search: points other
        searches had evaluated cost nothing, and any lattice point may be
        tried. A point must beat the best so far by ``ftol`` relative; the
        first of equal points wins.
        """
        c, step, col = search.centre, search.step, search.column
        best, fbest = c, self.value(search, c)
        for (p, g), vals in self._values.items():
            if g != search.group or not self.visible(search, p):
                continue
            x = float(vals[col])
            if x < fbest - search.ftol * abs(fbest) and all((pi - ci) % step == 0 for pi, ci in zip(p, c)):
                best, fbest = p, x
        return best


@dataclass
class SearchOutcome:
    """All searches' results plus the shared memo."""

    results: list
    memo: Memo
    rounds: int
    unique_points: int
    seconds: float


def lattice_search(evaluate, lattice: Lattice, groups, columns, *, progress=None, **options) -> SearchOutcome:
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
    progress : callable, optional
        ``progress(round, active_searches, new_points)`` after each round.
    **options
        The fields of :class:`SearchOptions` (``ftol``, ``max_rounds``,
        ``flat_rtol``, ``jump``, ``min_step``, ``model_start``, ``polish``,
        ``polish_atol``, ``circles``).
    """
    opts = SearchOptions(**options)
    searches = opts.searches(groups, columns)
    memo = Memo(evaluate, isolated=opts.circles is not None)
    t_start = time.perf_counter()
    _start_on_coarse_grid(memo, lattice, searches, opts.model_start, opts.dense_start or {})
    rounds = 0
    while rounds < opts.max_rounds and any(s.active for s in searches):
        rounds += 1
        polls = {}
        for s in [s for s in searches if s.active]:
            if opts.jump and s.phase == COMPASS:
                s.centre = memo.best_on_lattice(s)
            polls[s] = s.poll_points(lattice, memo)
        new_points = memo.evaluate(polls)
        if progress is not None:
            progress(rounds, len(polls), new_points)
        for s, poll in polls.items():
            s.take_poll(poll, memo)
    polish_searches(memo, lattice, searches, opts.polish_atol)
    return SearchOutcome(results=[s.result(lattice, memo) for s in searches], memo=memo, rounds=rounds,
                         unique_points=memo.unique_points, seconds=time.perf_counter() - t_start)


def _start_on_coarse_grid(memo, lattice, searches, model_start, dense_start):
    """Evaluate the coarse grid for every search; start each at its best coarse point with half the
    coarse step, or (``model_start``) from its coarse model's minimum one level finer; the searches
    of a ``dense_start`` group from their best point of that step's lattice instead."""
    coarse = lattice.coarse_points()
    memo.evaluate({s: coarse for s in searches})
    for s in searches:
        s.polls += len(coarse)
        s.centre = _best(memo, s, coarse)
    dense = [s for s in searches if s.group in dense_start]
    _start_on_dense_lattice(memo, lattice, dense, dense_start)
    rest = [s for s in searches if s.group not in dense_start]
    if model_start and lattice.coarse_step >= 4:
        start_from_models(memo, lattice, rest)
    else:
        for s in rest:
            s.begin(lattice.coarse_step // 2)


def _best(memo, search, points):
    """The first of ``points`` where ``search``'s objective is smallest."""
    return points[int(np.argmin([memo.value(search, p) for p in points]))]


def _start_on_dense_lattice(memo, lattice, searches, steps):
    """Start each of ``searches`` at its best point of the lattice of its group's step (``steps``), polling
    from half that step; the lattice is evaluated row by row (one value of the first axis per call)."""
    for step in sorted({steps[s.group] for s in searches}):
        if step >= lattice.coarse_step:
            raise ValueError(f"dense_start step {step} must be below the coarse step {lattice.coarse_step}")
        group = [s for s in searches if steps[s.group] == step]
        points = lattice.points(step)
        for _, row in itertools.groupby(points, key=lambda p: p[0]):
            row = list(row)
            memo.evaluate({s: row for s in group})
        for s in group:
            s.polls += len(points)
            s.centre = _best(memo, s, points)
            s.begin(step // 2)
