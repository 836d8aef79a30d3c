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
