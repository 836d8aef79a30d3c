"""Regularised least-squares SH fit, against numpy's lstsq on the augmented system."""

import numpy as np
import pytest

from gpcore import sh, sh_lsq
from gpcore.sphere import fibonacci_sphere


def random_dirs(n, seed):
    d = np.random.default_rng(seed).normal(size=(n, 3))
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def oracle_fit(X, t, L, lam, w):
    """argmin sum_j w_j (b(x_j).c - t_j)^2 + lam |c|^2 by lstsq of [sqrt(W) B; sqrt(lam) I]."""
    B = sh.real_sh(L, X)
    A = np.vstack([np.sqrt(w)[:, None] * B, np.sqrt(lam) * np.eye(B.shape[1])])
    rhs = np.concatenate([np.sqrt(w)[:, None] * t.reshape(len(X), -1), np.zeros((B.shape[1], t.reshape(len(X), -1).shape[1]))])
    return np.linalg.lstsq(A, rhs, rcond=None)[0].reshape((B.shape[1],) + t.shape[1:])


@pytest.mark.parametrize("n, L, lam", [(200, 6, 1e-4), (60, 9, 1e-2), (150, 4, 0.0)])
def test_fit_matches_lstsq(n, L, lam):
    X = random_dirs(n, n)
    t = np.random.default_rng(1).normal(size=(n, 2))
    w = np.random.default_rng(2).uniform(0.5, 1.5, n) * 4 * np.pi / n
    if lam == 0.0 and (L + 1) ** 2 > n:
        pytest.skip("singular")
    got = sh_lsq.lsq_coefficients(X, t, L, lam, weights=w)
    np.testing.assert_allclose(got, oracle_fit(X, t, L, lam, w), atol=1e-9 * np.abs(got).max())
    one = sh_lsq.lsq_coefficients(X, t[:, 0], L, lam, weights=w)
    assert one.shape == ((L + 1) ** 2,)
    np.testing.assert_allclose(one, got[:, 0], atol=1e-12 * np.abs(got).max())


@pytest.mark.parametrize("n", [40, 300])  # under- and over-determined at the top degree
def test_nested_errors_equal_separate_fits(n):
    """One factorisation for every degree = a separate fit per degree (the prefix trick)."""
    L, lam = 10, 1e-3
    X = fibonacci_sphere(n)
    t = np.random.default_rng(3).normal(size=(n, 3))
    ref = np.random.default_rng(4).normal(size=((L + 1) ** 2, 3))
    w = np.full(n, 4 * np.pi / n)
    errors = sh_lsq.nested_lsq_errors(X, t, L, lam, ref)
    assert errors.shape == (L + 1, 3)
    for deg in range(L + 1):
        c = oracle_fit(X, t, deg, lam, w)
        expected = ((c - ref[: (deg + 1) ** 2]) ** 2).sum(axis=0)
        np.testing.assert_allclose(errors[deg], expected, rtol=1e-9)
    # one reference for all columns, and a 1-D values vector
    e1 = sh_lsq.nested_lsq_errors(X, t[:, 1], L, lam, ref[:, 1])
    np.testing.assert_allclose(e1, errors[:, 1], rtol=1e-12)
    shared = sh_lsq.nested_lsq_errors(X, t, L, lam, ref[:, 0])
    np.testing.assert_allclose(shared[:, 0], errors[:, 0], rtol=1e-12)


def test_recovers_a_band_limited_function():
    """n >> (L+1)^2, tiny lam: the fit returns the exact coefficients (zeros beyond the band)."""
    c = np.zeros(49)
    c[:16] = np.random.default_rng(5).normal(size=16)
    X = fibonacci_sphere(2000)
    t = sh.evaluate(c[:16], X)
    fit = sh_lsq.lsq_coefficients(X, t, 6, 1e-12)
    np.testing.assert_allclose(fit, c, atol=1e-8)
    err = sh_lsq.nested_lsq_errors(X, t, 6, 1e-12, c)
    assert np.all(err[3:] < 1e-14)  # every fit of degree >= the band of f is exact
    # lower degrees fit a truncated model: exact only as far as the set's discrete orthogonality
    assert np.all(err[:3] < 1e-6 * np.sum(c**2))


def test_regularisation_shrinks_towards_zero():
    X = fibonacci_sphere(500)
    t = 1 + X[:, 2]
    norms = [np.linalg.norm(sh_lsq.lsq_coefficients(X, t, 4, lam)) for lam in (0.0, 0.1, 1.0, 10.0)]
    assert all(a > b for a, b in zip(norms, norms[1:]))


def test_normal_matrix_is_near_identity_for_a_fibonacci_set():
    """The weights 4 pi / n make lam dimensionless: B^T W B -> I."""
    B = sh.real_sh(5, fibonacci_sphere(4000))
    A = sh_lsq.normal_matrix(B, np.full(4000, 4 * np.pi / 4000), 0.0)
    assert np.abs(A - np.eye(36)).max() < 1e-3


def test_validation():
    X = fibonacci_sphere(20)
    t = np.ones(20)
    with pytest.raises(ValueError, match="regularization"):
        sh_lsq.lsq_coefficients(X, t, 2, -1.0)
    with pytest.raises(ValueError, match="values"):
        sh_lsq.lsq_coefficients(X, np.ones(19), 2, 0.1)
    with pytest.raises(ValueError, match="non-finite"):
        sh_lsq.lsq_coefficients(X, np.full(20, np.nan), 2, 0.1)
    with pytest.raises(ValueError, match="lmax"):
        sh_lsq.lsq_coefficients(X, t, -1, 0.1)
    with pytest.raises(ValueError, match="weights"):
        sh_lsq.lsq_coefficients(X, t, 2, 0.1, weights=np.zeros(20))
    with pytest.raises(ValueError, match="reference"):
        sh_lsq.nested_lsq_errors(X, t, 2, 0.1, np.zeros(8))


@pytest.mark.parametrize("n", [40, 301])
def test_classes_of_an_exactly_block_diagonal_normal_matrix_change_nothing(n):
    """A set closed under the half turn about +x, exactly: the parity classes uncouple A, errors are equal."""
    from gpcore.half_turn import parity

    L, lam = 8, 1e-3
    half = random_dirs(n, 7)
    X = np.vstack([half, half * np.array([1.0, -1.0, -1.0])])
    t = np.random.default_rng(5).normal(size=(2 * n, 3))
    ref = np.random.default_rng(6).normal(size=((L + 1) ** 2, 3))
    plain = sh_lsq.nested_lsq_errors(X, t, L, lam, ref)
    split = sh_lsq.nested_lsq_errors(X, t, L, lam, ref, classes=parity(L))
    np.testing.assert_allclose(split, plain, rtol=1e-10)
    # the classes are not free: on a set without the symmetry, dropping the coupling changes the fit
    Y = random_dirs(2 * n, 8)
    assert not np.allclose(sh_lsq.nested_lsq_errors(Y, t, L, lam, ref, classes=parity(L)),
                           sh_lsq.nested_lsq_errors(Y, t, L, lam, ref), rtol=1e-6)
    with pytest.raises(ValueError, match="one label per coefficient"):
        sh_lsq.nested_lsq_errors(X, t, L, lam, ref, classes=parity(L - 1))


def paired_set(h, seed, middle):
    """Points ``x_(n-1-i) = (x, -y, -z)_i`` exactly, with ``(1, 0, 0)`` in the middle for odd ``n``."""
    half = random_dirs(h, seed)
    mid = [np.array([[1.0, 0.0, 0.0]])] if middle else []
    return np.vstack([half, *mid, (half * np.array([1.0, -1.0, -1.0]))[::-1]])


@pytest.mark.parametrize("h, middle", [(20, False), (150, True), (1, True), (1, False)])
def test_half_turn_pairs_give_the_errors_of_the_parity_classes(h, middle):
    """Each pair entering through its first point is the same fit: weights equal within each pair only."""
    from gpcore.half_turn import parity

    L, lam = 8, 1e-3
    X = paired_set(h, 11, middle)
    n = len(X)
    w = np.random.default_rng(3).uniform(0.5, 1.5, n) * 4 * np.pi / n
    w = np.minimum(w, w[::-1])  # w_i = w_(n-1-i)
    t = np.random.default_rng(4).normal(size=(n, 3))
    ref = np.random.default_rng(6).normal(size=((L + 1) ** 2, 3))
    classes = sh_lsq.nested_lsq_errors(X, t, L, lam, ref, weights=w, classes=parity(L))
    paired = sh_lsq.nested_lsq_errors(X, t, L, lam, ref, weights=w, half_turn=True)
    np.testing.assert_allclose(paired, classes, rtol=1e-10)
    np.testing.assert_allclose(sh_lsq.nested_lsq_errors(X, t[:, 1], L, lam, ref[:, 1], half_turn=True),
                               sh_lsq.nested_lsq_errors(X, t[:, 1], L, lam, ref[:, 1], classes=parity(L)), rtol=1e-10)


def test_half_turn_checks_the_pairs_and_their_weights():
    from gpcore.half_turn import parity

    X = paired_set(30, 12, True)
    n, L = len(X), 4
    t, ref = np.ones(n), np.zeros((L + 1) ** 2)
    with pytest.raises(ValueError, match="not paired by the half turn"):
        sh_lsq.nested_lsq_errors(random_dirs(n, 13), t, L, 0.1, ref, half_turn=True)
    w = np.full(n, 4 * np.pi / n)
    w[0] *= 1.1
    with pytest.raises(ValueError, match="weights of the paired points"):
        sh_lsq.nested_lsq_errors(X, t, L, 0.1, ref, weights=w, half_turn=True)
    with pytest.raises(ValueError, match="give classes or half_turn"):
        sh_lsq.nested_lsq_errors(X, t, L, 0.1, ref, classes=parity(L), half_turn=True)
