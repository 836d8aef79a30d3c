"""The batched learner (gpstudy.learning) and its shared lattice search (gpstudy.search).

Oracles: analytic bowls for the search; direct gpcore evaluations (profiled
likelihood, GaussianProcess.predict on the world directions) for the objectives
at the reported optima; the Fisher information of the Gaussian model for how
close MLE must come to the hyperparameters that generated the data.
"""

import json

import numpy as np
import pytest
from threadpoolctl import threadpool_limits

from gpcore import kernels, sphere
from gpcore.equirect import EquirectLookup, pixel_directions
from gpcore.likelihood import profiled_log_likelihood
from gpcore.metrics import rmse
from gpcore.regression import GaussianProcess
from gpstudy.datasets import Datasets, eval_grid, load_sample_sets
from gpstudy.evaluator import SharedEvaluator
from gpstudy.grids import grid_evaluate, parabolic_minimum, support_profile
from gpstudy.learning import check_records, learn, parameter_flags
from gpstudy.search import Lattice, lattice_search


@pytest.fixture(autouse=True)
def _one_blas_thread():
    """Small factorisations: a multi-threaded BLAS only adds overhead (and, on a loaded machine,
    spin-waiting that made an n = 200 Cholesky 1000x slower here). Results do not depend on it."""
    with threadpool_limits(1):
        yield


# ------------------------------------------------------------------ the lattice search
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


# ------------------------------------------------------------------ data for the learner
def _scene_map(h=32, w=64):
    """A smooth map with a bright lobe: f(d) = 1 + 0.6 z + 4 exp(8 (d.s - 1))."""
    d = pixel_directions(h, w)
    s = np.array([0.6, 0.0, 0.8])
    return 1.0 + 0.6 * d[..., 2] + 4.0 * np.exp(8.0 * (d @ s - 1.0))


def _datasets(n=120, rotations=(0, 1), seed=11, res=None):
    X = sphere.fibonacci_sphere(n)
    maps = {"lobe": _scene_map(), "tilt": 2.0 + np.roll(_scene_map(), 20, axis=1) ** 0.5}
    P, w = eval_grid(res or {"width": 32, "height": 16})
    T, R, labels, ref = [], [], [], []
    for name, m in maps.items():
        lk = EquirectLookup(m)
        for r in rotations:
            dirs, rot = sphere.rotated_fibonacci_set(n, seed, r)
            T.append(lk(dirs))
            R.append(rot)
            labels.append((name, r))
            ref.append(lk(P))
    return Datasets(X, np.column_stack(T), np.stack(R), labels, P, np.column_stack(ref), w), maps


@pytest.fixture(scope="module")
def small():
    data, maps = _datasets()
    ev = SharedEvaluator("kp0", data, mean="gls")
    res = learn(ev, bounds=(0.1, 3.0), noise_ratio_bounds=(1e-3, 2.0), grid=4, levels=3)
    return data, ev, res


def test_one_factorisation_per_point_serves_every_dataset(small):
    data, ev, res = small
    D = data.targets.shape[1]
    assert len(res.records) == 2 * D
    assert ev.factorizations <= res.meta["unique_points"] + sum(1 for p in res.points.values() if p.rmse is not None)
    # the batched values equal a dataset-by-dataset evaluation at some memoised points
    for key in list(res.points)[:3]:
        pv = res.points[key]
        k = kernels.make("kp0", ls=pv.v)
        for d in range(D):
            X_world = data.X @ data.rotations[d].T
            ref = profiled_log_likelihood(k, pv.noise_ratio, X_world, data.targets[:, d], mean="gls")
            assert pv.ll[d] == pytest.approx(ref, rel=1e-10)


def test_objectives_match_direct_gpcore_evaluations_at_the_optima(small):
    data, ev, res = small
    for rec in res.records:
        d = data.labels.index((rec["scene"], rec["r"]))
        k = kernels.make("kp0", ls=rec["value"])
        X_world = data.X @ data.rotations[d].T
        ll = profiled_log_likelihood(k, rec["noise_ratio"], X_world, data.targets[:, d], mean="gls")
        assert rec["log_likelihood"] == pytest.approx(ll, rel=1e-10)
        if rec["criterion"] == "mle":
            assert rec["objective"] == pytest.approx(ll, rel=1e-10)
        else:
            gp = GaussianProcess(k, rec["noise_ratio"], mean="gls").fit(X_world, data.targets[:, d])
            pred = gp.predict(data.eval_dirs)  # world pixel directions: no frame change here
            assert rec["objective"] == pytest.approx(rmse(pred, data.reference[:, d]), rel=1e-9)
            assert rec["rmse_sa"] == pytest.approx(rmse(pred, data.reference[:, d], data.weights), rel=1e-9)
        assert rec["converged"] and rec["evaluations"] > 0 and rec["seconds"] >= 0
        assert rec["relative_jitter"] <= rec["max_relative_jitter_near"]


def test_rmse_optimum_is_no_worse_than_the_mle_point_for_rmse(small):
    """Each RMSE optimum beats every memoised point of its dataset up to the lattice's local scope."""
    data, ev, res = small
    for rec in res.records:
        if rec["criterion"] != "rmse":
            continue
        d = data.labels.index((rec["scene"], rec["r"]))
        evaluated = [p.rmse[d] for p in res.points.values() if p.rmse is not None]
        assert rec["objective"] <= min(evaluated) + 1e-12


# ------------------------------------------------------------------ recovery of known hyperparameters
def _fisher_std(X, ls, sn):
    """Cramer-Rao standard deviations of (ln ls, ln sn') for a GP sf2 (ks(ls) + sn'^2 I), sf2 free."""
    r2 = sphere.chordal_distances(X) ** 2
    K = np.exp(-0.5 * r2 / ls**2)
    Q = K + sn**2 * np.eye(len(X))
    dQ = [K * r2 / ls**2, 2 * sn**2 * np.eye(len(X)), Q]  # d/d ln ls, d/d ln sn', d/d ln sf2
    Qi = np.linalg.inv(Q)
    A = [Qi @ d for d in dQ]
    info = np.array([[0.5 * np.trace(a @ b) for b in A] for a in A])
    return np.sqrt(np.diag(np.linalg.inv(info))[:2])


def test_mle_recovers_known_hyperparameters_with_a_tolerance_shrinking_with_n():
    # on the sphere (a fixed domain) the information about ls saturates once the samples are much
    # denser than ls (infill asymptotics): ls = 0.25 between n = 200 and 800 is still in the shrinking range
    ls, sn, draws = 0.25, 0.3, 6
    tols = []
    for n in (200, 800):
        X = sphere.fibonacci_sphere(n)
        k = kernels.make("ks", ls=ls)
        L = np.linalg.cholesky(k.gram(X) + sn**2 * np.eye(n))
        T = 3.0 + 2.0 * L @ np.random.default_rng(n).standard_normal((n, draws))
        data = Datasets(X, T, np.repeat(np.eye(3)[None], draws, 0), [("gp", i) for i in range(draws)])
        res = learn(SharedEvaluator("ks", data), criteria=("mle",), bounds=(0.05, 1.5),
                    noise_ratio_bounds=(0.03, 2.0), grid=5, levels=3)
        step = np.array(res.meta["final_step_ln"]["mle"])
        std = _fisher_std(X, ls, sn)
        tol = 4.0 * std + step / 2
        tols.append(tol)
        for rec in res.records:
            err = np.abs(np.log([rec["value"] / ls, rec["noise_ratio"] / sn]))
            assert np.all(err <= tol), (n, rec["value"], rec["noise_ratio"], tol)
            assert not rec["flagged"]
    assert np.all(tols[1] < 0.7 * tols[0])  # the tolerance shrinks with n (about 1/sqrt(n))


# ------------------------------------------------------------------ bounds and the white-noise limit
def test_optimum_on_a_bound_is_flagged():
    n, ls, sn = 200, 0.8, 0.05
    X = sphere.fibonacci_sphere(n)
    L = np.linalg.cholesky(kernels.make("ks", ls=ls).gram(X) + sn**2 * np.eye(n))
    T = L @ np.random.default_rng(1).standard_normal((n, 2))
    data = Datasets(X, T, np.repeat(np.eye(3)[None], 2, 0), [("gp", 0), ("gp", 1)])
    # the box stops well below the true ls and above the true noise ratio
    res = learn(SharedEvaluator("ks", data), criteria=("mle",), bounds=(0.05, 0.25),
                noise_ratio_bounds=(0.2, 1.0), grid=3, levels=2)
    for rec in res.records:
        assert rec["at_upper"]["ls"] and rec["at_lower"]["noise_ratio"] and rec["flagged"]
        assert rec["value"] == pytest.approx(0.25) and rec["noise_ratio"] == pytest.approx(0.2)


def test_parameter_flags_keep_an_interior_length_scale_when_the_noise_ratio_hits_its_bound():
    rec = {"param": "ls", "white_noise": False, "converged": True, "at_lower": {"ls": False, "noise_ratio": True},
           "at_upper": {"ls": False, "noise_ratio": False}, "flat": {"ls": False, "noise_ratio": True}}
    assert parameter_flags(rec) == (False, True)
    assert parameter_flags(dict(rec, white_noise=True)) == (True, True)
    assert parameter_flags(dict(rec, converged=False)) == (True, True)
    assert parameter_flags(dict(rec, flat={"ls": True, "noise_ratio": False},
                                at_lower={"ls": False, "noise_ratio": False})) == (True, False)


def test_white_noise_data_runs_to_the_ls_bound_and_is_flagged():
    """IID data: eq 25 is maximal (and flat in sn') as K -> I; a bound, not a learned value."""
    n = 300
    X = sphere.fibonacci_sphere(n)
    T = np.random.default_rng(5).standard_normal((n, 2))
    data = Datasets(X, T, np.repeat(np.eye(3)[None], 2, 0), [("noise", 0), ("noise", 1)])
    res = learn(SharedEvaluator("ks", data), criteria=("mle",), bounds=(0.005, 2.0), grid=5, levels=3)
    for rec in res.records:
        assert rec["flagged"] and rec["white_noise"] and abs(rec["white_noise_gain"]) < 3.0
        # either at the K -> I limit itself, or at a chance interior optimum no better than it
        assert rec["at_lower"]["ls"] or rec["flat"]["noise_ratio"] or rec["white_noise_gain"] > 0


# ------------------------------------------------------------------ files and validation
def test_load_sample_sets_checks_the_shared_base_frame(tmp_path):
    n, paths = 50, []
    for r in range(2):
        dirs, rot = sphere.rotated_fibonacci_set(n, 3, r)
        p = tmp_path / f"N{n}_r{r}.npz"
        np.savez(p, scene="s", dirs=dirs, values=1.0 + dirs[:, 0] ** 2, rotation=rot, n=n, r=r, seed=3)
        paths.append(p)
    maps = {"s": _scene_map()}
    data = load_sample_sets(paths, maps, {"width": 16, "height": 8})
    assert data.targets.shape == (n, 2) and data.reference.shape == (128, 2)
    assert np.array_equal(data.X, sphere.fibonacci_sphere(n))
    bad = tmp_path / "bad.npz"
    np.savez(bad, scene="s", dirs=sphere.fibonacci_sphere(n), values=np.ones(n), rotation=rot, n=n, r=1, seed=3)
    with pytest.raises(ValueError, match="bad.npz.*not the Fibonacci set rotated"):
        load_sample_sets([paths[0], bad])


def test_constant_dataset_is_rejected_by_name():
    X = sphere.fibonacci_sphere(30)
    with pytest.raises(ValueError, match=r"\('flat', 0\).*constant"):
        Datasets(X, np.ones((30, 1)), np.eye(3)[None], [("flat", 0)])


def test_check_records_rejects_missing_and_non_finite(small):
    _, _, res = small
    good = json.loads(json.dumps(res.records))
    assert check_records(good, "x.json") is good
    rec = dict(good[0])
    del rec["noise_ratio"]
    with pytest.raises(ValueError, match=r"x.json: record 0 .*lacks field\(s\) \['noise_ratio'\]"):
        check_records([rec], "x.json")
    rec = dict(good[1], value=float("nan"))
    with pytest.raises(ValueError, match="field 'value' must be a finite number"):
        check_records([good[0], rec], "x.json")
    with pytest.raises(ValueError, match="no learning records"):
        check_records([], "x.json")


# ------------------------------------------------------------------ grids and the support profile
def test_grid_and_uncached_cross_distances_match_the_learner(small):
    data, ev, res = small
    key, pv = next((k, p) for k, p in res.points.items() if p.rmse is not None)
    g = grid_evaluate(SharedEvaluator("kp0", data, cache_bytes=0), [pv.v], [pv.noise_ratio])
    assert np.allclose(g["ll"][0, 0], pv.ll, rtol=1e-12, atol=0)
    assert np.allclose(g["rmse"][0, 0], pv.rmse, rtol=1e-12, atol=0)
    assert np.allclose(g["rmse_sa"][0, 0], pv.rmse_sa, rtol=1e-12, atol=0)


def test_parabolic_minimum_is_exact_for_a_parabola_and_stays_at_the_ends():
    x = np.linspace(-1.0, 1.0, 9)
    y = np.stack([(x - 0.31) ** 2 + 2.0, (x - 3.0) ** 2, (x + 0.02) ** 2], axis=1)
    xm, ym = parabolic_minimum(x, y)
    assert xm[0] == pytest.approx(0.31, abs=1e-12) and ym[0] == pytest.approx(2.0, abs=1e-12)
    assert xm[1] == 1.0 and ym[1] == pytest.approx(4.0)  # minimum beyond the grid: the end sample
    assert xm[2] == pytest.approx(-0.02, abs=1e-12)


def test_support_profile_best_values_bound_the_grid(small):
    data, _, _ = small
    ev = SharedEvaluator("kp0", data)
    s = np.exp(np.linspace(np.log(0.01), np.log(1.0), 7))
    prof = support_profile(ev, [0.4, 0.9], s)
    D = data.targets.shape[1]
    assert prof["mle_best"].shape == (2, D) and prof["rmse_noise_ratio"].shape == (2, D)
    assert np.all(prof["mle_best"] >= prof["ll"].max(axis=1) - 1e-9)
    assert np.all(prof["rmse_best"] <= prof["rmse"].min(axis=1) + 1e-12)
    assert np.all((prof["mle_noise_ratio"] >= s[0] / 1.5) & (prof["mle_noise_ratio"] <= s[-1] * 1.5))
    with pytest.raises(ValueError, match="log-spaced"):
        support_profile(ev, [0.4], [0.01, 0.02, 0.5])


# ------------------------------------------------------------------ the smoke workflow
LEARNING_OUTPUTS = [
    "reports/table2.csv", "reports/table2.md", "reports/table2.tex", "reports/table2_scenes.csv",
    "reports/table2_scenes.md", "reports/eq36.csv", "reports/eq36.md", "reports/eq36.png", "reports/eq36.pdf",
    "reports/table3.csv", "reports/table3.md", "reports/table3.tex", "reports/table3_support.png",
    "reports/figure4.png", "reports/figure4.pdf", "reports/figure5.png", "reports/figure5.pdf",
    "reports/figure5_rmse.csv", "reports/figure5_rmse.md", "reports/claims_learning.csv",
]


@pytest.mark.workflow
def test_smoke_workflow_produces_every_learning_output(tmp_path):
    import subprocess
    import sys
    from pathlib import Path

    import pandas as pd

    from gpreport.claims import read_claims

    root = Path(__file__).resolve().parent.parent
    res = subprocess.run(
        [sys.executable, "-m", "snakemake", "--snakefile", str(root / "Snakefile"), "--configfile",
         str(root / "config.smoke.yaml"), "--cores", "2", "--directory", str(tmp_path)] + LEARNING_OUTPUTS,
        capture_output=True, text=True, timeout=900)
    assert res.returncode == 0, res.stderr[-5000:]
    for out in LEARNING_OUTPUTS:
        assert (tmp_path / out).stat().st_size > 0, out
    for rule in ("learn", "support_profile", "figure4_grid", "reconstruct", "table2", "table3", "figure5"):
        assert list((tmp_path / "results/benchmarks" / rule).glob("*.tsv")), rule
    claims = read_claims([tmp_path / "reports/claims_learning.csv"])
    assert {"eq36.a", "eq36.b", "figure5.ranking", "sg_near_1.5", "table3.kgd.sg"} <= set(claims["claim"])
    t2 = pd.read_csv(tmp_path / "reports/table2.csv")
    assert len(t2) == 4 * 2 * 2  # kernels x N x criteria of the smoke config
    # the table script refuses a result file with a non-finite entry, naming file and field
    bad = tmp_path / "results/learning/kgd/N100.json"
    obj = json.loads(bad.read_text())
    obj["records"][3]["noise_ratio"] = float("nan")
    bad.write_text(json.dumps(obj))
    res = subprocess.run(
        [sys.executable, "-m", "snakemake", "--snakefile", str(root / "Snakefile"), "--configfile",
         str(root / "config.smoke.yaml"), "--cores", "1", "--directory", str(tmp_path), "--forcerun", "table2",
         "reports/table2.csv"], capture_output=True, text=True, timeout=300)
    assert res.returncode != 0
    log = (tmp_path / "logs/table2/table2.log").read_text()
    assert "kgd/N100.json: record 3" in log and "'noise_ratio' must be a finite number" in log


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


def test_tridiagonal_rows_equal_one_cholesky_per_point(monkeypatch):
    data, _ = _datasets()
    pts = [(0.7, s) for s in (1e-3, 0.01, 0.1, 0.5, 1.0, 2.0)]
    chol = SharedEvaluator("kp1", data, tridiagonal_min_points=100)
    tri = SharedEvaluator("kp1", data, tridiagonal_min_points=6)
    a, b = chol.evaluate(pts, [True] * 6), tri.evaluate(pts, [True] * 6)
    assert (chol.factorizations, chol.tridiagonal_forms) == (6, 0)
    assert (tri.factorizations, tri.tridiagonal_forms, tri.shift_factors) == (0, 1, 6)
    for p, q in zip(a, b):
        np.testing.assert_allclose(q.ll, p.ll, rtol=1e-11)
        np.testing.assert_allclose(q.rmse, p.rmse, rtol=1e-9)
        np.testing.assert_allclose(q.rmse_sa, p.rmse_sa, rtol=1e-9)
    # a shift the tridiagonal factor rejects is factored by the guarded Cholesky, and counted
    from gpcore import linalg

    def refuse(self, shift):
        raise linalg.CholeskyError("refused")

    monkeypatch.setattr(linalg.ShiftedTridiagonal, "factor", refuse)
    fb = SharedEvaluator("kp1", data, tridiagonal_min_points=6)
    c = fb.evaluate(pts, [False] * 6)
    assert (fb.tridiagonal_fallbacks, fb.factorizations) == (6, 6)
    np.testing.assert_allclose([p.ll for p in c], [p.ll for p in a], rtol=1e-12)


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


def test_figure4_axes_hold_both_optima_inside_the_bounds():
    from gpstudy.grids import grid_around

    recs = [{"param": "ls", "value": 1.0637, "noise_ratio": 1e-3}, {"param": "ls", "value": 0.21, "noise_ratio": 0.09}]
    bounds = {"ls": (0.02, 4.0), "noise_ratio": (1e-3, 3.0)}
    v, s = grid_around(recs, bounds, 21)
    for axis, key, (lo, hi) in ((v, "value", bounds["ls"]), (s, "noise_ratio", bounds["noise_ratio"])):
        assert np.all(np.diff(axis) > 0) and lo * (1 - 1e-12) <= axis[0] and axis[-1] <= hi * (1 + 1e-12)
        for r in recs:
            assert np.min(np.abs(np.log(axis) - np.log(r[key]))) < 1e-12  # each optimum is a grid line
        assert 21 <= len(axis) <= 23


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
