"""MLE optima between the points of the learning scan: a bracketed search along ``ln v`` per maximum.

The scan (:func:`gpstudy.learning.scan`) gives eq 25 of every dataset on a
lattice of ``(ln v, ln sn')`` (``v`` = ``ls`` or ``sg``). Between two of its
values of ``v`` a maximum can rise above the lattice's best by up to about
``C h^2 / 8`` (``C`` the curvature of eq 25's profile along ``ln v``, ``h`` the
lattice step): about 2 nats for kp0 at N = 1000, whose maxima along the
support are narrower than a step. So each dataset's maxima are refined, each
on its own dataset's values only:

* Maxima: every lattice point that no point of its 3 x 3 neighbourhood
  exceeds, within :data:`MARGIN_NATS` of the dataset's best (at most
  :data:`MAX_MAXIMA`, the best first). A maximum's search follows its branch
  of the surface: its profile ``P(v) = max over sn' of eq 25`` at each
  neighbouring scan row is the vertex of the parabola in ``ln sn'`` through
  that row's best point within two noise-ratio steps of the maximum's and
  its neighbours (the scan's noise ratios are finer than its ``v``: a row of
  noise ratios costs band Choleskys only).
* Search along ``ln v`` (Brent 1973): a step to the vertex of the parabola
  through the best point and its nearest evaluated neighbours on either
  side, or a golden-section step into the wider side where that vertex falls
  outside them or next to a point already evaluated. A step evaluates eq 25 at
  three noise ratios around ``sn'*`` interpolated between its neighbours (one
  ``K(v)``, three guarded Choleskys; at a bound of the noise ratio, two: the
  bound and a point inside); the vertex of their parabola (or their best) is
  the step's ``P`` and ``sn'*``; where the best of the three is an end one
  inside the box, the maximum along ``ln sn'`` lies beyond it (eq 25 can be
  narrower there than a scan step: about 0.1 in ``ln sn'`` for kp1 at
  N = 4000), and the step takes up to two more probes half a step further.
  The search opens with one probe at the midpoint of either cell beside the
  maximum (a lower bound of the profile there); a lower bound that becomes
  the best point or an end of the bracket is re-probed with three noise
  ratios, so that the search never stops on a bracket it has not measured.
  It stops once its bracket is at most
  :data:`_NARROW` lattice steps wide and its parabola predicts less than
  ``refine_nats`` after a step that gained no more than twice its prediction,
  or after ``refine_steps`` steps.
* Then parabolic steps in ``ln sn'`` at the ``v`` of the highest profile
  (:func:`_noise_search`).

The optimum is the best point evaluated, scan included: never below the
scan's best lattice point. Its near-optimal set (:func:`near_optimal_set`)
holds the points whose eq 25 lies within :data:`NEAR_OPTIMAL_NATS` of it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.ndimage import maximum_filter

__all__ = ["MARGIN_NATS", "MAX_MAXIMA", "NEAR_OPTIMAL_NATS", "near_optimal_set", "refine_mle"]

#: a local maximum of a dataset's scan profile this close to its best is searched too: a maximum narrower
#: than a lattice step can hide about C h^2 / 8 above its lattice points (about 2 nats for kp0 at N = 1000)
MARGIN_NATS = 8.0

#: a lower maximum is searched past its opening steps only if its profile there comes this close to the
#: dataset's best so far: a maximum narrower than half a lattice step rises about a quarter as far above
#: its points as one narrower than a step
PRUNE_NATS = 2.0

#: profile maxima of one dataset searched at most (the best first)
MAX_MAXIMA = 3

#: the MLE near-optimal set: the points whose eq 25 lies within this of the optimum's. Half a nat (a
#: likelihood ratio of e^0.5 = 1.65) is the one-standard-error depth of a profile likelihood: the data do not
#: tell these points apart, so an optimiser (a denser lattice, another search) may report any of them
NEAR_OPTIMAL_NATS = 0.5

#: the quadratic model of eq 25 around the optimum rests on the evaluated points this close to it (the
#: window doubles, up to :data:`_FIT_NATS_MAX`, until six points span three values of each parameter)
_FIT_NATS, _FIT_NATS_MAX = 1.0, 8.0

#: golden-section fraction of a bracket side
_GOLDEN = 0.381966

#: a search stops on a small predicted gain only once its bracket is this narrow (in lattice steps of ln v):
#: across a wider bracket a parabola misses a skewed maximum by more than its prediction
_NARROW = 1.0

#: probes half a noise-ratio step beyond a step's best end probe, at most, before the step counts
_EXTENSIONS = 2

#: a step closer than this (in lattice steps of ln v) to an evaluated point is not taken
_MIN_SEPARATION = 1e-3


def _parabola_vertex(x, f):
    """``(vertex, value)`` of the parabola through three points, or ``None`` if it is not concave."""
    (x0, x1, x2), (f0, f1, f2) = x, f
    d = (x1 - x0) * (f1 - f2) - (x1 - x2) * (f1 - f0)
    num = (x1 - x0) ** 2 * (f1 - f2) - (x1 - x2) ** 2 * (f1 - f0)
    curv = (f0 - f1) / (x0 - x1) - (f1 - f2) / (x1 - x2)
    if d == 0 or not curv / (x0 - x2) < 0 or not np.isfinite(num / d):
        return None
    xv = x1 - 0.5 * num / d
    return xv, _through(x, f, xv)


def _through(x, f, t):
    """The value at ``t`` of the parabola through three points (Lagrange form)."""
    (x0, x1, x2), (f0, f1, f2) = x, f
    return (f0 * (t - x1) * (t - x2) / ((x0 - x1) * (x0 - x2)) + f1 * (t - x0) * (t - x2) / ((x1 - x0) * (x1 - x2))
            + f2 * (t - x0) * (t - x1) / ((x2 - x0) * (x2 - x1)))


@dataclass(eq=False)
class _Search:
    """One profile maximum of one dataset, searched along ``ln v`` between two scan rows.

    ``points``: ``(ln v, profile P, its ln sn'*)`` of the scan rows and of each
    step; ``evaluated``: ``{ln v: {ln sn': eq 25}}`` of the steps' points.
    """

    column: int
    points: list
    cell: float
    centre: float  # ln v of the maximum's scan row: the best among equal points
    evaluated: dict = field(default_factory=dict)
    opening: list = field(default_factory=list)  # the first steps: the midpoints of the maximum's two cells
    lower_bounds: set = field(default_factory=set)  # ln v of the one-probe points: their profile is a lower bound
    steps: int = 0
    pending: tuple | None = None  # a step's extension: ``(ln v, (ln sn',))`` beyond its best end probe
    extensions: int = 0  # of the current step
    done: bool = False
    trusted: bool = True  # the last step gained no more than twice its prediction
    last_prediction: float = field(default=np.inf)

    @property
    def best(self):
        return max(self.points, key=lambda p: (p[1], -abs(p[0] - self.centre)))

    def _neighbours(self):
        """``(left, best, right)``: the best point and its nearest points on either side (``None`` where there is
        none)."""
        b = self.best
        left = max((p for p in self.points if p[0] < b[0]), key=lambda p: p[0], default=None)
        right = min((p for p in self.points if p[0] > b[0]), key=lambda p: p[0], default=None)
        return left, b, right

    def propose(self, tol, max_steps, y_box, h):
        """The next ``(ln v, three ln sn')``, or ``None`` (and ``done``)."""
        if self.pending is not None:  # the step's best probe was an end one: one more beyond it
            return self.pending
        if self.steps < len(self.opening):  # one noise ratio: a lower bound of the profile there
            return self._step(self.opening[self.steps], y_box, h, probes=1)
        left, b, right = self._neighbours()
        if self.steps >= max_steps or left is None or right is None:
            self.done = True  # a maximum on the search bound stays there (the profile falls away from it)
            return None
        for p in (b, left, right):  # the best and the bracket's ends are profiles, no one-probe lower bounds
            if p[0] in self.lower_bounds:
                return self._step(p[0], y_box, h)
        vertex = _parabola_vertex((left[0], b[0], right[0]), (left[1], b[1], right[1]))
        gain = vertex[1] - b[1] if vertex is not None else np.inf
        if gain < tol and self.trusted and right[0] - left[0] <= _NARROW * self.cell:
            self.done = True
            return None
        if vertex is None or not (left[0] < vertex[0] < right[0]) or min(
                abs(vertex[0] - p[0]) for p in self.points) < _MIN_SEPARATION * self.cell:
            wide = right if right[0] - b[0] >= b[0] - left[0] else left
            x, self.last_prediction = b[0] + _GOLDEN * (wide[0] - b[0]), np.inf
        else:
            x, self.last_prediction = vertex[0], gain
        return self._step(x, y_box, h)

    def _step(self, x, y_box, h, probes=3):
        """``(x, ln sn')``: an opening's probe, ``sn'*`` interpolated between the points on either side of
        ``x`` (or those points' own ``sn'*`` where they differ by more than half a noise-ratio step), or a
        step's three: that and half a step either side of it (within half a step of a bound, the bound and
        half a step inside it), each replaced by a probe already evaluated within a quarter step of it
        (:meth:`_reusing`)."""
        left = max((p for p in self.points if p[0] < x), key=lambda p: p[0])
        right = min((p for p in self.points if p[0] > x), key=lambda p: p[0])  # (a re-probe: around itself)
        w = (x - left[0]) / (right[0] - left[0])
        y = (1 - w) * left[2] + w * right[2]
        if probes == 1:  # the neighbours' own sn'* where they differ by more than half a step (a turning ridge)
            ends = sorted({float(np.clip(left[2], *y_box)), float(np.clip(right[2], *y_box))})
            return x, tuple(ends) if ends[-1] - ends[0] > h / 2 else (float(np.clip(y, *y_box)),)
        if y <= y_box[0] + h / 2 or y >= y_box[1] - h / 2:  # at a bound: the bound and a point inside
            b = y_box[0] if y <= y_box[0] + h / 2 else y_box[1]
            probes = (float(b), float(b + (h / 2 if b == y_box[0] else -h / 2)))
        else:
            probes = (y - h / 2, y, y + h / 2)
        return x, self._reusing(x, probes, h)

    def _reusing(self, x, probes, h):
        """``probes`` with each replaced by the nearest probe already evaluated at ``x`` within a quarter
        noise-ratio step of it (a re-probe keeps its opening's probes: no Cholesky twice for one place)."""
        done = sorted(self.evaluated.get(x, {}))
        out = []
        for y in probes:
            near = [t for t in done if abs(t - y) < h / 4 and t not in out]
            out.append(min(near, key=lambda t: abs(t - y)) if near else y)
        return tuple(out)

    def update(self, x, known, y_box, h):
        """Record a step's values ``known`` ``{ln sn': eq 25}`` at ``ln v = x`` (with those evaluated there
        before). Its profile estimate is the vertex of the parabola through the best of them and its
        neighbours (kept within half their spread of them and in the box), or their best where there is
        none: a lower bound where one or two probes do not locate the maximum along ``ln sn'`` (an
        opening's, which :meth:`propose` re-probes with three once it is the best point or a bracket's end).

        Where the best of three or more probes is an end one inside the box, the maximum along ``ln sn'``
        lies beyond it (eq 25 can be narrower in ``ln sn'`` than a scan step): the step is extended by a
        probe half a step further (:attr:`pending`), at most :data:`_EXTENSIONS` times, before it counts."""
        known = {**self.evaluated.get(x, {}), **known}
        self.evaluated[x], self.pending = known, None
        ys = sorted(known)
        k = int(np.argmax([known[y] for y in ys]))
        profile, yc = known[ys[k]], ys[k]
        on_bound = ys[k] <= y_box[0] + 1e-12 or ys[k] >= y_box[1] - 1e-12
        end = 0 if on_bound or 0 < k < len(ys) - 1 else (-1 if k == 0 else 1)  # the side the maximum lies on
        if len(ys) >= 3 and end and self.extensions < _EXTENSIONS and np.isfinite(profile):
            self.extensions += 1
            self.pending = (x, (float(np.clip(yc + end * h / 2, *y_box)),))
            return
        self.extensions = 0
        self.lower_bounds.discard(x)
        if len(ys) < 3 and not on_bound:
            self.lower_bounds.add(x)
        elif 0 < k < len(ys) - 1 and all(np.isfinite(known[y]) for y in ys[k - 1 : k + 2]):
            near = tuple(ys[k - 1 : k + 2])
            vertex = _parabola_vertex(near, tuple(known[y] for y in near))
            if vertex is not None:
                half = 0.5 * (near[2] - near[0])
                yc = float(np.clip(vertex[0], max(y_box[0], near[0] - half), min(y_box[1], near[2] + half)))
                profile = max(profile, _through(near, tuple(known[y] for y in near), yc))
        gain = profile - self.best[1]
        self.trusted = bool(np.isfinite(self.last_prediction) and gain <= 2 * max(self.last_prediction, 0.0))
        self.points = [p for p in self.points if p[0] != x] + [(x, float(profile), yc)]
        self.steps += 1


def _searches(lnv, lns, F, d, cell) -> list:
    """The :class:`_Search` es of dataset ``d`` (scan values ``F (M, S)``).

    A maximum is a lattice point that no point of its 3 x 3 neighbourhood
    exceeds; its search follows its branch of the surface: in each neighbouring
    row, the best point within two noise-ratio steps of it, its profile the
    vertex of the parabola in ``ln sn'`` there (:func:`_row_profile`). Where a
    row at an end of the search has a higher profile than the maximum's row,
    the next row beyond it joins (twice at most).
    """
    G = np.where(np.isfinite(F), F, -np.inf)
    top = float(G.max())
    peak = (G == maximum_filter(G, size=3, mode="nearest")) & (G >= top - MARGIN_NATS)
    order = sorted(zip(*np.nonzero(peak)), key=lambda ij: -G[ij])[:MAX_MAXIMA]
    out = []
    for i, j in order:
        rows = {}  # scan row -> (P, ln sn'*, {ln sn': eq 25})
        k0, k1 = max(i - 1, 0), min(i + 1, len(lnv) - 1)
        for _ in range(3):
            rows.update({k: _row_profile(G[k], lns, j) for k in range(k0, k1 + 1) if k not in rows})
            best = max(rows, key=lambda k: (rows[k][0], k == i))  # among equal profiles the maximum's row
            if best == k0 and k0 > 0 and best != i:
                k0 -= 1
            elif best == k1 and k1 < len(lnv) - 1 and best != i:
                k1 += 1
            else:
                break
        pts = [(float(lnv[k]), p, y) for k, (p, y, _) in sorted(rows.items()) if np.isfinite(p)]
        xs = [p[0] for p in pts]
        opening = [0.5 * (float(lnv[i]) + x) for x in xs if abs(abs(x - lnv[i]) - cell) < 1e-9]  # the two cells
        out.append(_Search(d, pts, cell, float(lnv[i]), {float(lnv[k]): r[2] for k, r in rows.items()}, opening))
    return out


def _row_profile(row, lns, j) -> tuple:
    """``(P, ln sn'*, {ln sn': eq 25})`` of a scan row on the branch through column ``j``: its best lattice
    point within two columns of ``j``, the vertex of the parabola through it and its neighbours (the point
    itself at a bound or where that parabola is not concave), and the row's values there."""
    j0 = max(j - 2, 0)
    jk = j0 + int(np.argmax(row[j0 : min(j + 3, len(lns))]))
    known = {float(lns[c]): float(row[c]) for c in range(max(jk - 2, 0), min(jk + 3, len(lns)))}
    if 0 < jk < len(lns) - 1 and np.all(np.isfinite(row[jk - 1 : jk + 2])):
        v = _parabola_vertex(tuple(lns[jk - 1 : jk + 2]), tuple(row[jk - 1 : jk + 2]))
        if v is not None and lns[jk - 1] <= v[0] <= lns[jk + 1]:
            return float(v[1]), float(v[0]), known
    return float(row[jk]), float(lns[jk]), known


def _noise_search(evaluator, d, x, known, box, tol, steps=4) -> int:
    """Parabolic steps in ``ln sn'`` at ``ln v = x`` from ``known`` ``{ln sn': eq 25}`` (extended in place).

    Each step evaluates the vertex of the parabola through the best known point
    and its nearest neighbours on either side (at the end of the known points:
    the three end points, if it lies beyond the second of them and inside the
    box ``(low, high)``; else, short of the box, a step beyond the best point by
    the known points' spread), while it predicts at least ``tol``. Returns the
    points evaluated.
    """
    count = 0
    for _ in range(steps):
        ys = sorted(known)
        k = int(np.argmax([known[y] for y in ys]))
        inner = 0 < k < len(ys) - 1
        near = ys[k - 1 : k + 2] if inner else (ys[:3] if k == 0 else ys[-3:])
        on_bound = (k == 0 and ys[0] <= box[0] + 1e-12) or (k == len(ys) - 1 and ys[-1] >= box[1] - 1e-12)
        if inner or (on_bound and len(near) == 3):
            vertex = _parabola_vertex(tuple(near), tuple(known[y] for y in near))
            ok = vertex is not None and near[0] < vertex[0] < near[2] and vertex[1] - known[ys[k]] >= tol
            if not ok:
                break
            y = vertex[0]
        elif not on_bound:
            y = ys[k] + (ys[-1] - ys[0]) * (1 if k else -1)
        else:
            break
        y = float(np.clip(y, *box))
        if any(abs(y - t) < 1e-12 for t in ys):
            break
        known[y] = float(evaluator.evaluate([(float(np.exp(x)), float(np.exp(y)))], [False], column=d)[0].ll[0])
        count += 1
    return count


def refine_mle(evaluator, sc, settings) -> tuple[list, int]:
    """``([(ln v, ln sn', eq 25, refined, near)] per dataset, points evaluated)``: each dataset's best point.

    ``sc`` is the :class:`gpstudy.learning.Scan` of ``evaluator``'s datasets and
    ``settings`` the :class:`gpstudy.learning.LearningSettings` (``refine_steps``,
    ``refine_nats``). A search reads only its own dataset's values, and each of its
    steps is one evaluator call, so that a record does not depend on the other
    datasets. ``near`` is the optimum's :func:`near_optimal_set`.
    """
    lnv, lns = np.log(sc.values), np.log(sc.noise_ratios)
    cell, h, box = float(lnv[1] - lnv[0]), float(lns[1] - lns[0]), (float(lns[0]), float(lns[-1]))
    D = sc.ll.shape[2]
    searches = [s for d in range(D) for s in _searches(lnv, lns, sc.ll[:, :, d], d, cell)]
    evaluated, found = 0, {}  # found: each dataset's highest profile so far (its searches run best first)
    for s in searches:  # one evaluator call per step: its points share K(v) and nothing else's
        while not s.done and (step := s.propose(settings.refine_nats, settings.refine_steps, box, h)) is not None:
            x, ys = step
            ys = [y for y in ys if y not in s.evaluated.get(x, {})]  # a re-probe repeats its opening's probe
            values = evaluator.evaluate([(float(np.exp(x)), float(np.exp(y))) for y in ys], [False] * len(ys),
                                        column=s.column) if ys else []
            known = {y: float(pv.ll[0]) for y, pv in zip(ys, values)}
            evaluated += len(ys)
            s.update(x, known, box, h)
            if s.steps == len(s.opening) and s.best[1] < found.get(s.column, -np.inf) - PRUNE_NATS:
                s.done = True  # a lower maximum whose cells hold nothing near the best: not searched further
        found[s.column] = max(found.get(s.column, -np.inf), s.best[1])
    out = []
    for d in range(D):
        point, count = _optimum(evaluator, d, sc.ll[:, :, d], lnv, lns, [s for s in searches if s.column == d],
                                settings.refine_nats)
        out.append(point)
        evaluated += count
    return out, evaluated


def _optimum(evaluator, d, F, lnv, lns, searches, tol) -> tuple:
    """``((ln v, ln sn', eq 25, refined, near), points evaluated)``: dataset ``d``'s best point once its noise
    ratio is searched (:func:`_noise_search`) at the ``v`` of its highest profile (a scan row's or a step's),
    and its :func:`near_optimal_set` over the scan's and the searches' points."""
    i, j = np.unravel_index(int(np.argmax(np.where(np.isfinite(F), F, -np.inf))), F.shape)
    known = {}  # {ln v: {ln sn': eq 25}}
    for s in searches:  # two searches can probe one ln v (a cell's midpoint): every value is kept
        for x, vals in s.evaluated.items():
            known.setdefault(x, {}).update(vals)
    x = max((p for s in searches for p in s.points), key=lambda p: p[1])[0]
    count = _noise_search(evaluator, d, x, known[x], (float(lns[0]), float(lns[-1])), tol)
    points = [(float(a), float(b), float(f)) for a, row in zip(lnv, F) for b, f in zip(lns, row)]
    points += [(x, y, f) for x, vals in known.items() for y, f in vals.items()]
    f, x, y = max([(float(F[i, j]), float(lnv[i]), float(lns[j]))] + [(f, x, y) for x, y, f in points[F.size:]])
    box = ((float(lnv[0]), float(lnv[-1])), (float(lns[0]), float(lns[-1])))
    return (x, y, f, bool(f > F[i, j]), near_optimal_set(points, (x, y, f), box)), count


def near_optimal_set(points, optimum, box, nats=NEAR_OPTIMAL_NATS) -> dict:
    """The MLE near-optimal set of ``optimum`` ``(x, y, f)`` among ``points`` ``[(x, y, f)]`` (``x = ln v``,
    ``y = ln sn'``, ``f`` eq 25), as ``{"x": (lo, hi), "y": (lo, hi), "points": k, "model": bool}``.

    The set is ``{(x, y): eq 25 >= f - nats}``, projected on each axis: the
    points the data do not tell apart from the optimum (:data:`NEAR_OPTIMAL_NATS`),
    as an RMSE criterion's near-optimal set holds the points within its
    tolerance; a verdict that rests on the optimum must hold across it. Eq 25 is modelled by the quadratic
    least-squares fit ``q`` to the finite points within ``_FIT_NATS`` of ``f``
    (the window doubling until six points span three values of each axis):
    where ``q`` is concave, the set is its ellipse ``q >= f - nats`` (the level
    taken from ``q``'s own maximum where that lies above ``f``), whose half-width
    along axis ``i`` is ``sqrt(2 L (H^-1)_ii)`` for ``-H`` the Hessian of ``q`` and
    ``L`` the level's depth (``model`` true). Otherwise (too few points, or ``q``
    not concave: ``model`` false) it is the range of the points within ``nats``.
    Either range is joined with the optimum and the points within ``nats``
    (``points`` counts those), and clipped to ``box`` ``((x lo, x hi), (y lo, y hi))``.
    """
    P = np.array([p for p in points if np.isfinite(p[2])], dtype=float)
    x0, y0, f0 = (float(a) for a in optimum)
    near = P[P[:, 2] >= f0 - nats]
    lo = [min(x0, near[:, 0].min(initial=x0)), min(y0, near[:, 1].min(initial=y0))]
    hi = [max(x0, near[:, 0].max(initial=x0)), max(y0, near[:, 1].max(initial=y0))]
    half = _model_half_widths(P, (x0, y0, f0), nats)
    if half is not None:
        (cx, cy), (wx, wy) = half
        lo, hi = [min(lo[0], cx - wx), min(lo[1], cy - wy)], [max(hi[0], cx + wx), max(hi[1], cy + wy)]
    (bx, by) = box
    lo = [float(np.clip(lo[0], *bx)), float(np.clip(lo[1], *by))]
    hi = [float(np.clip(hi[0], *bx)), float(np.clip(hi[1], *by))]
    return {"x": (lo[0], hi[0]), "y": (lo[1], hi[1]), "points": max(int(len(near)), 1), "model": half is not None}


def _model_half_widths(P, optimum, nats):
    """``((centre x, centre y), (half-width x, half-width y))`` of the quadratic model's set (see
    :func:`near_optimal_set`), or ``None``."""
    x0, y0, f0 = optimum
    window = _FIT_NATS
    while True:
        W = P[P[:, 2] >= f0 - window]
        if len(W) >= 6 and len(np.unique(W[:, 0])) >= 3 and len(np.unique(W[:, 1])) >= 3:
            break
        if window >= _FIT_NATS_MAX:
            return None
        window *= 2
    dx, dy = W[:, 0] - x0, W[:, 1] - y0
    A = np.column_stack([np.ones_like(dx), dx, dy, 0.5 * dx * dx, dx * dy, 0.5 * dy * dy])
    scale = np.abs(A).max(axis=0)
    coef = np.linalg.lstsq(A / scale, W[:, 2], rcond=None)[0] / scale
    c, g, H = coef[0], coef[1:3], -np.array([[coef[3], coef[4]], [coef[4], coef[5]]])
    if not np.all(np.linalg.eigvalsh(H) > 0):
        return None
    Hinv = np.linalg.inv(H)
    d = Hinv @ g  # the model's maximum, relative to the optimum
    level = max(c + 0.5 * float(g @ d) - f0, 0.0) + nats
    half = np.sqrt(2.0 * level * np.diag(Hinv))
    return (x0 + float(d[0]), y0 + float(d[1])), (float(half[0]), float(half[1]))
