"""Local models of a lattice search's stencil: the model start and the polish.

Helpers of :func:`gpstudy.search.lattice_search`; they act on its
:class:`~gpstudy.search.Search` objects and read and extend its
:class:`~gpstudy.search.Memo`. Coordinates are in units of a lattice step ``h``
around a centre ``c``; a model reads the search's memoised objective at the
lattice points around ``c`` (NaN where not evaluated).
"""

from __future__ import annotations

from functools import partial

import numpy as np


def polish_searches(memo, lattice, searches, atol):
    """Off-lattice steps to the minima of two local models of the final stencil; the best point wins.

    Applies to the searches with ``polish`` set that converged without
    stopping flat. Coordinates ``x`` in units of the search's final step ``h``
    around its last lattice centre ``c`` (its compass and completion stencils
    are evaluated). Both models are a sum of one polynomial per axis plus, in
    2-D, a cross term ``A_12 x_1 x_2``:

    * quadratic: the parabola through ``c - h e_k, c, c + h e_k`` per axis;
    * axis polynomial: the polynomial through every known ``c + j h e_k``,
      ``j = -2 .. 2`` (degree up to 4). On an objective skewed along an axis
      the parabola's vertex lands off the minimum, and the higher degree
      removes most of that. Where it does not (a profile a quartic fits
      badly), the quadratic candidate still stands.

    ``A_12 = (f_q - m_axes(q)) s_1 s_2`` from the corner ``q = c + h (s_1, s_2)``
    towards the separable vertex for the quadratic model, the mean of that over
    every known corner for the axis polynomial (two opposite corners cancel
    the mixed cubic terms). Each model's minimum in the box ``|x_k| <= 1``
    (Newton iterations on the model; if the model is not convex at ``c``, each
    convex axis takes its own vertex clipped to 1/2) is a candidate when the
    model predicts more than ``ftol |f(c)|`` of improvement. The
    axis-polynomial candidate is evaluated first; the quadratic one only where
    the first came out more than ``atol`` above its model's prediction (the
    model did not hold there). The best of the centre and the candidates is
    where the search ends (``polished_point`` when a candidate won).

    An isolated search (one that sees only its circle's points, ``memo.isolated``)
    first evaluates whatever it has not seen of its models' points -- the axis
    points ``c + j h e_k``, ``|j| <= 2``, and the four corners -- so that its
    models rest on the same points whichever other searches run beside it.
    """
    eligible = [s for s in searches if s.polish and s.converged and not s.stopped_flat]
    if memo.isolated:
        _complete_model_stencils(memo, lattice, eligible)
    pending = {}
    for s in eligible:
        candidates = _model_candidates(lattice, partial(memo.known, s), s.centre, s.final_step, s.ftol)
        if candidates:
            pending[s] = candidates
    for attempt in (0, 1):
        tries = {s: candidates[attempt] for s, candidates in pending.items() if attempt < len(candidates)}
        points = {s: tuple(float(ci + xi * s.final_step) for ci, xi in zip(s.centre, x))
                  for s, (x, _) in tries.items()}
        memo.evaluate({s: [q] for s, q in points.items()})
        for s, (_, predicted) in tries.items():
            s.polls += 1
            fq = memo.value(s, points[s])
            if fq < memo.value(s, s.point):
                s.polished_point = points[s]
            if fq <= predicted + atol:  # the model held: its minimum is the answer
                del pending[s]


def _complete_model_stencils(memo, lattice, searches):
    """Evaluate, for each search, the points of its axis models (``c + j h e_k``, ``|j| <= 2``) and
    the four corners ``c + h (+-1, +-1)`` it has not seen itself.

    Isolated searches (:class:`gpstudy.search.SearchOptions` ``circles``) see
    only their own points, so their models would otherwise be fitted to fewer
    points than when they read what other searches paid for.
    """
    asks = {}
    for s in searches:
        c, h = s.centre, s.final_step
        stencil = [shifted(c, k, j * h) for k in range(lattice.ndim) for j in (-2, -1, 1, 2)]
        if lattice.ndim == 2:
            stencil += [(c[0] + a * h, c[1] + b * h) for a in (-1, 1) for b in (-1, 1)]
        asks[s] = [q for q in stencil if lattice.inside(q) and not memo.visible(s, q)]
    memo.evaluate(asks)
    for s, points in asks.items():
        s.polls += len(points)


def start_from_models(memo, lattice, searches):
    """Move each search from its best coarse point to its coarse model's minimum; begin its polling.

    The models of :func:`_model_candidates` on the coarse grid (step ``H``) put
    the minimum within a coarse cell; the point nearest to it on the lattice of
    step ``H / 4`` is evaluated and taken when better, and those searches start
    polling at ``H / 4`` instead of ``H / 2`` (one level fewer). Searches whose
    final step is coarser than ``H / 4`` start at their best coarse point with
    ``H / 2``.
    """
    H, fine = lattice.coarse_step, lattice.coarse_step // 4
    moves = {}
    for s in searches:
        if fine < s.min_step:
            continue
        candidates = _model_candidates(lattice, partial(memo.known, s), s.centre, H, s.ftol)
        if not candidates:
            continue
        q = tuple(int(ci + round(xi * H / fine) * fine) for ci, xi in zip(s.centre, candidates[0][0]))
        if q != s.centre and lattice.inside(q):
            moves[s] = q
    memo.evaluate({s: [q] for s, q in moves.items()})
    for s, q in moves.items():
        s.polls += 1
        if memo.value(s, q) < memo.value(s, s.centre):
            s.centre = q
    for s in searches:
        s.begin(fine if fine >= s.min_step else H // 2)


def _model_candidates(lattice, value, c, h, ftol):
    """Minima ``(x, predicted value)`` of the axis-polynomial and the quadratic model around ``c``.

    ``value(q)`` gives the known objective at lattice point ``q`` (NaN if
    unknown); ``x`` is in units of ``h`` (see :func:`polish_searches`). A model enters
    when it predicts more than ``ftol |f(c)|`` of improvement; the second is
    dropped when it coincides with the first.
    """
    fc = value(c)
    offsets, values = [], []
    for k in range(lattice.ndim):
        j = [j for j in (-2, -1, 0, 1, 2) if lattice.inside(shifted(c, k, j * h))]
        keep = [(i, v) for i, v in ((i, value(shifted(c, k, i * h))) for i in j) if np.isfinite(v)]
        offsets.append([i for i, _ in keep])
        values.append([v for _, v in keep])
    candidates = []
    for degree in (4, 2):
        polys = []
        for off, val in zip(offsets, values):
            use = [(i, v) for i, v in zip(off, val) if degree == 4 or abs(i) <= 1]
            if not {-1, 0, 1} <= {i for i, _ in use}:
                polys.append(None)
                continue
            x, y = zip(*use)
            polys.append(np.polynomial.Polynomial.fit(x, y, len(x) - 1, domain=[-1, 1], window=[-1, 1]))
        a12 = _cross_term(lattice, polys, fc, value, c, h, all_corners=degree == 4)
        x, gain = _model_minimum(polys, a12)
        if gain > ftol * abs(fc) and not any(np.allclose(x, y, rtol=0, atol=1e-9) for y, _ in candidates):
            candidates.append((x, fc - gain))
    return candidates


def _cross_term(lattice, polys, fc, value, c, h, all_corners):
    """``A_12`` of a 2-D model from known corners ``c + h (s_1, s_2)`` (NaN if none, or not 2-D).

    ``all_corners``: the mean over every known corner; else the corner towards
    the separable vertex only (``s_k = -sign p_k'(0)``).
    """
    if lattice.ndim != 2 or any(p is None for p in polys):
        return np.nan
    toward = tuple(-1 if p.deriv(1)(0.0) > 0 else 1 for p in polys)
    est = []
    for s1, s2 in ((1, 1), (1, -1), (-1, 1), (-1, -1)) if all_corners else (toward,):
        q = (int(c[0] + s1 * h), int(c[1] + s2 * h))
        fq = value(q) if lattice.inside(q) else np.nan
        if np.isfinite(fq):
            est.append((fq - fc - (polys[0](s1) - fc) - (polys[1](s2) - fc)) * s1 * s2)
    return float(np.mean(est)) if est else np.nan


def _model_minimum(polys, a12, iterations=20):
    """Minimiser in ``|x_k| <= 1`` of ``sum_k p_k(x_k) + a12 x_1 x_2`` and the predicted gain over ``x = 0``.

    Axes without a model (``None``) stay at 0. Newton iterations while the
    model's Hessian is positive definite; if it is not at ``x = 0``, the
    separable fallback: each axis with ``p_k'' (0) > 0`` moves to its own
    vertex, clipped to 1/2.
    """
    d = len(polys)
    ok = np.array([p is not None for p in polys])
    d1 = [p.deriv(1) if p is not None else None for p in polys]
    d2 = [p.deriv(2) if p is not None else None for p in polys]

    def model(x):
        val = sum(p(xi) for p, xi in zip(polys, x) if p is not None)
        return val + (a12 * x[0] * x[1] if np.isfinite(a12) else 0.0)

    x = np.zeros(d)
    joint = d == 2 and ok.all() and np.isfinite(a12)
    for it in range(iterations if joint else 0):
        H = np.array([[d2[0](x[0]), a12], [a12, d2[1](x[1])]])
        g = np.array([d1[0](x[0]) + a12 * x[1], d1[1](x[1]) + a12 * x[0]])
        if not (np.all(np.isfinite(H)) and np.all(np.isfinite(g))) or np.linalg.eigvalsh(H)[0] <= 0:
            if it == 0:
                joint = False
            break
        step = np.clip(x - np.linalg.solve(H, g), -1.0, 1.0) - x
        x = x + step
        if np.max(np.abs(step)) < 1e-10:
            break
    if not joint:
        for k in range(d):
            if ok[k] and d2[k](0.0) > 0:
                x[k] = float(np.clip(-d1[k](0.0) / d2[k](0.0), -0.5, 0.5))
        a12 = np.nan  # the separable model: no cross term
    return x, float(model(np.zeros(d)) - model(x))


def shifted(p, axis, step):
    """The index tuple ``p`` moved by ``step`` along ``axis``."""
    q = list(p)
    q[axis] += step
    return tuple(q)
