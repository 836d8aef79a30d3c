"""The batched learner (gpstudy.learning, gpstudy.refinement), its evaluator and the product grids.

Oracles: direct gpcore
evaluations (profiled likelihood, GaussianProcess.predict on the world
directions) for the objectives at the reported optima; the Fisher information of the Gaussian model for how
close MLE must come to the hyperparameters that generated the data.
"""

import json

import numpy as np
import pytest
import yaml
from threadpoolctl import threadpool_limits

from gpcore import kernels, sphere
from gpcore.equirect import EquirectLookup, pixel_directions
from gpcore.likelihood import profiled_log_likelihood
from gpcore.metrics import clamped_rmse, log_rmse, rmse, scene_scales
from gpcore.regression import GaussianProcess
from gpstudy.datasets import Datasets, eval_grid, load_sample_sets
from gpstudy.evaluator import SharedEvaluator
from gpstudy.grids import parabolic_minimum, scan_support_profile
from gpstudy.learning import CRITERIA, LearningSettings, Scan, check_records, learn, rmse_optimum, scan
from gpstudy.refinement import NEAR_OPTIMAL_NATS, near_optimal_set, refine_mle


@pytest.fixture(autouse=True)
def _one_blas_thread():
    """Small factorisations: a multi-threaded BLAS only adds overhead (and, on a loaded machine,
    spin-waiting that made an n = 200 Cholesky 1000x slower here). Results do not depend on it."""
    with threadpool_limits(1):
        yield


# ------------------------------------------------------------------ data for the learner
def _scene_map(h=32, w=64):
    """A smooth map with a bright lobe: f(d) = 1 + 0.6 z + 4 exp(8 (d.s - 1))."""
    d = pixel_directions(h, w)
    s = np.array([0.6, 0.0, 0.8])
    return 1.0 + 0.6 * d[..., 2] + 4.0 * np.exp(8.0 * (d @ s - 1.0))


def _datasets(n=120, rotations=(0, 1), seed=11, res=None, clamp_quantile=0.999):
    X = sphere.fibonacci_sphere(n)
    maps = {"lobe": _scene_map(), "tilt": 2.0 + np.roll(_scene_map(), 20, axis=1) ** 0.5}
    P, w = eval_grid(res or {"width": 32, "height": 16})
    T, R, labels, ref, scales = [], [], [], [], []
    for name, m in maps.items():
        lk = EquirectLookup(m)
        for r in rotations:
            dirs, rot = sphere.rotated_fibonacci_set(n, seed, r)
            T.append(lk(dirs))
            R.append(rot)
            labels.append((name, r))
            ref.append(lk(P))
            scales.append(scene_scales(m, clamp_quantile))
    clamp, floor = (np.array([getattr(sc, f) for sc in scales]) for f in ("clamp", "log_floor"))
    return Datasets(X, np.column_stack(T), np.stack(R), labels, P, np.column_stack(ref), w, clamp, floor), maps


@pytest.fixture(scope="module")
def small():
    data, maps = _datasets(clamp_quantile=0.95)  # a clamp that bites on the lobe: rmse_clamped is its own criterion
    ev = SharedEvaluator("kp0", data, mean="gls")
    res = learn(ev, SMALL)
    return data, ev, res


SMALL = LearningSettings(bounds=(0.1, 3.0), noise_ratio_bounds=(1e-3, 2.0), points=9, noise_ratios=9, rmse_points=5)
#: the kernel's own bounds
SMALL_BOX = LearningSettings(noise_ratio_bounds=(1e-3, 2.0), points=9, noise_ratios=9, rmse_points=5)


def test_one_factorisation_per_point_serves_every_dataset(small):
    data, ev, res = small
    D = data.targets.shape[1]
    assert len(res.records) == len(CRITERIA) * D
    assert {r["criterion"] for r in res.records} == {"mle", "rmse", "rmse_clamped"}
    assert ev.band_forms == SMALL.points and ev.shift_factors == SMALL.points * SMALL.noise_ratios
    assert ev.factorizations == res.meta["refine_points"] and ev.rmse_passes == SMALL.rmse_points
    # the batched scan values equal a dataset-by-dataset evaluation
    sc = res.scan
    for i, j in ((0, 0), (4, 3), (8, 8)):
        k = kernels.make("kp0", ls=sc.values[i])
        for d in range(D):
            X_world = data.X @ data.rotations[d].T
            ref = profiled_log_likelihood(k, sc.noise_ratios[j], X_world, data.targets[:, d], mean="gls")
            assert sc.ll[i, j, d] == pytest.approx(ref, rel=1e-10)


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
            assert rec["objective"] >= res.scan.ll[:, :, d].max()  # never below the scan's best point
        else:
            gp = GaussianProcess(k, rec["noise_ratio"], mean="gls").fit(X_world, data.targets[:, d])
            pred = gp.predict(data.eval_dirs)  # world pixel directions: no frame change here
            y = data.reference[:, d]
            direct = {"rmse": rmse(pred, y), "rmse_sa": rmse(pred, y, data.weights),
                      "rmse_clamped": clamped_rmse(pred, y, data.clamp[d]),
                      "rmse_log": log_rmse(pred, y, data.log_floor[d])}
            for field, value in direct.items():
                assert rec[field] == pytest.approx(value, rel=1e-9), field
            assert rec["objective"] == rec[rec["criterion"]]


def test_rmse_optimum_is_the_best_point_of_its_lattice_and_inside_its_near_optimal_set(small):
    data, ev, res = small
    sc = res.scan
    for rec in res.records:
        if rec["criterion"] == "mle":  # its interval holds the optimum and every scan point within half a nat
            d = data.labels.index((rec["scene"], rec["r"]))
            i, j = np.nonzero(sc.ll[:, :, d] >= rec["log_likelihood"] - NEAR_OPTIMAL_NATS)
            for key, x in (("ls", np.append(sc.values[i], rec["value"])),
                           ("noise_ratio", np.append(sc.noise_ratios[j], rec["noise_ratio"]))):
                lo, hi = rec["near_optimal"][key]
                assert lo * (1 - 1e-12) <= x.min() and x.max() <= hi * (1 + 1e-12), key
            assert rec["near_optimal_points"] >= 1
            continue
        d = data.labels.index((rec["scene"], rec["r"]))
        R = sc.rmse[rec["criterion"]][:, :, d]
        assert rec["objective"] == R.min()
        near = R <= R.min() * (1 + SMALL.near_optimal_rtol)
        assert rec["near_optimal_points"] == near.sum() >= 1
        v, s = sc.values[sc.rmse_rows], sc.noise_ratios[sc.rmse_cols]
        assert rec["near_optimal"]["ls"] == [v[near.any(1)].min(), v[near.any(1)].max()]
        assert rec["near_optimal"]["noise_ratio"] == [s[near.any(0)].min(), s[near.any(0)].max()]
        lo, hi = rec["near_optimal"]["ls"]
        assert lo <= rec["value"] <= hi


def test_evaluator_gives_every_rmse_of_one_prediction_as_gpcore_metrics_does():
    """The four RMSEs at a point equal gpcore.metrics on GaussianProcess.predict; at q = 0.9 the clamp bites."""
    data, maps = _datasets(n=80, clamp_quantile=0.9)
    assert np.allclose(data.clamp, [scene_scales(maps[s], 0.9).clamp for s, _ in data.labels], rtol=0, atol=0)
    ev = SharedEvaluator("kp0", data, cache_bytes=0)
    points = [(0.5, 0.01), (0.5, 0.3), (1.2, 0.05)]
    for pv in ev.evaluate(points, [True, True, True]):
        for d in range(data.targets.shape[1]):
            X_world = data.X @ data.rotations[d].T
            gp = GaussianProcess(kernels.make("kp0", ls=pv.v), pv.noise_ratio, mean="gls")
            f, y = gp.fit(X_world, data.targets[:, d]).predict(data.eval_dirs), data.reference[:, d]
            assert pv.rmse[d] == pytest.approx(rmse(f, y), rel=1e-9)
            assert pv.rmse_sa[d] == pytest.approx(rmse(f, y, data.weights), rel=1e-9)
            assert pv.rmse_clamped[d] == pytest.approx(clamped_rmse(f, y, data.clamp[d]), rel=1e-9)
            assert pv.rmse_log[d] == pytest.approx(log_rmse(f, y, data.log_floor[d]), rel=1e-9)
        assert np.all(pv.rmse_clamped <= pv.rmse)  # min(., c) is 1-Lipschitz
        assert np.any(pv.rmse_clamped < 0.9 * pv.rmse)  # the clamp bites on the bright lobe
    assert ev.rmse_passes == 2  # one per value of v: the metrics share each prediction
    # without RMSE data the evaluator refuses to give them
    bare = Datasets(data.X, data.targets, data.rotations, data.labels)
    with pytest.raises(ValueError, match="RMSE asked"):
        SharedEvaluator("kp0", bare).evaluate(points[:1], [True])


def test_the_pass_rmses_are_those_of_gpcore_metrics_on_tiled_references_bit_for_bit():
    """The pass broadcasts the references over the noise ratios' copies instead of tiling them: the same
    operations, so the same bits as gpcore.metrics on the tiled matrices; a NaN floor gives NaN there."""
    import dataclasses

    from gpcore.metrics import clamped_values, log_values, rmse_where_defined

    data, _ = _datasets(n=80, rotations=(0, 1, 2), clamp_quantile=0.9, res={"width": 128, "height": 64})  # 8192 px
    data = dataclasses.replace(data, log_floor=np.where(np.arange(len(data.labels)) == 1, np.nan, data.log_floor))
    ev = SharedEvaluator("ks", data)
    rng = np.random.default_rng(3)
    for members, copies in (([0, 1, 2, 3, 4, 5], 1), ([1, 4], 5), ([0, 2, 5], 3)):
        pred = np.tile(data.reference[:, members], copies) * rng.uniform(0.5, 1.5, (len(data.reference),
                                                                                  copies * len(members)))
        pred[:7] = -0.1  # below 0: the log RMSE's max(., 0) bites
        got = ev._prediction_errors(pred, members, copies)
        ref = np.tile(data.reference[:, members], copies)
        clamp, floor = np.tile(data.clamp[members], copies), np.tile(data.log_floor[members], copies)
        expected = {"rmse": rmse(pred, ref), "rmse_sa": rmse(pred, ref, data.weights),
                    "rmse_clamped": rmse(clamped_values(pred, clamp), clamped_values(ref, clamp)),
                    "rmse_log": rmse_where_defined(log_values(pred, floor), log_values(ref, floor))}
        for f, values in expected.items():
            assert np.array_equal(got[f], values, equal_nan=True), f
        assert np.isnan(got["rmse_log"]).sum() == copies * (1 in members)
    bad = np.tile(data.reference[:, :2], 2)
    bad[3, 1] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        ev._prediction_errors(bad, [0, 1], 2)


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
        settings = LearningSettings(criteria=("mle",), bounds=(0.05, 1.5), noise_ratio_bounds=(0.03, 2.0),
                                    points=17, noise_ratios=17, rmse_points=3)
        res = learn(SharedEvaluator("ks", data), settings)
        step = np.log([1.5 / 0.05, 2.0 / 0.03]) / 16 / 8  # a refined optimum: far below a scan step
        std = _fisher_std(X, ls, sn)
        tol = 4.0 * std + step / 2
        tols.append(tol)
        for rec in res.records:
            err = np.abs(np.log([rec["value"] / ls, rec["noise_ratio"] / sn]))
            assert np.all(err <= tol), (n, rec["value"], rec["noise_ratio"], tol)
            assert rec["status"] == {"ls": "interior", "noise_ratio": "interior"} and not rec["white_noise"]
    assert np.all(tols[1] < 0.7 * tols[0])  # the tolerance shrinks with n (about 1/sqrt(n))


# ------------------------------------------------------------------ bounds and the white-noise limit
def test_an_optimum_on_a_bound_is_censored_there():
    """The box stops below the true ls and above the true noise ratio: eq 25 still improves toward both
    bounds, so the optimum is on them, a censored value ("at least 0.25", "at most 0.2")."""
    n, ls, sn = 200, 0.8, 0.05
    X = sphere.fibonacci_sphere(n)
    L = np.linalg.cholesky(kernels.make("ks", ls=ls).gram(X) + sn**2 * np.eye(n))
    T = L @ np.random.default_rng(1).standard_normal((n, 2))
    data = Datasets(X, T, np.repeat(np.eye(3)[None], 2, 0), [("gp", 0), ("gp", 1)])
    settings = LearningSettings(criteria=("mle",), bounds=(0.05, 0.25), noise_ratio_bounds=(0.2, 1.0), points=5,
                                noise_ratios=5, rmse_points=3)
    for rec in learn(SharedEvaluator("ks", data), settings).records:
        assert rec["status"] == {"ls": "upper", "noise_ratio": "lower"}
        assert rec["value"] == 0.25 and rec["noise_ratio"] == 0.2


def test_white_noise_data_leave_the_noise_ratio_unidentified():
    """IID data: eq 25 is maximal (and flat in sn') as K -> I; the noise ratio is not identified."""
    n = 300
    X = sphere.fibonacci_sphere(n)
    T = np.random.default_rng(5).standard_normal((n, 2))
    data = Datasets(X, T, np.repeat(np.eye(3)[None], 2, 0), [("noise", 0), ("noise", 1)])
    settings = LearningSettings(criteria=("mle",), bounds=(0.005, 2.0), points=9, noise_ratios=9, rmse_points=3)
    for rec in learn(SharedEvaluator("ks", data), settings).records:
        assert rec["white_noise"] and abs(rec["white_noise_gain"]) < 3.0
        assert rec["status"]["noise_ratio"] == "unidentified"


class _Surface:
    """An evaluator stand-in whose eq 25 is ``f(ln v, ln sn')`` for one dataset (counts its points)."""

    kernel_name, param, mean = "ks", "ls", "gls"

    def __init__(self, f):
        from types import SimpleNamespace

        self.f, self.calls = f, 0
        self.data = SimpleNamespace(has_rmse=False, targets=np.zeros((1, 1)))

    def evaluate(self, points, with_rmse, column=None):
        from gpstudy.evaluator import PointValues

        self.calls += len(points)
        return [PointValues(v, s, np.array([self.f(np.log(v), np.log(s))])) for v, s in points]


def _two_wells(x, y):
    """A broad well at ln v = 0 (top 0) and a narrow, deeper one at ln v = 1.25 (top 1.5), midway between two
    scan values of ln v, where it is down to -1."""
    return np.maximum(-2.0 * x**2, 1.5 - 40.0 * (x - 1.25) ** 2) - 0.5 * (y + 1.0) ** 2


def test_the_narrow_deeper_of_two_wells_is_found_and_refined():
    """The scan's step in ln v (0.5) is wider than the narrow well: its lattice points there lie below the
    broad well's best, but within the margin, so both maxima are searched and the narrow one wins."""
    settings = LearningSettings(criteria=("mle",), bounds=(np.exp(-2.0), np.exp(2.0)), noise_ratio_bounds=(
        np.exp(-3.0), np.exp(1.0)), points=9, noise_ratios=9, rmse_points=3)
    ev = _Surface(_two_wells)
    sc = scan(ev, settings)
    assert sc.ll.max() < 0.1  # the lattice misses the narrow well's top
    (x, y, f, refined, near), = refine_mle(ev, sc, settings)[0]
    assert refined and abs(x - 1.25) < 0.01 and abs(y + 1.0) < 0.05 and f > 1.5 - 0.01
    # its near-optimal set is the narrow well's: +- sqrt(2 x 0.5 / 80) = 0.11 in ln v, +- 1 in ln sn'
    assert near["model"] and near["x"] == pytest.approx((1.25 - 0.112, 1.25 + 0.112), abs=0.02)
    assert near["y"] == pytest.approx((-2.0, 0.0), abs=0.05)


def test_flat_rmse_surface_gives_the_interval_of_its_near_optimal_points():
    """An RMSE that is 1 +- 0.5 % over ln v in [-0.5, 0.5] and rises outside: the near-optimal set at 1 %
    is that band, whatever its argmin, and its interval is the band's extent on the lattice."""
    values, noise = np.exp(np.linspace(-2, 2, 9)), np.exp(np.linspace(-3, 1, 9))
    x = np.log(values)[:, None, None]
    R = 1.0 + 0.005 * np.cos(7 * x) + np.where(np.abs(x) > 0.6, (np.abs(x) - 0.5) ** 2, 0.0) + 0 * noise[None, :, None]
    sc = Scan(values, noise, np.zeros((9, 9, 1)), np.zeros((9, 9)), np.arange(9), np.arange(9),
              {f: R for f in ("rmse", "rmse_sa", "rmse_clamped", "rmse_log")})
    box = {"ls": (values[0], values[-1]), "noise_ratio": (noise[0], noise[-1])}
    rec = rmse_optimum(sc, 0, "rmse", 0.01, box, "ls")
    assert rec["near_optimal"]["ls"] == [values[3], values[5]]  # ln v = -0.5, 0, 0.5
    assert rec["near_optimal"]["noise_ratio"] == [noise[0], noise[-1]]  # flat in the noise ratio
    assert rec["status"] == {"ls": "interior", "noise_ratio": "unidentified"}
    assert rec["near_optimal_points"] == 27


def _quadratic_points(a, b, c, step=0.25, m=9):
    """A lattice of eq 25 = -(a x^2 + 2 b x y + c y^2) / 2 around its maximum at (0.1, -0.2), value 0."""
    g = np.arange(-(m // 2), m // 2 + 1) * step
    return [(x + 0.1, y - 0.2, -0.5 * (a * x * x + 2 * b * x * y + c * y * y)) for x in g for y in g]


def test_the_mle_near_optimal_set_is_the_ellipse_of_a_quadratic_surface():
    """On an exact quadratic with a tilted ridge the set within 0.5 nats projects on each axis to
    sqrt(2 x 0.5 x (H^-1)_ii) either side of the maximum: by hand, H = [[4, 3], [3, 4]] gives
    (H^-1)_ii = 4 / 7, half-widths sqrt(4 / 7) = 0.756, wider than the lattice points inside it show."""
    points = _quadratic_points(4.0, 3.0, 4.0)
    box = ((-5.0, 5.0), (-5.0, 5.0))
    near = near_optimal_set(points, (0.1, -0.2, 0.0), box, nats=0.5)
    half = np.sqrt(4.0 / 7.0)
    assert near["model"] is True
    assert near["x"] == pytest.approx((0.1 - half, 0.1 + half), abs=1e-9)
    assert near["y"] == pytest.approx((-0.2 - half, -0.2 + half), abs=1e-9)
    assert near["points"] == sum(f >= -0.5 for _, _, f in points)
    # the box clips it; an optimum the model puts below its own maximum widens it by that depth
    clipped = near_optimal_set(points, (0.1, -0.2, 0.0), ((0.0, 5.0), (-5.0, 0.0)), nats=0.5)
    assert clipped["x"][0] == 0.0 and clipped["y"][1] == 0.0
    lower = [(x, y, f - 0.1 * (x == 0.1 and y == -0.2)) for x, y, f in points]  # its own point 0.1 lower
    deeper = near_optimal_set(lower, (0.1, -0.2, -0.1), box, nats=0.5)
    assert deeper["x"][1] - deeper["x"][0] > near["x"][1] - near["x"][0]


def test_the_mle_near_optimal_set_without_a_concave_model_is_the_range_of_its_points():
    """Too few points, or a saddle: the set is the range of the points within the depth (with the optimum)."""
    few = [(0.0, 0.0, 0.0), (0.5, 0.0, -0.2), (0.0, 1.0, -0.4), (3.0, 3.0, -5.0)]
    near = near_optimal_set(few, (0.0, 0.0, 0.0), ((-5, 5), (-5, 5)), nats=0.5)
    assert near == {"x": (0.0, 0.5), "y": (0.0, 1.0), "points": 3, "model": False}
    saddle = [(x, y, -0.5 * (x * x - y * y)) for x in np.linspace(-1, 1, 5) for y in np.linspace(-1, 1, 5)]
    near = near_optimal_set(saddle, (0.0, 0.0, 0.0), ((-5, 5), (-5, 5)), nats=0.5)
    assert near["model"] is False and near["y"] == (-1.0, 1.0)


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
    clamped = next(r for r in good if r["criterion"] == "rmse_clamped")
    with pytest.raises(ValueError, match="a 'rmse_clamped' record needs a finite 'rmse_clamped', got None"):
        check_records([dict(clamped, rmse_clamped=None)], "x.json")


# ------------------------------------------------------------------ grids and the support profile
def test_uncached_cross_distances_give_the_scan_s_values(small):
    """An evaluator that recomputes its cross distances block by block (cache_bytes=0) gives the scan's values."""
    data, ev, res = small
    sc = res.scan
    i, j = sc.rmse_rows[2], sc.rmse_cols[1]
    pv = SharedEvaluator("kp0", data, cache_bytes=0).evaluate([(sc.values[i], sc.noise_ratios[j])], [True])[0]
    assert np.allclose(pv.ll, sc.ll[i, j], rtol=1e-12, atol=0)
    for field in ("rmse", "rmse_sa", "rmse_clamped", "rmse_log"):
        assert np.allclose(getattr(pv, field), sc.rmse[field][2, 1], rtol=1e-12, atol=0, equal_nan=True), field


def test_parabolic_minimum_is_exact_for_a_parabola_and_stays_at_the_ends():
    x = np.linspace(-1.0, 1.0, 9)
    y = np.stack([(x - 0.31) ** 2 + 2.0, (x - 3.0) ** 2, (x + 0.02) ** 2], axis=1)
    xm, ym = parabolic_minimum(x, y)
    assert xm[0] == pytest.approx(0.31, abs=1e-12) and ym[0] == pytest.approx(2.0, abs=1e-12)
    assert xm[1] == 1.0 and ym[1] == pytest.approx(4.0)  # minimum beyond the grid: the end sample
    assert xm[2] == pytest.approx(-0.02, abs=1e-12)


def test_the_support_profile_from_the_scan_bounds_its_lattice_and_keeps_the_range(small):
    data, _, res = small
    arrays = res.scan.arrays()
    prof = scan_support_profile(arrays, (0.2, 1.0))
    rows = res.scan.values[res.scan.rmse_rows]
    assert np.array_equal(prof["v"], rows[(rows >= 0.2) & (rows <= 1.0)]) and len(prof["v"]) >= 2
    keep = np.isin(res.scan.values[res.scan.rmse_rows], prof["v"])
    D = data.targets.shape[1]
    assert prof["mle_best"].shape == (len(prof["v"]), D) and prof["rmse_noise_ratio"].shape == (len(prof["v"]), D)
    ll = res.scan.ll[res.scan.rmse_rows[keep]]
    assert np.all(prof["mle_best"] >= ll.max(axis=1) - 1e-9)  # the parabola's vertex, never below the lattice
    for c in ("rmse", "rmse_clamped"):
        assert np.all(prof[f"{c}_best"] <= res.scan.rmse[c][keep].min(axis=1) + 1e-12), c
    assert not np.array_equal(prof["rmse_clamped_best"], prof["rmse_best"])  # its own objective, not a copy
    with pytest.raises(ValueError, match="no support of the scan's RMSE lattice"):
        scan_support_profile(arrays, (10.0, 20.0))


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
    assert {"eq36.a", "eq36.b", "figure5.ranking.rmse", "figure5.ranking.rmse.arch", "sg_near_1.5",
            "table3.kgd.sg"} <= set(claims["claim"])
    assert {"figure5.ranking.rmse.studio", "figure5.ranking.rmse.sun_sky"} <= set(claims["claim"])
    t2 = pd.read_csv(tmp_path / "reports/table2.csv")
    cfg = yaml.safe_load((root / "config.smoke.yaml").read_text())
    criteria = cfg["learning"]["criteria"]
    assert len(t2) == 4 * 2 * len(criteria)  # kernels x N x criteria of the smoke config
    assert t2["value_se"].notna().any() and (t2["value_scenes"] <= 3).all()  # standard errors, <= 3 scenes
    recs = json.loads((tmp_path / "results/learning/ks/N200.json").read_text())["records"]
    assert sorted({r["criterion"] for r in recs}) == sorted(criteria) == ["mle", "rmse", "rmse_clamped"]
    for r in recs:  # every record carries the RMSEs of its optimum, the clamped one at most the plain one
        assert r["rmse"] is None or 0 <= r["rmse_clamped"] <= r["rmse"] and np.isfinite(r["rmse_log"])
    # the reconstruction rows carry the clamped and log RMSE beside the paper's
    rows = json.loads((tmp_path / "results/regression/kgd/N200.json").read_text())["rows"]
    assert len(rows) == len(cfg["scenes"]) * cfg["sampling"]["rotations"]
    for row in rows:
        assert 0 <= row["rmse_clamped"] <= row["rmse"] and np.isfinite(row["rmse_log"]) and row["rmse_log"] >= 0
    assert "clamped RMSE" in (tmp_path / "reports/figure5_rmse.md").read_text()
    # the table script refuses a result file with a non-finite entry, naming file and field
    bad = tmp_path / "results/learning/kgd/N100.json"
    obj = json.loads(bad.read_text())
    obj["records"][3]["noise_ratio"] = float("nan")
    bad.write_text(json.dumps(obj))
    res = subprocess.run(
        [sys.executable, "-m", "snakemake", "--snakefile", str(root / "Snakefile"), "--configfile",
         str(root / "config.smoke.yaml"), "--cores", "1", "--directory", str(tmp_path), "reports/table2.csv",
         "--forcerun", "table2"], capture_output=True, text=True, timeout=300)  # --forcerun takes every name after it
    assert res.returncode != 0
    log = (tmp_path / "logs/table2/table2.log").read_text()
    assert "kgd/N100.json: record 3" in log and "'noise_ratio' must be a finite number" in log


def test_band_form_rows_equal_one_cholesky_per_point(monkeypatch):
    data, _ = _datasets()
    pts = [(0.7, s) for s in (1e-3, 0.01, 0.1, 0.5, 1.0, 2.0)]
    chol = SharedEvaluator("kp1", data, band_min_points=100)
    band = SharedEvaluator("kp1", data, band_min_points=6)
    a, b = chol.evaluate(pts, [True] * 6), band.evaluate(pts, [True] * 6)
    assert (chol.factorizations, chol.band_forms) == (6, 0)
    assert (band.factorizations, band.band_forms, band.shift_factors) == (0, 1, 6)
    for p, q in zip(a, b):
        np.testing.assert_allclose(q.ll, p.ll, rtol=1e-11)
        np.testing.assert_allclose(q.rmse, p.rmse, rtol=1e-9)
        np.testing.assert_allclose(q.rmse_sa, p.rmse_sa, rtol=1e-9)
    # a shift the band factor rejects is factored by the guarded Cholesky, and counted
    from gpcore import linalg, shifted_band

    def refuse(self, shift):
        raise linalg.CholeskyError("refused")

    monkeypatch.setattr(shifted_band.ShiftedBand, "factor", refuse)
    fb = SharedEvaluator("kp1", data, band_min_points=6)
    c = fb.evaluate(pts, [False] * 6)
    assert (fb.band_fallbacks, fb.factorizations) == (6, 6)
    np.testing.assert_allclose([p.ll for p in c], [p.ll for p in a], rtol=1e-12)


def test_band_min_points_has_its_default_and_rejects_bad_values():
    from gpstudy.evaluator import DEFAULT_BAND_MIN_POINTS

    data, _ = _datasets()
    assert SharedEvaluator("kp1", data).band_min_points == DEFAULT_BAND_MIN_POINTS
    assert DEFAULT_BAND_MIN_POINTS >= 2  # one shift never pays a form
    for bad in (0, 2.5, True, "3"):
        with pytest.raises((ValueError, TypeError), match="band_min_points"):
            SharedEvaluator("kp1", data, band_min_points=bad)


# ----------------------------------------------------------------------------- half-turn blocks in the evaluator
@pytest.mark.parametrize("n", [120, 121])
@pytest.mark.parametrize("band_min_points", [3, 100])
def test_half_turn_blocks_give_the_objectives_of_the_whole_factorisation(n, band_min_points):
    data, _ = _datasets(n=n)
    pts = [(0.6, s) for s in (1e-3, 0.01, 0.1, 0.5, 1.0, 2.0)]
    blocks = SharedEvaluator("ks", data, band_min_points=band_min_points)
    whole = SharedEvaluator("ks", data, band_min_points=band_min_points, half_turn=False)
    assert blocks.half_turn and not whole.half_turn
    a, b = blocks.evaluate(pts, [True] * 6), whole.evaluate(pts, [True] * 6)
    counters = ("factorizations", "band_forms", "shift_factors", "band_fallbacks")
    assert [getattr(blocks, c) for c in counters] == [getattr(whole, c) for c in counters]  # counted per point
    assert blocks.half_turn_fallbacks == 0
    for p, q in zip(a, b):
        np.testing.assert_allclose(p.ll, q.ll, rtol=1e-11)  # as the band form against the Cholesky
        for f in ("rmse", "rmse_sa", "rmse_clamped", "rmse_log"):
            np.testing.assert_allclose(getattr(p, f), getattr(q, f), rtol=1e-9)


def test_a_set_without_the_half_turn_or_blocks_needing_jitter_are_factorised_whole():
    import dataclasses

    data, _ = _datasets(n=300)
    moved = data.X.copy()
    moved[0] = moved[1]  # no longer a Fibonacci set
    assert not SharedEvaluator("ks", dataclasses.replace(data, X=moved)).half_turn
    blocks, whole = SharedEvaluator("ks", data), SharedEvaluator("ks", data, half_turn=False)
    a, b = blocks.evaluate([(1.0, 0.0)], [True])[0], whole.evaluate([(1.0, 0.0)], [True])[0]  # needs jitter
    assert blocks.half_turn_fallbacks == 1 and a.relative_jitter == b.relative_jitter > 0.0
    np.testing.assert_array_equal(a.ll, b.ll)


@pytest.mark.parametrize("kernel", ["ks", "kgd"])
def test_learning_in_half_turn_blocks_finds_the_optima_of_the_whole_factorisation(kernel):
    data = _datasets(n=200, rotations=(0, 1, 2))[0]
    blocks = learn(SharedEvaluator(kernel, data, mean="gls"), SMALL_BOX)
    whole = learn(SharedEvaluator(kernel, data, mean="gls", half_turn=False), SMALL_BOX)
    assert blocks.meta["half_turn"] and not whole.meta["half_turn"]
    for a, b in zip(blocks.records, whole.records):
        assert (a["criterion"], a["scene"], a["r"], a["status"]) == (b["criterion"], b["scene"], b["r"], b["status"])
        if a["criterion"] == "mle":
            assert abs(a["objective"] - b["objective"]) < 1e-6  # nats (issue 13's bar: 0.02)
        else:
            assert a["objective"] == pytest.approx(b["objective"], rel=1e-8)  # (issue 13's bar: 0.2 %)
        if "unidentified" not in a["status"].values():  # an unidentified optimum may sit anywhere on a flat axis
            assert a["value"] == pytest.approx(b["value"], rel=1e-6)
            assert a["noise_ratio"] == pytest.approx(b["noise_ratio"], rel=1e-6)


@pytest.mark.skipif(kernels._compiled is None, reason="gpcore._kernel_values is not built")
@pytest.mark.parametrize("kernel", ["ks", "kgd"])
def test_learning_with_compiled_kernel_values_finds_the_optima_of_the_numpy_path(kernel, monkeypatch):
    """Issue 13's learned-optimum test for the compiled kernel values (libmvec's exp, and exp(a log x) for
    kgd's power, within a few ulp of numpy's): the same records at reduced N, far inside the 0.02-nat and 0.2 % bar (kp0 and kp1 take the same
    values bit for bit: tests/test_kernels.py)."""
    data = _datasets(n=200, rotations=(0, 1, 2))[0]
    compiled = learn(SharedEvaluator(kernel, data, mean="gls"), SMALL_BOX)
    monkeypatch.setattr(kernels, "KERNEL_VALUES", "numpy")
    numpy_path = learn(SharedEvaluator(kernel, data, mean="gls"), SMALL_BOX)
    for a, b in zip(compiled.records, numpy_path.records):
        assert (a["criterion"], a["scene"], a["r"], a["status"]) == (b["criterion"], b["scene"], b["r"], b["status"])
        if a["criterion"] == "mle":
            assert abs(a["objective"] - b["objective"]) < 1e-6  # nats (the bar: 0.02)
        else:
            assert a["objective"] == pytest.approx(b["objective"], rel=1e-8)  # (the bar: 0.2 %)
        if "unidentified" not in a["status"].values():
            assert a["value"] == pytest.approx(b["value"], rel=1e-6)
            assert a["noise_ratio"] == pytest.approx(b["noise_ratio"], rel=1e-6)


def test_one_column_gives_that_dataset_s_value_of_every_column_s_evaluation(small):
    """A refinement step's call for one dataset: its eq 25 as among every dataset's, one value per point."""
    data, ev, _ = small
    points = [(0.4, 0.05), (0.4, 0.2), (0.9, 0.1)]
    every = ev.evaluate(points, [False] * 3)
    for d in range(data.targets.shape[1]):
        one = ev.evaluate(points, [False] * 3, column=d)
        assert [pv.ll.shape for pv in one] == [(1,)] * 3
        assert [pv.ll[0] for pv in one] == pytest.approx([pv.ll[d] for pv in every], rel=1e-12)
    with pytest.raises(ValueError, match="column"):
        ev.evaluate(points[:1], [True], column=0)
    with pytest.raises(ValueError, match="column"):
        ev.evaluate(points[:1], [False], column=data.targets.shape[1])


def test_the_work_summary_counts_what_the_evaluator_did():
    data, _ = _datasets()
    ev = SharedEvaluator("kp1", data, band_min_points=3)
    ev.evaluate([(0.7, s) for s in (0.01, 0.1, 1.0)], [True] * 3)
    text = ev.work_summary()
    assert "1 band forms, 3 noise ratios factored from them (0 fell back to Cholesky), 0 Choleskys" in text
    assert "half-turn blocks True (0 points whole for jitter), 1 RMSE passes" in text and "rmse " in text


def test_a_narrow_tilted_ridge_is_found_wherever_it_lies_between_the_scan_points():
    """A maximum narrower than a scan step along both axes, on a ridge along which the noise ratio's maximiser
    moves: an opening's probe at a cell midpoint then misses it (a lower bound, re-probed with three noise
    ratios once it bounds the search) and a step's best probe can be an end one (extended beyond it). At
    every position of the top on a 15 x 14 grid of the box, the refined optimum is within 0.01 of it."""
    settings = LearningSettings(criteria=("mle",), bounds=(np.exp(-2.0), np.exp(2.0)), noise_ratio_bounds=(
        np.exp(-3.0), np.exp(1.0)), points=9, noise_ratios=9, rmse_points=3)
    worst = 0.0
    for x0 in np.linspace(-1.4, 1.4, 15):
        for y0 in np.linspace(-2.3, 0.3, 14):
            ev = _Surface(lambda x, y: -20.0 * (x - x0) ** 2 - 32.0 * (y - y0 - 1.5 * (x - x0)) ** 2)
            (_, _, f, _, _), = refine_mle(ev, scan(ev, settings), settings)[0]
            worst = min(worst, f)
    assert worst > -0.01


def test_the_optimum_keeps_every_value_that_two_searches_took_at_one_v():
    """Two maxima's searches can probe the same ln v (the midpoint of a cell between them): the optimum is the
    best of all their values there, not of the last search's only."""
    from gpstudy.refinement import _optimum, _Search

    def f(x, y):
        return -((x - 0.25) ** 2) - (y + 1.0) ** 2

    lnv, lns = np.linspace(-1.0, 1.0, 5), np.linspace(-3.0, 1.0, 5)
    F = np.array([[f(x, y) for y in lns] for x in lnv])
    first = _Search(0, [(0.25, f(0.25, -1.0), -1.0)], 0.5, 0.0, {0.25: {-1.0: f(0.25, -1.0)}})
    second = _Search(0, [(0.25, f(0.25, -3.0), -3.0)], 0.5, 0.0, {0.25: {-3.0: f(0.25, -3.0)}})
    (x, y, value, refined, _), _ = _optimum(_Surface(f), 0, F, lnv, lns, [first, second], 1e-3)
    assert (x, y, value, refined) == (0.25, -1.0, 0.0, True)
