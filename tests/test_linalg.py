"""The guarded Cholesky (gpcore.linalg)."""
import numpy as np
import pytest

from gpcore import kernels, linalg, sphere


def test_plain_factorisation_needs_no_jitter():
    A = kernels.make("kp0", ls=0.5).gram(sphere.fibonacci_sphere(200)) + 0.01 * np.eye(200)
    f = linalg.guarded_cholesky(A)
    assert not f.info.jittered and f.info.attempts == 1
    np.testing.assert_allclose(f.L @ f.L.T, A, atol=1e-12)
    b = np.arange(200.0)
    np.testing.assert_allclose(A @ f.solve(b), b, atol=1e-8)
    assert f.logdet() == pytest.approx(np.linalg.slogdet(A)[1], rel=1e-12)


def test_jitter_escalates_and_is_recorded():
    X = sphere.fibonacci_sphere(1500)
    A = kernels.make("ks", ls=0.6).gram(X)  # numerically singular without jitter
    with pytest.raises(np.linalg.LinAlgError):
        np.linalg.cholesky(A)
    f = linalg.guarded_cholesky(A, context="ks test")
    assert f.info.jittered and f.info.relative_jitter in linalg.JITTER_STEPS
    assert f.info.jitter == pytest.approx(f.info.relative_jitter * np.mean(np.diag(A)))
    assert np.isfinite(f.L).all()
    # starting at the jitter found skips the failed attempts, same factor
    g = linalg.guarded_cholesky(A, start_jitter=f.info.relative_jitter)
    assert g.info.attempts == 1 and g.info.relative_jitter == f.info.relative_jitter
    np.testing.assert_array_equal(g.L, f.L)


def test_indefinite_matrix_raises_with_context():
    A = np.diag([1.0, 1.0, -5.0])
    with pytest.raises(linalg.CholeskyError, match="my kernel"):
        linalg.guarded_cholesky(A, context="my kernel")


def test_non_finite_and_non_square_rejected():
    with pytest.raises(ValueError, match="non-finite"):
        linalg.guarded_cholesky(np.array([[1.0, np.nan], [np.nan, 1.0]]))
    with pytest.raises(ValueError, match="square"):
        linalg.guarded_cholesky(np.ones((2, 3)))


def test_input_is_not_modified():
    A = kernels.make("ks", ls=0.6).gram(sphere.fibonacci_sphere(800))
    B = A.copy()
    linalg.guarded_cholesky(A)
    np.testing.assert_array_equal(A, B)


def test_shift_argument_equals_adding_it_to_the_diagonal():
    A = kernels.make("ks", ls=0.4).gram(sphere.fibonacci_sphere(120))
    f = linalg.guarded_cholesky(A, shift=0.01)
    g = linalg.guarded_cholesky(A + 0.01 * np.eye(120))
    np.testing.assert_array_equal(f.L, g.L)
    assert np.array_equal(A, kernels.make("ks", ls=0.4).gram(sphere.fibonacci_sphere(120)))  # A untouched
    with pytest.raises(ValueError, match="shift"):
        linalg.guarded_cholesky(A, shift=-1.0)


def test_the_raw_factor_keeps_a_above_the_diagonal_and_l_is_clean():
    A = kernels.make("kp1", ls=0.8).gram(sphere.fibonacci_sphere(50)) + 0.1 * np.eye(50)
    f = linalg.guarded_cholesky(A)
    assert np.array_equal(np.triu(f.c, 1), np.triu(A, 1))  # LAPACK left A there: no cleaning pass
    assert np.array_equal(np.triu(f.L, 1), np.zeros((50, 50)))
    np.testing.assert_allclose(f.L @ f.L.T, A, atol=1e-13)


def test_c_and_fortran_ordered_input_give_the_same_factor():
    A = kernels.make("kgd", sg=1.4).gram(sphere.fibonacci_sphere(90)) + 0.05 * np.eye(90)
    c, f = linalg.guarded_cholesky(np.ascontiguousarray(A)), linalg.guarded_cholesky(np.asfortranarray(A))
    # LAPACK's 'U' (C order) and 'L' (Fortran order) paths sum in different orders: last-bit differences
    np.testing.assert_allclose(c.L, f.L, rtol=0, atol=1e-14)
    # only the lower triangle is read, in either order: bit for bit the same factor
    np.testing.assert_array_equal(linalg.guarded_cholesky(np.asfortranarray(np.tril(A))).L, f.L)
    np.testing.assert_array_equal(linalg.guarded_cholesky(np.ascontiguousarray(np.tril(A))).L, c.L)
