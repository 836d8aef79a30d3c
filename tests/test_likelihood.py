"""Log likelihood (eqs 15, 22) and the profiled likelihood (eqs 24, 25)."""

import numpy as np
import pytest
from scipy import optimize, stats
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel

from gpcore import kernels, sphere
from gpcore.likelihood import (
    log_likelihood,
    log_likelihood_from_factor,
    profiled_log_likelihood,
    profiled_log_likelihood_from_factor,
)
from gpcore.regression import GaussianProcess, factorize


def _data(n=120, k=None, seed=0):
    rng = np.random.default_rng(seed)
    X = sphere.fibonacci_sphere(n) @ sphere.random_rotation(seed + 5).T
    base = np.exp(2.5 * X[:, 1]) + np.sin(3.0 * X[:, 2])
    if k is None:
        return X, base + 0.1 * rng.standard_normal(n)
    return X, base[:, None] * rng.uniform(0.3, 3.0, k) + 0.1 * rng.standard_normal((n, k))


KERNELS = [("ks", {"ls": 0.4}), ("kp0", {"ls": 0.9}), ("kp1", {"ls": 1.1}), ("kgd", {"sg": 1.6})]


@pytest.mark.parametrize("name,hyper", KERNELS)
@pytest.mark.parametrize("sf2", [0.05, 1.0, 7.0])
def test_eq15_matches_multivariate_normal(name, hyper, sf2):
    """Eq 15 with Q = sigma_f^2 (K + sn'^2 I) against scipy's dense Gaussian log-density."""
    k = kernels.make(name, **hyper)
    X, t = _data(n=90)
    sn, mu = 0.3, 1.25
    cov = sf2 * (k.gram(X) + sn**2 * np.eye(len(X)))
    ref = stats.multivariate_normal(mean=np.full(len(X), mu), cov=cov).logpdf(t)
    assert log_likelihood(k, sn, sf2, X, t, mean=mu) == pytest.approx(ref, rel=1e-11)
    ref0 = stats.multivariate_normal(mean=np.zeros(len(X)), cov=cov).logpdf(t)
    assert log_likelihood(k, sn, sf2, X, t) == pytest.approx(ref0, rel=1e-11)


@pytest.mark.parametrize("ls,sn,sf2", [(0.3, 0.1, 0.5), (0.7, 0.5, 2.0), (1.5, 0.05, 10.0)])
def test_matches_sklearn_log_marginal_likelihood(ls, sn, sf2):
    X, t = _data(n=140, seed=2)
    skk = ConstantKernel(sf2, "fixed") * RBF(ls, "fixed") + WhiteKernel(sf2 * sn**2, "fixed")
    sk = GaussianProcessRegressor(skk, alpha=0.0, optimizer=None, normalize_y=False).fit(X, t)
    ours = log_likelihood(kernels.make("ks", ls=ls), sn, sf2, X, t, mean=0.0)
    assert ours == pytest.approx(sk.log_marginal_likelihood_value_, rel=1e-8)
    # at sigma_f^2 of eq 24 the profiled likelihood is the same number
    gp = GaussianProcess(kernels.make("ks", ls=ls), sn, mean=0.0).fit(X, t)
    skk = ConstantKernel(gp.sigma_f2, "fixed") * RBF(ls, "fixed") + WhiteKernel(gp.sigma_f2 * sn**2, "fixed")
    sk = GaussianProcessRegressor(skk, alpha=0.0, optimizer=None, normalize_y=False).fit(X, t)
    prof = profiled_log_likelihood(kernels.make("ks", ls=ls), sn, X, t, mean=0.0)
    assert prof == pytest.approx(sk.log_marginal_likelihood_value_, rel=1e-8)


@pytest.mark.parametrize("name,hyper", KERNELS)
@pytest.mark.parametrize("mean", ["gls", "sample", 0.0, 2.0])
def test_eq25_is_eq15_at_eq24_and_eq24_is_the_maximum(name, hyper, mean):
    k = kernels.make(name, **hyper)
    X, t = _data(n=100, seed=4)
    sn = 0.2
    gp = GaussianProcess(k, sn, mean=mean).fit(X, t)
    prof = profiled_log_likelihood(k, sn, X, t, mean=mean)
    # the mean used by eq 25 is the one GaussianProcess uses: pass it as a number
    full = log_likelihood(k, sn, gp.sigma_f2, X, t, mean=gp.mean_value)
    assert prof == pytest.approx(full, rel=1e-12)
    for step in (1e-3, 1e-1, 1.0):
        for s in (np.exp(step), np.exp(-step)):
            assert log_likelihood(k, sn, gp.sigma_f2 * s, X, t, mean=gp.mean_value) < full
    # an independent 1-D search over ln sigma_f^2 finds eq 24
    res = optimize.minimize_scalar(
        lambda u: -log_likelihood(k, sn, np.exp(u), X, t, mean=gp.mean_value),
        bracket=(np.log(gp.sigma_f2) - 2, np.log(gp.sigma_f2) + 1),
        tol=1e-10,
    )
    assert np.exp(res.x) == pytest.approx(gp.sigma_f2, rel=1e-5)
    _, sf2 = profiled_log_likelihood_from_factor(factorize(k, sn, X), t, mean, return_sigma_f2=True)
    assert sf2 == pytest.approx(gp.sigma_f2, rel=1e-12)


def test_gls_mean_maximises_the_likelihood_over_constant_means():
    """Eq 11 is the ML estimate of a constant mean: every other constant scores lower."""
    k = kernels.make("kgd", sg=1.5)
    X, t = _data(n=100, seed=6)
    fact = factorize(k, 0.15, X)
    best = profiled_log_likelihood_from_factor(fact, t, "gls")
    fc = GaussianProcess(k, 0.15, "gls").fit(X, t).mean_value
    assert profiled_log_likelihood_from_factor(fact, t, fc) == pytest.approx(best, rel=1e-13)
    for d in (-1.0, -1e-2, 1e-2, 1.0):
        assert profiled_log_likelihood_from_factor(fact, t, fc + d) < best
    assert profiled_log_likelihood_from_factor(fact, t, "sample") <= best


@pytest.mark.parametrize("mean", ["gls", "sample", 0.5])
def test_vectorised_over_columns(mean):
    X, T = _data(n=110, k=6, seed=8)
    k = kernels.make("kp0", ls=0.6)
    prof = profiled_log_likelihood(k, 0.3, X, T, mean=mean)
    sf2 = np.linspace(0.5, 3.0, 6)
    full = log_likelihood(k, 0.3, sf2, X, T, mean=mean)
    assert prof.shape == full.shape == (6,)
    for j in range(6):
        p = profiled_log_likelihood(k, 0.3, X, T[:, j], mean=mean)
        assert isinstance(p, float)
        assert prof[j] == pytest.approx(p, rel=1e-13)
        assert full[j] == pytest.approx(log_likelihood(k, 0.3, sf2[j], X, T[:, j], mean=mean), rel=1e-13)
    # a scalar sigma_f2 broadcasts over columns
    np.testing.assert_allclose(
        log_likelihood(k, 0.3, 2.0, X, T, mean=mean),
        [log_likelihood(k, 0.3, 2.0, X, T[:, j], mean=mean) for j in range(6)],
        rtol=1e-13,
    )


def test_factor_from_distances_equals_factor_from_directions():
    X, T = _data(n=80, k=3)
    k = kernels.make("ks", ls=0.35)
    R = sphere.chordal_distances(X)
    a = profiled_log_likelihood_from_factor(factorize(k, 0.2, distances=R), T)
    b = profiled_log_likelihood(k, 0.2, X, T)
    np.testing.assert_allclose(a, b, rtol=1e-12)
    c = log_likelihood_from_factor(factorize(k, 0.2, distances=R), T, 1.5, mean="sample")
    np.testing.assert_allclose(c, log_likelihood(k, 0.2, 1.5, X, T, mean="sample"), rtol=1e-12)


@pytest.mark.parametrize("factor", [1e-8, 1e-4, 1e4, 1e8])
def test_scale_shifts_profiled_likelihood_by_a_constant(factor):
    """ln p(c t) = ln p(t) - n ln c for every hyperparameter: the argmax does not move."""
    X, t = _data(n=100, seed=9)
    n = len(X)
    grid = [(ls, sn) for ls in (0.2, 0.5, 1.0, 1.6) for sn in (0.05, 0.2, 0.6)]
    base = np.array([profiled_log_likelihood(kernels.make("kp0", ls=ls), sn, X, t) for ls, sn in grid])
    scaled = np.array(
        [profiled_log_likelihood(kernels.make("kp0", ls=ls), sn, X, factor * t) for ls, sn in grid]
    )
    np.testing.assert_allclose(scaled, base - n * np.log(factor), rtol=1e-12, atol=1e-9)
    assert np.argmax(scaled) == np.argmax(base)


def test_degenerate_and_invalid_input():
    X, t = _data(n=40)
    k = kernels.make("ks", ls=0.4)
    for mean in ("gls", "sample", 3.0):
        with pytest.raises(ValueError, match=r"column\(s\) \[1\]"):
            profiled_log_likelihood(k, 0.1, X, np.column_stack([t, np.full(40, 3.0)]), mean=mean)
    with pytest.raises(ValueError, match="unbounded"):
        profiled_log_likelihood(k, 0.1, X, np.zeros(40), mean=0.0)
    for bad in (0.0, -1.0, np.nan, [1.0, 2.0]):
        with pytest.raises(ValueError, match="sigma_f2"):
            log_likelihood(k, 0.1, bad, X, t)
    with pytest.raises(ValueError, match="noise_ratio"):
        profiled_log_likelihood(k, -0.1, X, t)
    with pytest.raises(ValueError, match="mean"):
        profiled_log_likelihood(k, 0.1, X, t, mean="mode")
    with pytest.raises(ValueError, match="t must have shape"):
        profiled_log_likelihood(k, 0.1, X, t[:10])
    with pytest.raises(ValueError, match="X"):
        log_likelihood(k, 0.1, 1.0, X * 1.01, t)
