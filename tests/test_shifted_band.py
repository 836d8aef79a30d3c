"""The band reduction serving K + s I for many shifts (gpcore.shifted_band)."""
import numpy as np
import pytest

from gpcore import kernels, linalg, shifted_band, sphere


def _random_directions(n, seed=0):
    X = np.random.default_rng(seed).normal(size=(n, 3))
    return X / np.linalg.norm(X, axis=1, keepdims=True)


@pytest.fixture(params=["dsytrd_sy2sb", "dsytrd"])
def routine(request, monkeypatch):
    """Each test runs on LAPACK's band reduction and on the tridiagonal fallback."""
    if request.param == "dsytrd_sy2sb" and shifted_band.band_reduction_routine() != "dsytrd_sy2sb":
        pytest.skip("the linked LAPACK exports no dsytrd_sy2sb")
    monkeypatch.setattr(shifted_band, "band_reduction_routine", lambda: request.param)
    return request.param


@pytest.mark.parametrize("name,value", [("ks", 0.1), ("kp0", 0.8), ("kp1", 0.4), ("kgd", 1.6)])
def test_band_factors_equal_the_guarded_cholesky(routine, name, value):
    n = 300  # kd = 16: more than 4 blocks of reflectors and several panels
    K = kernels.make(name, **{kernels.HYPER_NAMES[name]: value}).gram(_random_directions(n))
    form = shifted_band.ShiftedBand(K, bandwidth=16)
    assert form.routine == routine and form.kd == (16 if routine == "dsytrd_sy2sb" else 1)
    B = np.random.default_rng(3).normal(size=(n, 4))
    for sn in (1e-3, 0.1, 2.0):
        chol = linalg.guarded_cholesky(K + sn * sn * np.eye(n))
        band = form.factor(sn * sn)
        assert band.n == n and not band.info.jittered
        assert band.logdet() == pytest.approx(chol.logdet(), rel=1e-12, abs=1e-9)
        x = chol.solve(B)
        np.testing.assert_allclose(band.solve(B), x, rtol=0, atol=1e-9 * np.abs(x).max())
        np.testing.assert_allclose(band.solve(B[:, 0]), x[:, 0], rtol=0, atol=1e-9 * np.abs(x).max())
        # quadratic forms through the half solves, and the two halves compose to the inverse
        np.testing.assert_allclose((band.solve_lower(B) ** 2).sum(0), (chol.solve_lower(B) ** 2).sum(0), rtol=1e-10)
        np.testing.assert_allclose(band.solve_upper(band.solve_lower(B)), x, rtol=0, atol=1e-9 * np.abs(x).max())


def _dense_band(form):
    n, B = form.n, np.zeros((form.n, form.n))
    for k in range(form.kd + 1):
        B[np.arange(k, n), np.arange(n - k)] = form.band[k, : n - k]
        B[np.arange(n - k), np.arange(k, n)] = form.band[k, : n - k]
    return B


@pytest.mark.parametrize("n,bandwidth", [(150, 8), (150, 149), (150, 400), (5, 2)])
def test_q_is_orthogonal_and_q_b_qt_reproduces_k(routine, n, bandwidth):
    K = kernels.make("ks", ls=0.7).gram(_random_directions(n, seed=n))
    form = shifted_band.ShiftedBand(K, bandwidth=bandwidth)
    assert form.kd <= max(n - 1, 1) and form.band.shape == (form.kd + 1, n)
    Q = form.apply_q(np.eye(n))
    np.testing.assert_allclose(Q.T @ Q, np.eye(n), atol=1e-13)
    np.testing.assert_allclose(form.apply_qt(np.eye(n)), Q.T, atol=1e-14)
    np.testing.assert_allclose(Q @ _dense_band(form) @ Q.T, K, atol=1e-12)


def test_rejects_bad_input_and_indefinite_shifts(routine):
    A = np.diag([1.0, 2.0, -1.0, 3.0])
    form = shifted_band.ShiftedBand(A, context="toy")
    with pytest.raises(linalg.CholeskyError, match="not positive definite at shift 0.5 \\(toy\\)"):
        form.factor(0.5)
    assert form.factor(1.5).logdet() == pytest.approx(np.log(2.5 * 3.5 * 0.5 * 4.5))
    with pytest.raises(ValueError, match="shift"):
        form.factor(-1.0)
    with pytest.raises(ValueError, match="non-finite"):
        shifted_band.ShiftedBand(np.array([[1.0, np.nan], [np.nan, 1.0]]))
    with pytest.raises(ValueError, match="square"):
        shifted_band.ShiftedBand(np.ones((2, 3)))
    with pytest.raises(ValueError, match="bandwidth"):
        shifted_band.ShiftedBand(np.eye(3), bandwidth=0)


def test_the_band_reduction_is_found_in_the_lapack_scipy_uses():
    # scipy's wheels bundle OpenBLAS with its LAPACK; elsewhere the fallback must be named, not silent
    assert shifted_band.band_reduction_routine() in ("dsytrd_sy2sb", "dsytrd")
    form = shifted_band.ShiftedBand(np.eye(4) * 2.0)
    assert form.routine == shifted_band.band_reduction_routine() or form.n <= 2


def test_apply_qt_serves_a_repeated_right_hand_side_bit_for_bit(routine):
    """Every shift of a form whitens the same targets: the kept product equals a fresh form's, and a caller
    that writes into what it got does not change what the next call gets."""
    n = 120
    K = kernels.make("kp1", ls=0.9).gram(_random_directions(n, seed=4))
    B, C = np.random.default_rng(5).normal(size=(2, n, 3))
    form, fresh = shifted_band.ShiftedBand(K, bandwidth=8), shifted_band.ShiftedBand(K, bandwidth=8)
    first = form.apply_qt(B)
    assert np.array_equal(first, fresh.apply_qt(B))
    first[:] = 0.0
    again = form.apply_qt(B.copy())
    assert np.array_equal(again, fresh.apply_qt(B)) and again is not first
    assert np.array_equal(form.apply_qt(C), shifted_band.ShiftedBand(K, bandwidth=8).apply_qt(C))
    assert np.array_equal(form.apply_qt(C[:, 0]), fresh.apply_qt(C[:, 0]))
    for shift in (1e-2, 0.5):  # the solves of two shifts, as the learners take them
        assert np.array_equal(form.factor(shift).solve_lower(B), shifted_band.ShiftedBand(K, bandwidth=8)
                              .factor(shift).solve_lower(B))
