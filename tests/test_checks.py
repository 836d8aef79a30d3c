"""gpcore._checks (the argument checks the gpcore modules share) and gpcore's imports."""


import numpy as np
import pytest

from gpcore import _checks as checks


@pytest.mark.parametrize("value, kw, expected", [
    (3, {}, 3), (np.int64(0), {}, 0), (5, {"low": 5}, 5),
    (1.5e6, {"low": 1, "integral_float": True}, 1_500_000), (np.float64(4.0), {"integral_float": True}, 4),
])
def test_check_integer_accepts(value, kw, expected):
    out = checks.check_integer(value, "n", **kw)
    assert out == expected and type(out) is int


@pytest.mark.parametrize("value, kw, words", [
    (-1, {}, "lmax must be a non-negative integer"),
    (0, {"low": 1}, "lmax must be a positive integer"),
    (4, {"low": 5}, "lmax must be an integer >= 5"),
    (2.0, {}, "lmax"), (True, {}, "lmax"), ("3", {}, "lmax"), (None, {}, "lmax"),
    (2.5, {"integral_float": True}, "lmax"), (np.nan, {"integral_float": True}, "lmax"),
    (np.inf, {"integral_float": True}, "lmax"), (True, {"integral_float": True}, "lmax"),
])
def test_check_integer_rejects_naming_the_argument(value, kw, words):
    with pytest.raises(ValueError, match=words):
        checks.check_integer(value, "lmax", **kw)


def test_check_nonnegative():
    assert checks.check_nonnegative(0, "x") == 0.0 and checks.check_nonnegative(np.float64(0.5), "x") == 0.5
    for bad in (-0.1, np.nan, np.inf, "0.1", True, None, np.array([0.1])):
        with pytest.raises(ValueError, match="noise_ratio"):
            checks.check_nonnegative(bad, "noise_ratio")
    with pytest.raises(ValueError, match=r"shift .*\(kernel ks\)"):
        checks.check_nonnegative(-1.0, "shift", context="kernel ks")


def test_array_checks_name_the_argument():
    with pytest.raises(ValueError, match="dirs must hold at least one direction"):
        checks.check_unit_vectors(np.zeros((0, 3)), nonempty=True)
    assert checks.check_unit_vectors(np.zeros((0, 3))).shape == (0, 3)
    with pytest.raises(ValueError, match=r"values must have shape \(4,\) or \(4, k\), got"):
        checks.check_values(np.ones(3), 4, "values")
    assert checks.check_values(np.ones((4, 0)), 4, "values").shape == (4, 0)
    with pytest.raises(ValueError, match=r"t must have shape \(4,\) or \(4, k\) with k >= 1"):
        checks.check_targets(np.ones((4, 0)), 4)
    t2, one = checks.check_targets(np.arange(4.0), 4)
    assert t2.shape == (4, 1) and one
    with pytest.raises(ValueError, match="values has 1 non-finite"):
        checks.check_values([1.0, np.nan], 2, "values")
    np.testing.assert_array_equal(checks.check_weights(None, 4), np.full(4, np.pi))
    with pytest.raises(ValueError, match="weights must be > 0"):
        checks.check_weights(np.array([1.0, 0.0]), 2, positive=True)
    assert checks.check_weights(np.array([1.0, -1.0]), 2)[1] == -1.0
    with pytest.raises(ValueError, match="a must be a 1-D array of at least 3"):
        checks.check_vector(np.ones(2), "a", min_length=3)
    with pytest.raises(ValueError, match="a must be finite"):
        checks.check_vector([1.0, np.inf], "a")
    with pytest.raises(ValueError, match="A must be a square matrix"):
        checks.check_square_matrix(np.ones((2, 3)), "A")
    with pytest.raises(ValueError, match=r"A has non-finite entries \(n=2\)"):
        checks.check_square_matrix(np.array([[1.0, np.nan], [0.0, 1.0]]), "A")
    with pytest.raises(ValueError, match="R must be a proper rotation"):
        checks.check_rotation(np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(ValueError, match="rotation must be a finite"):
        checks.check_rotation(np.eye(2), "rotation")
    c, lmax = checks.check_sh_coefficients(np.zeros((9, 2)))
    assert lmax == 2 and c.shape == (9, 2)
    with pytest.raises(ValueError, match="coeffs must have 1 to 2 dimension"):
        checks.check_sh_coefficients(np.zeros((4, 1, 1)), max_ndim=2)
    with pytest.raises(ValueError, match="square number"):
        checks.check_sh_coefficients(np.zeros(5))


def test_check_mean_and_kernel():
    from gpcore.kernels import make

    assert checks.check_mean("gls") == "gls" and checks.check_mean(2) == 2.0
    for bad in ("median", np.nan, None, True):
        with pytest.raises(ValueError, match="mean"):
            checks.check_mean(bad)
    k = make("ks", ls=0.2)
    assert checks.check_kernel(k) is k
    with pytest.raises(ValueError, match="kernel must be a gpcore.kernels.Kernel, got str"):
        checks.check_kernel("ks")


def test_lower_precision_directions_are_renormalised_in_float64():
    check_unit_vectors = checks.check_unit_vectors

    X = np.random.default_rng(1).standard_normal((50, 3))
    X /= np.linalg.norm(X, axis=1, keepdims=True)
    d32 = check_unit_vectors(X.astype(np.float32))
    assert d32.dtype == np.float64 and np.abs(np.einsum("ij,ij->i", d32, d32) - 1.0).max() < 1e-15
    np.testing.assert_allclose(d32, X, atol=1e-7)
    # float64 input: values returned as given, bit for bit
    np.testing.assert_array_equal(check_unit_vectors(X), X)
