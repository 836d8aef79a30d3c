"""The half-turn block solve of gpcore.half_turn against the plain guarded Cholesky of Q'."""

import numpy as np
import pytest

from gpcore import kernels
from gpcore.half_turn import HalfTurnSolver, half_turn
from gpcore.regression import covariance_matrix, factorize
from gpcore.sphere import fibonacci_sphere


@pytest.mark.parametrize("n", [2, 3, 200, 201, 1000])
def test_half_turn_maps_each_fibonacci_point_to_its_partner(n):
    X = fibonacci_sphere(n)
    H = half_turn(n)
    assert np.allclose(H @ H.T, np.eye(3), atol=1e-14) and np.isclose(np.linalg.det(H), 1.0)
    assert np.allclose(H @ H, np.eye(3), atol=1e-14)  # a half turn
    assert np.max(np.abs(X[::-1] - X @ H.T)) < 1e-11


@pytest.mark.parametrize("n", [2, 7, 300, 301])
@pytest.mark.parametrize("kernel,noise_ratio", [(kernels.make("kgd", sg=1.5), 0.1),
                                                (kernels.make("kp1", ls=0.5), 0.01),
                                                (kernels.make("ks", ls=0.3), 0.001)])
def test_solve_equals_the_plain_factorisation(n, kernel, noise_ratio):
    X = fibonacci_sphere(n)
    b = np.random.default_rng(n).normal(size=(n, 5))
    solver = HalfTurnSolver(kernel, noise_ratio, X)
    assert not solver.jittered
    x = solver.solve(b)
    plain = factorize(kernel, noise_ratio, X).solve(b)
    assert np.max(np.abs(x - plain)) <= 1e-10 * np.max(np.abs(plain))
    Q = covariance_matrix(kernel, noise_ratio, X)
    assert np.max(np.abs(Q @ x - b)) <= 1e-10 * np.max(np.abs(b))
    assert solver.solve(b[:, 0]).shape == (n,)
    assert np.max(np.abs(solver.solve(b[:, 0]) - x[:, 0])) <= 1e-10 * np.max(np.abs(x))


def test_refinement_removes_the_sets_asymmetry():
    """The computed set is symmetric to ~1e-12 only: the block solve alone is off by more than rounding."""
    n = 4000
    X = fibonacci_sphere(n)
    kernel = kernels.make("kgd", sg=1.5)
    b = np.random.default_rng(0).normal(size=(n, 3))
    solver = HalfTurnSolver(kernel, 0.1, X)
    plain = factorize(kernel, 0.1, X).solve(b)
    unrefined = np.max(np.abs(solver._block_solve(b) - plain))
    refined = np.max(np.abs(solver.solve(b) - plain))
    assert refined < unrefined / 10


def test_rejects_a_set_without_the_symmetry():
    X = fibonacci_sphere(100)
    with pytest.raises(ValueError, match="not half-turn symmetric"):
        HalfTurnSolver(kernels.make("kgd", sg=1.5), 0.1, X[::2])
    with pytest.raises(ValueError, match="at least 2"):
        HalfTurnSolver(kernels.make("kgd", sg=1.5), 0.1, X[:1])
    with pytest.raises(ValueError, match="b must have shape"):
        HalfTurnSolver(kernels.make("kgd", sg=1.5), 0.1, X).solve(np.ones(99))


def test_reports_jitter_of_a_block():
    """ks with a long length scale and no noise: the blocks need jitter, which the caller must see."""
    solver = HalfTurnSolver(kernels.make("ks", ls=2.0), 0.0, fibonacci_sphere(400))
    assert solver.jittered


def test_parity_is_the_sign_of_each_harmonic_under_the_half_turn_about_x():
    from gpcore import sh
    from gpcore.half_turn import parity

    d = np.random.default_rng(0).normal(size=(50, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    L = 12
    np.testing.assert_allclose(sh.real_sh(L, d * np.array([1.0, -1.0, -1.0])), sh.real_sh(L, d) * parity(L),
                               atol=1e-12)


def test_fibonacci_set_in_its_axis_frame_is_closed_under_the_half_turn_about_x():
    from gpcore.half_turn import axis_azimuth
    from gpcore.sphere import rotation_about_z

    n = 1001
    Xa = fibonacci_sphere(n) @ rotation_about_z(-axis_azimuth(n)).T
    assert np.max(np.abs(Xa[::-1] - Xa * np.array([1.0, -1.0, -1.0]))) < 1e-11
