"""Local models of a lattice search's final stencil: the model start and the polish.

Helpers of :func:`gpstudy.search.lattice_search`. Coordinates are in units of a
lattice step ``h`` around a centre ``c``; ``f(s, q)`` is search ``s``'s
memoised objective at lattice point ``q`` (``KeyError`` when not evaluated).
"""

from __future__ import annotations

import numpy as np


def polish_searches(run, f, lattice, groups, polish, centres, results, ftols, final_step, atol):
    """Off-lattice steps to the minima of two local models of the final stencil; the best point wins.

    Coordinates ``x`` in units of the search's last step ``h`` around its
    centre ``c`` (its compass and completion stencils are evaluated). Both
    models are a sum of one polynomial per axis plus, in 2-D, a cross term
    ``A_12 x_1 x_2``:

    * quadratic: the parabola through ``c - h e_k, c, c + h e_k`` per axis;
    * axis polynomial: the polynomial through every known ``c + j h e_k``,
      ``j = -2 .. 2`` (degree up to 4). The likelihood is skewed along
      ``ln l_s`` (ks, N = 2000, arch: ``-9.30`` and ``-6.17`` nats at
      ``-h`` and ``+h`` from the optimum), so the parabola's vertex lands up to
      0.1 h off -- 0.1 nats at that curvature -- and the higher degree removes
      most of it. Where it does not (a profile a quartic fits badly), the
      quadratic candidate still stands.

    ``A_12 = (f_q - m_axes(q)) s_1 s_2`` from the corner ``q = c + h (s_1, s_2)``
    towards the separable vertex for the quadratic model, the mean of that over
    every known corner for the axis polynomial (two opposite corners cancel
    the mixed cubic terms). Each
    model's minimum in the box ``|x_k| <= 1`` (Newton iterations on the model;
    if the model is not convex at ``c``, each convex axis takes its own vertex
    clipped to 1/2) is a candidate when the model predicts more than ``ftols[s]
    |f(c)|`` of improvement. The axis-polynomial candidate is evaluated first;
    the quadratic one only where the first came out more than ``atol`` above its
    model's prediction (the model did not hold there). The best of the centre
    and the candidates is the result (``polished`` when a candidate won).
    """
    known = _known_values(f)

    pending = {}
    for s, r in enumerate(results):
        if groups[s] not in polish or not r.converged or r.stopped_flat:
            continue
        c, h = centres[s], final_step[s]
        candidates = _model_candidates(lattice, lambda q: known(s, q), c, h, ftols[s])
        if candidates:
            pending[s] = (c, h, candidates)
    # the axis-polynomial candidate first; the quadratic one only where the first missed its prediction
    for attempt in (0, 1):
        requests, askers, predicted = {}, {}, {}
        for s, (c, h, candidates) in pending.items():
            if attempt < len(candidates):
                x, pred = candidates[attempt]
                q = tuple(float(ci + xi * h) for ci, xi in zip(c, x))
                requests.setdefault(q, set()).add(groups[s])
                askers.setdefault(q, []).append(s)
                predicted[s] = (q, pred)
        run(requests, askers)
        for s, (q, pred) in predicted.items():
            results[s].polls += 1
            fq = f(s, q)
            if fq < f(s, centres[s]):
                centres[s] = q
                results[s].polished = True
            if fq <= pred + atol:  # the model held: its minimum is the answer
                del pending[s]


def _known_values(f):
    """``known(s, q)``: search ``s``'s memoised objective at ``q``, NaN where not evaluated."""
    def known(s, q):
        try:
            return f(s, q)
        except KeyError:
            return np.nan

    return known


def start_from_models(run, f, lattice, groups, centres, results, ftols, min_steps):
    """Move each search from its best coarse point to its coarse model's minimum; return the start steps.

    The models of :func:`_model_candidates` on the coarse grid (step ``H``) put
    the minimum within a coarse cell; the point nearest to it on the lattice of
    step ``H / 4`` is evaluated and taken when better, and those searches start
    polling at ``H / 4`` instead of ``H / 2`` (one level fewer). Searches whose
    final step is coarser than ``H / 4`` keep ``H / 2``.
    """
    H, fine = lattice.coarse_step, lattice.coarse_step // 4

    known = _known_values(f)

    steps, requests, askers, moved = [], {}, {}, {}
    for s in range(len(centres)):
        if fine < min_steps[s]:
            steps.append(H // 2)
            continue
        steps.append(fine)
        cands = _model_candidates(lattice, lambda q: known(s, q), centres[s], H, ftols[s])
        if not cands:
            continue
        q = tuple(int(ci + round(xi * H / fine) * fine) for ci, xi in zip(centres[s], cands[0][0]))
        if q != centres[s] and lattice.inside(q):
            moved[s] = q
            requests.setdefault(q, set()).add(groups[s])
            askers.setdefault(q, []).append(s)
    run(requests, askers)
    for s, q in moved.items():
        results[s].polls += 1
        if f(s, q) < f(s, centres[s]):
            centres[s] = q
    return steps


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
    q = list(p)
    q[axis] += step
    return tuple(q)
