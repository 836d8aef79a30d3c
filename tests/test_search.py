"""The lattice search (gpstudy.search) and its local models (gpstudy.polish).

Oracles: analytic bowls and valleys whose minima are known; for the memo and the
search state, hand-counted evaluations and moves.
"""

import numpy as np
import pytest

from gpstudy.search import COMPASS, COMPLETION, DONE, Lattice, Memo, Search, SearchOptions, lattice_search


def _bowls(minima, lattice, calls):
    """Quadratic bowls f_s(x) = |x - m_s|^2 for each search s, one vector per point."""
    m = np.asarray(minima)

    def evaluate(requests):
        calls.append(list(requests))
        out = {}
        for p, groups in requests.items():
            x = lattice.coords(p)
            vals = np.sum((x - m) ** 2, axis=1)
            for g in groups:
                out[(p, g)] = vals
        return out

    return evaluate


def test_lattice_nests_and_holds_the_bounds():
    lat = Lattice((0.0, -1.0), (4.0, 1.0), (5, 3), 2)
    assert lat.coarse_step == 4 and list(lat.size) == [16, 8]
    coarse = lat.coarse_points()
    assert len(coarse) == 15
    assert np.allclose(lat.coords(coarse[0]), [0, -1]) and np.allclose(lat.coords(coarse[-1]), [4, 1])
    assert np.allclose(lat.unit, [0.25, 0.25])
    assert lat.nearest([1.1, 5.0]) == (4, 8)
    with pytest.raises(ValueError, match="lower < upper"):
        Lattice((0.0,), (0.0,), (3,), 1)
    with pytest.raises(ValueError, match="grid"):
        Lattice((0.0,), (1.0,), (1,), 1)


def test_search_finds_each_minimum_and_never_evaluates_a_point_twice():
    lat = Lattice((0.0, 0.0), (1.0, 1.0), (5, 5), 4)  # finest step 1/64
    rng = np.random.default_rng(3)
    minima = rng.uniform(0.05, 0.95, (12, 2))
    calls = []
    out = lattice_search(_bowls(minima, lat, calls), lat, ["a"] * 12, range(12))
    seen = [p for c in calls for p in c]
    assert len(seen) == len(set(seen)) == out.unique_points  # de-duplicated and memoised
    for res, m in zip(out.results, minima):
        assert res.converged and not any(res.at_lower) and not any(res.at_upper)
        assert np.all(np.abs(lat.coords(res.index) - m) <= lat.unit / 2 + 1e-12)
    # sharing: fewer evaluations than polls, and the attributed counts add up
    assert out.unique_points < sum(r.polls for r in out.results)
    assert sum(r.evaluations for r in out.results) == pytest.approx(out.unique_points)


def test_search_flags_bounds_and_flat_objectives():
    lat = Lattice((0.0, 0.0), (1.0, 1.0), (3, 3), 3)
    out = lattice_search(_bowls([[1.7, 0.5], [0.5, -0.2]], lat, []), lat, ["a", "a"], [0, 1])
    a, b = out.results
    assert a.at_upper == (True, False) and a.at_lower == (False, False)
    assert b.at_lower == (False, True)

    def flat(requests):
        return {(p, g): np.array([5.0]) for p, gs in requests.items() for g in gs}

    out = lattice_search(flat, lat, ["a"], [0], flat_rtol=1e-9)
    assert out.results[0].stopped_flat and out.unique_points <= 9 + 4


def test_search_rejects_nan():
    lat = Lattice((0.0,), (1.0,), (3,), 1)
    with pytest.raises(ValueError, match="NaN"):
        lattice_search(lambda req: {(p, g): np.array([np.nan]) for p, gs in req.items() for g in gs},
                       lat, ["a"], [0])


def test_polish_moves_off_the_lattice_to_the_parabola_vertex():
    lat = Lattice((0.0, 0.0), (1.0, 1.0), (5, 5), 2)  # finest step 1/16
    minima = np.array([[0.53, 0.31], [0.2, 0.77]])
    out = lattice_search(_bowls(minima, lat, []), lat, ["a", "a"], [0, 1], polish={"a"})
    for res, m in zip(out.results, minima):
        assert res.polished
        assert np.allclose(lat.coords(res.index), m, atol=1e-12)  # exact for a separable parabola
    plain = lattice_search(_bowls(minima, lat, []), lat, ["a", "a"], [0, 1])
    assert all(not r.polished and r.value > 0 for r in plain.results)


def test_a_coarser_final_step_per_group_and_its_polish():
    lat = Lattice((0.0, 0.0), (1.0, 1.0), (5, 5), 3)  # finest step 1/32
    minima = np.array([[0.53, 0.31], [0.53, 0.31]])
    out = lattice_search(_bowls(minima, lat, []), lat, ["fine", "coarse"], [0, 1], min_step={"coarse": 2})
    fine, coarse = out.results
    assert np.all(np.abs(lat.coords(fine.index) - minima[0]) <= lat.unit / 2 + 1e-12)
    assert np.all(np.asarray(coarse.index) % 2 == 0)  # stopped on the lattice of step 2
    assert np.all(np.abs(lat.coords(coarse.index) - minima[1]) <= lat.unit + 1e-12)
    assert coarse.polls < fine.polls
    pol = lattice_search(_bowls(minima, lat, []), lat, ["coarse"], [1], min_step={"coarse": 2}, polish={"coarse"})
    assert np.allclose(lat.coords(pol.results[0].index), minima[1], atol=1e-12)  # parabola through +-2 steps
    with pytest.raises(ValueError, match="powers of 2"):
        lattice_search(_bowls(minima, lat, []), lat, ["a"], [0], min_step={"a": 3})


def test_polish_follows_a_tilted_valley_with_the_cross_term():
    """f = (x - m)^T A (x - m) with a strong cross term: the 2-D quadratic step lands on m."""
    lat = Lattice((0.0, 0.0), (1.0, 1.0), (5, 5), 2)
    m = np.array([0.47, 0.58])
    A = np.array([[1.0, 0.8], [0.8, 1.0]])

    def evaluate(requests):
        out = {}
        for p, groups in requests.items():
            e = lat.coords(p) - m
            for g in groups:
                out[(p, g)] = np.array([e @ A @ e])
        return out

    res = lattice_search(evaluate, lat, ["a"], [0], polish={"a"}).results[0]
    assert res.polished and np.allclose(lat.coords(res.index), m, atol=1e-12)
    # the separable vertex alone (no cross term) would stop short of the minimum
    c = np.round((m - 0.0) / lat.unit) * lat.unit
    g = 2 * A @ (c - m)
    assert np.linalg.norm(c - g / (2 * np.diag(A)) - m) > 1e-3


def _function_search(fun, lat, **kw):
    def evaluate(requests):
        return {(p, g): np.array([fun(lat.coords(p))]) for p, groups in requests.items() for g in groups}

    return lattice_search(evaluate, lat, ["a"], [0], polish={"a"}, **kw).results[0]


def test_polish_axis_polynomial_beats_the_parabola_on_a_skewed_profile():
    """A skewed profile (like eq 25 along ln l_s): the quartic through +-2 steps lands far closer than the parabola."""
    lat = Lattice((0.0, 0.0), (1.0, 1.0), (5, 5), 2)  # finest step 1/16
    m = np.array([0.4125, 0.62])

    def fun(x):
        u = 10.0 * (x[0] - m[0])  # skew per step about that of eq 25 along ln l_s (ks, N = 2000)
        return float(np.exp(u) - 1.0 - u + 50.0 * (x[1] - m[1]) ** 2)

    res = _function_search(fun, lat)
    err = abs(lat.coords(res.index)[0] - m[0])
    # the parabola's vertex through c, c +- h alone (what the quadratic candidate would give)
    c = np.round((m - 0.0) / lat.unit).astype(int)
    f0, fm, fp = (fun(lat.coords(c + np.array([j, 0]))) for j in (0, -1, 1))
    parabola = lat.coords(c)[0] + 0.5 * (fm - fp) / (fm - 2 * f0 + fp) * lat.unit[0]
    assert res.polished and err < 0.25 * abs(parabola - m[0]), (err, abs(parabola - m[0]))
    assert fun(lat.coords(res.index)) < fun(np.array([parabola, m[1]]))

    def off_lattice_points(atol):
        def evaluate(requests):
            return {(p, g): np.array([fun(lat.coords(p))]) for p, groups in requests.items() for g in groups}

        memo = lattice_search(evaluate, lat, ["a"], [0], polish={"a"}, polish_atol=atol).memo
        return sum(1 for p, _ in memo if any(isinstance(i, float) for i in p))

    # the quadratic candidate is evaluated only where the axis polynomial missed its prediction
    assert off_lattice_points(np.inf) == 1 and off_lattice_points(-np.inf) == 2


def test_completion_stencil_moves_a_search_stopped_across_a_tilted_valley():
    """A narrow diagonal valley: every axis neighbour of a lattice point is worse but a corner is better.

    The compass poll alone stops there; the completion stencil (corners, points two steps out)
    finds the better corner and the search resumes from it.
    """
    lat = Lattice((0.0, 0.0), (1.0, 1.0), (3, 3), 1)  # finest step 1/4: coarse on purpose
    A = np.array([[1.0, 0.98], [0.98, 1.0]]) * 100
    m = np.array([0.3, 0.7])

    def fun(x):
        e = x - m
        return float(e @ A @ e)

    def better_corner(c):
        return min(fun(lat.coords(np.add(c, (s1, s2)))) for s1 in (-1, 1) for s2 in (-1, 1)
                   if lat.inside(np.add(c, (s1, s2)))) < fun(lat.coords(c))

    plain = lattice_search(lambda r: {(p, g): np.array([fun(lat.coords(p))]) for p, gs in r.items() for g in gs},
                           lat, ["a"], [0]).results[0]
    assert better_corner(plain.stencil[0])  # the compass alone stops across the valley
    res = _function_search(fun, lat)
    assert res.converged and not better_corner(res.stencil[0])
    assert res.value < plain.value


def test_model_start_skips_a_level_and_finds_the_same_optimum():
    lat = Lattice((0.0, 0.0), (1.0, 1.0), (5, 5), 3)  # coarse step 8, finest 1/32
    minima = np.array([[0.53, 0.31], [0.2, 0.77], [0.81, 0.45]])
    calls_a, calls_b = [], []
    a = lattice_search(_bowls(minima, lat, calls_a), lat, ["a"] * 3, [0, 1, 2])
    b = lattice_search(_bowls(minima, lat, calls_b), lat, ["a"] * 3, [0, 1, 2], model_start=True)
    for ra, rb in zip(a.results, b.results):
        assert ra.index == rb.index and rb.converged
    assert b.unique_points < a.unique_points
    # a search whose final step is coarser than H/4 keeps the usual start step
    c = lattice_search(_bowls(minima, lat, []), lat, ["a"] * 3, [0, 1, 2], model_start=True, min_step={"a": 4})
    for rc, m in zip(c.results, minima):
        assert np.all(np.abs(lat.coords(rc.index) - m) <= 4 * lat.unit / 2 + 1e-12)


def _bowl_with_a_narrow_well(lat, calls):
    """A broad bowl at (0.5, 0.5) and a deeper well 0.19 away, narrower than the coarse step: the
    coarse grid and every compass poll from the bowl miss the well; the lattice of step 1/16 holds it."""
    def evaluate(requests):
        calls.append(sorted(requests))
        out = {}
        for p, groups in requests.items():
            x = lat.coords(p)
            f = np.sum((x - 0.5) ** 2) - 0.2 * np.exp(-np.sum((x - (0.6875, 0.5)) ** 2) / 5e-4)
            out.update({(p, g): np.array([f]) for g in groups})
        return out

    return evaluate


def test_a_dense_start_finds_the_deeper_well_that_the_coarse_start_misses():
    lat = Lattice((0.0, 0.0), (1.0, 1.0), (5, 5), 3)  # coarse step 8 (1/4), finest 1/32
    coarse = lattice_search(_bowl_with_a_narrow_well(lat, []), lat, ["a"], [0], model_start=True).results[0]
    calls = []
    dense = lattice_search(_bowl_with_a_narrow_well(lat, calls), lat, ["a"], [0], model_start=True,
                           dense_start={"a": 2})
    res = dense.results[0]
    assert coarse.value > -0.01 and np.allclose(lat.coords(coarse.index), 0.5, atol=0.07)
    assert res.value < -0.15 and np.allclose(lat.coords(res.index), (0.6875, 0.5), atol=1 / 32)
    assert res.converged and dense.unique_points >= 17 * 17
    # after the coarse grid, the dense lattice comes one row (first index) per call
    rows = [c for c in calls[1:] if c and all(p[0] % 2 == 0 and p[1] % 2 == 0 for p in c)][:17]
    assert [len({p[0] for p in c}) for c in rows] == [1] * 17


def test_a_dense_start_only_changes_its_own_group():
    lat = Lattice((0.0, 0.0), (1.0, 1.0), (5, 5), 3)
    minima = np.array([[0.53, 0.31], [0.2, 0.77]])
    base = lattice_search(_bowls(minima, lat, []), lat, ["a", "b"], [0, 1], model_start=True, jump=False)
    mixed = lattice_search(_bowls(minima, lat, []), lat, ["a", "b"], [0, 1], model_start=True, jump=False,
                           dense_start={"b": 2})
    assert mixed.results[0].index == base.results[0].index and mixed.results[0].polls == base.results[0].polls
    assert mixed.results[1].index == base.results[1].index and mixed.results[1].polls > base.results[1].polls


# ------------------------------------------------------------------ the memo and the search state
def _table(values, calls):
    """``evaluate`` reading ``values[(point, group)]``; logs each call's requests."""
    def evaluate(requests):
        calls.append({p: set(gs) for p, gs in requests.items()})
        return {(p, g): np.asarray(values[(p, g)], float) for p, gs in requests.items() for g in gs}

    return evaluate


def test_memo_evaluates_each_pair_once_and_splits_the_cost_between_askers():
    p, q, r = (0, 0), (1, 0), (0, 1)
    values = {(p, "a"): [3.0, 4.0], (q, "a"): [1.0, 2.0], (p, "b"): [5.0], (r, "b"): [6.0]}
    calls = []
    memo = Memo(_table(values, calls))
    s1, s2, s3 = Search("a", 0, ftol=0.0), Search("a", 1, ftol=0.0), Search("b", 0, ftol=0.0)
    assert memo.evaluate({s1: [p, q], s2: [p], s3: [p]}) == 2
    assert calls == [{p: {"a", "b"}, q: {"a"}}]
    # p was asked by all three: a third each; q by s1 alone
    assert (s1.evaluations, s2.evaluations, s3.evaluations) == pytest.approx((4 / 3, 1 / 3, 1 / 3))
    assert s1.seconds == pytest.approx(4 * s2.seconds) and s2.seconds == pytest.approx(s3.seconds)
    # only the missing pair (r, b) is evaluated; s1's known value costs it nothing
    assert memo.evaluate({s1: [p], s3: [p, r]}) == 1
    assert calls[1] == {r: {"b"}} and s3.evaluations == pytest.approx(4 / 3) and s1.evaluations == pytest.approx(4 / 3)
    assert memo.evaluate({s1: [p, q], s2: [q]}) == 0 and len(calls) == 2
    assert memo.value(s2, p) == 4.0 and memo.value(s3, r) == 6.0
    assert np.isnan(memo.known(s3, q)) and memo.known(s1, q) == 1.0
    with pytest.raises(KeyError):
        memo.value(s3, q)
    assert memo.unique_points == 3 and len(memo) == 4 and set(memo) == set(values)


def test_memo_keeps_extra_groups_and_rejects_missing_or_nan_values():
    s = Search("a", 0, ftol=0.0)
    memo = Memo(lambda req: {(p, g): np.array([1.0]) for p in req for g in ("a", "b")})
    memo.evaluate({s: [(0,)]})
    assert ((0,), "b") in memo  # evaluated on the way: memoised too
    with pytest.raises(ValueError, match=r"no value for point \(0,\), group 'a'"):
        Memo(lambda req: {}).evaluate({s: [(0,)]})
    with pytest.raises(ValueError, match="NaN"):
        Memo(lambda req: {((0,), "a"): np.array([np.nan])}).evaluate({s: [(0,)]})


def test_best_on_lattice_takes_the_best_memoised_point_of_its_group_on_its_lattice():
    values = {((0, 0), "a"): [5.0], ((1, 1), "a"): [0.0], ((2, 0), "a"): [3.0], ((0, 2), "a"): [3.0],
              ((4, 2), "a"): [4.0], ((2, 2), "b"): [-9.0]}
    memo = Memo(_table(values, []))
    s = Search("a", 0, ftol=0.0, centre=(0, 0), step=2)
    other = Search("b", 0, ftol=0.0)
    memo.evaluate({s: [p for p, g in values if g == "a"], other: [(2, 2)]})
    # (1, 1) is off the step-2 lattice, (2, 2) belongs to another group; of the equal (2, 0) and (0, 2)
    # the first memoised wins
    assert memo.best_on_lattice(s) == (2, 0)
    assert memo.best_on_lattice(Search("a", 0, ftol=0.0, centre=(0, 0), step=1)) == (1, 1)
    assert memo.best_on_lattice(Search("a", 0, ftol=0.5, centre=(0, 0), step=2)) == (0, 0)  # 3 < 5 - 2.5 fails


def test_search_moves_halves_completes_and_resumes():
    lat = Lattice((0.0, 0.0), (1.0, 1.0), (3, 3), 1)  # indices 0..4 per axis
    f = {(2, 2): 1.0, (1, 2): 2.0, (3, 2): 3.0, (2, 1): 2.5, (2, 3): 4.0, (1, 1): 0.5, (3, 3): 9.0}
    memo = Memo(lambda req: {(p, g): np.array([f[p]]) for p, gs in req.items() for g in gs})
    s = Search("a", 0, ftol=0.0, polish=True, centre=(2, 2))
    s.begin(1)
    assert (s.phase, s.step, s.final_step, s.converged) == (COMPASS, 1, 1, False)
    poll = s.poll_points(lat, memo)
    assert poll == [(1, 2), (3, 2), (2, 1), (2, 3)]
    memo.evaluate({s: [s.centre] + poll})
    s.take_poll(poll, memo)  # nothing better: the step halves below min_step -> converged, completion next
    assert (s.phase, s.step, s.final_step, s.converged, s.last_stencil) == (COMPLETION, 0, 1, True, poll)
    corners = s.poll_points(lat, memo)
    assert corners == [(1, 1), (3, 3)]  # downhill along both axes, and the opposite corner
    memo.evaluate({s: corners})
    s.take_poll(corners, memo)  # a better corner: a tilted valley, resume the compass at the final step
    assert (s.centre, s.phase, s.step, s.converged) == ((1, 1), COMPASS, 1, False)
    assert s.polls == 6 and s.rounds == 2
    done = Search("a", 0, ftol=0.0, min_step=4)
    done.begin(2)
    assert (done.phase, done.converged, done.active) == (DONE, True, False)


def test_search_options_check_their_values():
    with pytest.raises(ValueError, match="powers of 2"):
        SearchOptions(min_step={"a": 3})
    with pytest.raises(ValueError, match="dense_start values must be powers of 2"):
        SearchOptions(dense_start={"a": 3})
    with pytest.raises(ValueError, match="not be below their group's min_step"):
        SearchOptions(dense_start={"a": 1}, min_step={"a": 2})
    with pytest.raises(ValueError, match="must be below the coarse step 2"):
        lattice_search(_bowls([[0.5]], Lattice((0.0,), (1.0,), (3,), 1), []), Lattice((0.0,), (1.0,), (3,), 1),
                       ["a"], [0], dense_start={"a": 2})
    with pytest.raises(ValueError, match="ftol must be >= 0"):
        SearchOptions(ftol={"a": 1e-6}).searches(["a", "b"], [0, 0])
    with pytest.raises(ValueError, match="equal length"):
        SearchOptions().searches(["a", "b"], [0])
    a, b = SearchOptions(ftol={"a": 0.1, "b": 0.2}, min_step={"b": 2}, polish={"b"}).searches(["a", "b"], [1, 0])
    assert (a.group, a.column, a.ftol, a.min_step, a.polish) == ("a", 1, 0.1, 1, False)
    assert (b.ftol, b.min_step, b.polish) == (0.2, 2, True)
    with pytest.raises(TypeError):
        lattice_search(lambda r: {}, Lattice((0.0,), (1.0,), (3,), 1), ["a"], [0], tolerance=1.0)
