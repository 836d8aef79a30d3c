"""Rotation of real SH coefficients: closed-form z rotation, Ivanic-Ruedenberg, exact quadrature, eq 35."""

import numpy as np
import pytest

from gpcore import kernels, sh, sh_rotation
from gpstudy import sh_study
from gpcore.regression import GaussianProcess
from gpcore.sh_gp import coefficients_from_fit
from gpcore.sphere import fibonacci_sphere, random_rotation, rotation_about_z


def random_dirs(n, seed):
    d = np.random.default_rng(seed).normal(size=(n, 3))
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def rotation_about_axis(axis, angle):
    """Rodrigues' formula: an independent construction of a rotation matrix."""
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


@pytest.mark.parametrize("method", sh_rotation.ROTATION_METHODS)
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_blocks_satisfy_the_definition(method, seed):
    """b_l(R x) = D_l b_l(x) at random points, with basis values from sphericart (gpcore.sh)."""
    L = 12
    R = random_rotation(seed)
    x = random_dirs(40, seed + 10)
    B, BR = sh.real_sh(L, x), sh.real_sh(L, x @ R.T)
    blocks = sh_rotation.wigner_blocks(L, R, method)
    assert [b.shape for b in blocks] == [(2 * l + 1, 2 * l + 1) for l in range(L + 1)]
    for l, D in enumerate(blocks):
        band = slice(l * l, (l + 1) ** 2)
        np.testing.assert_allclose(BR[:, band], B[:, band] @ D.T, atol=1e-12)
        np.testing.assert_allclose(D @ D.T, np.eye(2 * l + 1), atol=1e-12)


def test_recursion_matches_quadrature_at_high_degree():
    L = 50
    R = rotation_about_axis([0.3, -1.0, 0.5], 2.1)
    rec = sh_rotation.wigner_blocks(L, R, "recursion")
    quad = sh_rotation.wigner_blocks(L, R, "quadrature")
    assert max(np.abs(a - b).max() for a, b in zip(rec, quad)) < 1e-12


def test_representation_property():
    """D(R1 R2) = D(R1) D(R2): a group homomorphism, degree by degree."""
    R1, R2 = random_rotation(7), random_rotation(8)
    D1, D2, D12 = (sh_rotation.wigner_blocks(8, R) for R in (R1, R2, R1 @ R2))
    for a, b, c in zip(D1, D2, D12):
        np.testing.assert_allclose(a @ b, c, atol=1e-13)


def test_rotate_gives_the_rotated_function():
    """Coefficients D(R) c synthesise x -> f(R^T x)."""
    L = 9
    c = np.random.default_rng(0).normal(size=(L + 1) ** 2)
    R = random_rotation(11)
    x = random_dirs(50, 12)
    for method in sh_rotation.ROTATION_METHODS:
        np.testing.assert_allclose(sh.evaluate(sh_rotation.rotate(c, R, method), x), sh.evaluate(c, x @ R), atol=1e-11)
    blocks = sh_rotation.wigner_blocks(L, R)
    two = np.stack([c, 2 * c], axis=1)
    np.testing.assert_allclose(sh_rotation.rotate(two, blocks=blocks)[:, 1], 2 * sh_rotation.rotate(c, R), atol=1e-12)


@pytest.mark.parametrize("angle", [0.0, 0.3, -1.7, 2 * np.pi + 0.4])
def test_rotate_z_closed_form_matches_general_rotation(angle):
    L = 15
    c = np.random.default_rng(3).normal(size=(L + 1) ** 2)
    expected = sh_rotation.rotate(c, rotation_about_z(angle), "quadrature")
    np.testing.assert_allclose(sh_rotation.rotate_z(c, angle), expected, atol=1e-12)
    # and directly: the z-rotated function is f(phi - angle)
    x = random_dirs(30, 4)
    np.testing.assert_allclose(sh.evaluate(sh_rotation.rotate_z(c, angle), x),
                               sh.evaluate(c, x @ rotation_about_z(angle)), atol=1e-11)


def test_rotate_z_array_of_angles_and_extra_axes():
    L = 5
    c = np.random.default_rng(5).normal(size=((L + 1) ** 2, 3))
    angles = np.array([0.1, 1.0, 4.0, -2.0])
    out = sh_rotation.rotate_z(c, angles)
    assert out.shape == ((L + 1) ** 2, 3, 4)
    for j, a in enumerate(angles):
        np.testing.assert_allclose(out[..., j], sh_rotation.rotate_z(c, a), atol=1e-14)
    # rotating back is the identity; the norm is kept
    back = sh_rotation.rotate_z(out[..., 2], -angles[2])
    np.testing.assert_allclose(back, c, atol=1e-13)
    np.testing.assert_allclose(np.linalg.norm(out, axis=0), np.linalg.norm(c, axis=0)[:, None] * np.ones(4))


@pytest.mark.parametrize("degree", [0, 3, 10, 21])
def test_exact_quadrature_integrates_products_of_harmonics(degree):
    """sum_q w_q Y_i Y_j = delta_ij for degree(Y_i Y_j) <= degree (orthonormality as the oracle)."""
    x, w = sh_rotation.exact_sphere_quadrature(degree)
    np.testing.assert_allclose(w.sum(), 4 * np.pi, rtol=1e-14)
    B = sh.real_sh(degree // 2, x)
    np.testing.assert_allclose((B * w[:, None]).T @ B, np.eye(B.shape[1]), atol=1e-13)


def test_eq35_rotation_equals_refit_on_rotated_samples_and_wigner():
    """Eq 35 (alpha kept, samples rotated) = a GP refitted on the rotated set = D(R) c*."""
    X = fibonacci_sphere(300)
    t = np.exp(2 * X[:, 0]) + (X[:, 2] > 0.4)
    k = kernels.make("kgd", sg=1.5)
    gp = GaussianProcess(k, 0.1, mean="sample").fit(X, t)
    R = random_rotation(21)
    L = 12
    c = coefficients_from_fit(gp, L)
    refit = coefficients_from_fit(GaussianProcess(k, 0.1, mean="sample").fit(X @ R.T, t), L)
    np.testing.assert_allclose(sh_rotation.rotate(c, R), refit, atol=1e-10 * np.abs(c).max())
    rows, times = sh_rotation.fast_rotation_check(gp, [R, random_rotation(22)], [4, 12])
    assert [r["L"] for r in rows] == [4, 12]
    assert len(times) == 2 * 2 * 3 and {t["method"] for t in times} == {"eq35", "recursion", "quadrature"}
    for r in rows:  # the medians of the rows are those of the per-rotation times
        for key in ("eq35", "recursion", "quadrature"):
            ms = [t["ms"] for t in times if t["L"] == r["L"] and t["method"] == key]
            assert len(ms) == 2 and r[f"ms_per_rotation_{key}"] == pytest.approx(np.median(ms))
    for r in rows:
        assert r["rotations"] == 2 and r["n"] == 300
        for key in ("rel_diff_eq35_vs_recursion", "rel_diff_eq35_vs_quadrature", "rel_diff_recursion_vs_quadrature"):
            assert 0 <= r[key] < 1e-12
        for key in ("eq35", "recursion", "quadrature"):
            assert r[f"ms_per_rotation_{key}"] > 0


def test_a_rotation_s_time_is_the_least_of_its_runs(monkeypatch):
    """One preempted run (10 ms where the others take 1 ms) does not reach the per-rotation time."""
    X = fibonacci_sphere(100)
    gp = GaussianProcess(kernels.make("kgd", sg=1.5), 0.1, mean="sample").fit(X, 1 + X[:, 2] ** 2)
    state = {"calls": 0, "now": 0.0}

    def clock():  # start/stop pairs: the first run of every path lasts 10 ms, the others 1 ms
        call, state["calls"] = state["calls"], state["calls"] + 1
        if call % 2:  # a stop
            state["now"] += 10e-3 if (call // 2) % sh_rotation.TIMING_REPEATS == 0 else 1e-3
        return state["now"]

    monkeypatch.setattr(sh_rotation.time, "perf_counter", clock)
    _, times = sh_rotation.fast_rotation_check(gp, [random_rotation(3)], [4])
    assert sh_rotation.TIMING_REPEATS >= 2 and [t["ms"] for t in times] == pytest.approx([1.0] * 3)


def test_rotation_study_runs_on_a_lookup():
    rows, times = sh_study.rotation_study(kernels.make("kgd", sg=1.5), 0.1, lambda d: 1 + d[:, 2] ** 2, 100, [3], 2,
                                          seed=1)
    assert len(rows) == 1 and len(times) == 6 and rows[0]["rel_diff_eq35_vs_quadrature"] < 1e-12
    quiet = {(t["cpu_over_wall"], t["load_before"], t["load_after"]) for t in times}
    assert len(quiet) == 1  # one measure around the whole timed check, on every row
    ratio, before, after = quiet.pop()
    assert ratio > 0 and before >= 0 and after >= 0


def test_rotation_study_sees_a_check_that_did_not_have_the_core(monkeypatch):
    """Wall time the process spends off the CPU (here asleep, as when another job holds the core) lowers
    cpu_over_wall well below 1."""
    import time

    def off_the_core(gp, rotations, lmax_list):
        time.sleep(0.3)
        return [], [{"L": 3, "rotation": 0, "method": "eq35", "ms": 1.0}]

    from threadpoolctl import threadpool_limits

    monkeypatch.setattr(sh_study.sh_rotation, "fast_rotation_check", off_the_core)
    # one BLAS thread, as the rotation job has: idle BLAS threads spinning after the fit would count as CPU time
    with threadpool_limits(1):
        _, times = sh_study.rotation_study(kernels.make("kgd", sg=1.5), 0.1, lambda d: 1 + d[:, 2] ** 2, 100, [3],
                                           1, 1)
    assert times[0]["cpu_over_wall"] < 0.2 and times[0]["ms"] == 1.0


def test_validation():
    c = np.zeros(16)
    with pytest.raises(ValueError, match="square number"):
        sh_rotation.rotate_z(np.zeros(15), 0.1)
    with pytest.raises(ValueError, match="finite"):
        sh_rotation.rotate_z(np.full(4, np.nan), 0.1)
    with pytest.raises(ValueError, match="angles"):
        sh_rotation.rotate_z(c, np.zeros((2, 2)))
    with pytest.raises(ValueError, match="proper rotation"):
        sh_rotation.rotate(c, np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(ValueError, match="method"):
        sh_rotation.wigner_blocks(3, np.eye(3), "euler")
    with pytest.raises(ValueError, match="R or blocks"):
        sh_rotation.rotate(c)
    with pytest.raises(ValueError, match="blocks cover"):
        sh_rotation.rotate(c, blocks=sh_rotation.wigner_blocks(1, np.eye(3)))
    with pytest.raises(ValueError, match="degree"):
        sh_rotation.exact_sphere_quadrature(-1)
