"""The half-turn block solve of gpcore.half_turn against the plain guarded Cholesky of Q'."""

import numpy as np
import pytest

from gpcore import kernels
from gpcore.half_turn import (HalfTurnFactorization, HalfTurnSolver, from_half_turn_vectors, half_turn,
                              half_turn_blocks, half_turn_vectors, symmetry_gap)
from gpcore.linalg import guarded_cholesky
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
    with pytest.raises(ValueError, match="factorise Q' itself"):  # its blocks are not those of one Q' + jitter I
        solver.solve(np.ones(400))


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


# ----------------------------------------------------------------------------- blocks and their factorisation
@pytest.mark.parametrize("n", [2, 3, 300, 301])
def test_blocks_are_the_diagonal_blocks_of_the_turned_matrix_from_its_lower_triangle(n):
    X = fibonacci_sphere(n)
    Q = covariance_matrix(kernels.make("kp1", ls=0.7), 0.01, X)
    U = from_half_turn_vectors(np.eye(n))  # columns u_i: the basis of half_turn_vectors
    np.testing.assert_allclose(U.T @ U, np.eye(n), atol=1e-15)
    T, m = U.T @ Q @ U, n - n // 2
    for given in (Q, np.tril(Q)):  # whole, or its lower triangle as kernel_matrix(lower_only=True) gives it
        plus, minus = half_turn_blocks(given)
        assert plus.shape == (m, m) and minus.shape == (n // 2, n // 2)
        assert np.isfinite(plus).all() and np.isfinite(minus).all()
        np.testing.assert_allclose(np.tril(plus), np.tril(T[:m, :m]), atol=1e-15)
        np.testing.assert_allclose(np.tril(minus), np.tril(T[m:, m:]), atol=1e-15)
    assert np.max(np.abs(T[:m, m:])) < 1e-11  # the coupling the blocks leave out: the set's asymmetry
    b = np.random.default_rng(n).normal(size=(n, 2))
    np.testing.assert_allclose(half_turn_vectors(b), U.T @ b, atol=1e-15)
    np.testing.assert_allclose(from_half_turn_vectors(half_turn_vectors(b)), b, atol=1e-15)


@pytest.mark.parametrize("n", [7, 400, 401])
def test_the_blocks_factorisation_gives_the_solve_and_determinant_of_the_whole(n):
    X = fibonacci_sphere(n)
    Q = covariance_matrix(kernels.make("ks", ls=0.3), 0.01, X)
    fact = HalfTurnFactorization(*(guarded_cholesky(b) for b in half_turn_blocks(Q)))
    whole = guarded_cholesky(Q)
    b = np.random.default_rng(n).normal(size=(n, 3))
    assert fact.n == n and not fact.info.jittered and fact.info.n == n
    assert fact.logdet() == pytest.approx(whole.logdet(), abs=1e-9)
    np.testing.assert_allclose(fact.solve(b), whole.solve(b), rtol=0, atol=1e-9 * np.max(np.abs(whole.solve(b))))
    z = fact.solve_lower(b)  # the quadratic form |S^-1 b|^2 and the solve from it, as the likelihood uses them
    np.testing.assert_allclose(np.sum(z * z, axis=0), np.sum(b * whole.solve(b), axis=0), rtol=1e-9)
    np.testing.assert_allclose(fact.solve_upper(z), fact.solve(b), rtol=1e-12, atol=1e-14)


def test_blocks_that_do_not_factorise_one_matrix_are_refused():
    X = fibonacci_sphere(40)
    plus, minus = half_turn_blocks(covariance_matrix(kernels.make("ks", ls=0.3), 0.1, X))
    with pytest.raises(ValueError, match="different jitter"):
        HalfTurnFactorization(guarded_cholesky(plus), guarded_cholesky(minus, start_jitter=1e-6))
    with pytest.raises(ValueError, match="not the two halves"):
        HalfTurnFactorization(guarded_cholesky(plus[:10, :10]), guarded_cholesky(minus))
    with pytest.raises(ValueError, match="n >= 2"):
        half_turn_blocks(np.ones((1, 1)))


def test_symmetry_gap_tells_a_fibonacci_set_from_others():
    assert symmetry_gap(fibonacci_sphere(4000)) < 1e-11
    rng = np.random.default_rng(3)
    other = rng.normal(size=(100, 3))
    assert symmetry_gap(other / np.linalg.norm(other, axis=1, keepdims=True)) > 1e-3
    assert symmetry_gap(fibonacci_sphere(1)) == np.inf


@pytest.mark.parametrize("n", [2, 3, 129, 130, 257, 1001])  # one tile, and tiles of 64 with ragged edges
def test_the_compiled_blocks_equal_the_numpy_steps_bit_for_bit(n):
    """gpcore/_half_turn.c takes numpy's operations element by element: the same lower triangles, from the
    whole matrix or its lower triangle; a matrix it does not take (not C-contiguous) goes to numpy."""
    from gpcore import half_turn

    if half_turn._compiled is None:
        pytest.skip("gpcore._half_turn is not built")
    X = fibonacci_sphere(n)
    Q = covariance_matrix(kernels.make("ks", ls=0.4), 0.05, X)
    for given in (Q, np.tril(Q)):
        for got, want in zip(half_turn._compiled_blocks(given), half_turn._numpy_blocks(given)):
            assert np.array_equal(np.tril(got), np.tril(want))
            assert np.isfinite(got).all()
    strided = np.asfortranarray(np.tril(Q))
    for got, want in zip(half_turn_blocks(strided), half_turn_blocks(np.tril(Q))):
        assert np.array_equal(np.tril(got), np.tril(want))


def test_the_half_turn_extension_is_built_with_the_kernel_values():
    """setup.py builds both extensions with one compiler: one without the other means a silent slow path."""
    from gpcore import half_turn

    if kernels._compiled is None:
        pytest.skip("no compiled extension in this install")
    assert half_turn._compiled is not None
