"""Tests of gpcore.sh against an independent numpy implementation and exact quadratures."""

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from scipy.special import eval_legendre, roots_legendre, sph_harm_y

from gpcore import sh
from gpcore.equirect import EquirectLookup
from gpcore.sphere import directions_from_angles, fibonacci_sphere, random_rotation

FOUR_PI = 4.0 * np.pi


# ----------------------------------------------------------------- independent oracle


def oracle_real_sh(lmax, dirs):
    """Real orthonormal SH by the normalised associated-Legendre recurrence.

    ``Pbar_l^m = N_l^m P_l^m`` (no Condon-Shortley phase):
    ``Pbar_0^0 = 1/sqrt(4 pi)``, ``Pbar_m^m = sqrt((2m+1)/(2m)) sin(t) Pbar_{m-1}^{m-1}``,
    ``Pbar_{m+1}^m = sqrt(2m+3) z Pbar_m^m``,
    ``Pbar_l^m = a (z Pbar_{l-1}^m - b Pbar_{l-2}^m)`` with
    ``a = sqrt((4l^2-1)/(l^2-m^2))``, ``b = sqrt(((l-1)^2-m^2)/(4(l-1)^2-1))``;
    then ``Y_l^0 = Pbar_l^0``, ``Y_l^{+-m} = sqrt(2) Pbar_l^m (cos | sin)(m phi)``.
    """
    x, y, z = np.asarray(dirs, dtype=np.float64).T
    phi = np.arctan2(y, x)
    s = np.hypot(x, y)  # sin(theta); sqrt(1 - z^2) loses all digits next to the poles
    out = np.zeros((len(z), (lmax + 1) ** 2))
    pmm = np.full(len(z), np.sqrt(1.0 / FOUR_PI))
    for m in range(lmax + 1):
        if m > 0:
            pmm = np.sqrt((2 * m + 1) / (2 * m)) * s * pmm
        p = {m: pmm}
        if m + 1 <= lmax:
            p[m + 1] = np.sqrt(2 * m + 3) * z * pmm
        for l in range(m + 2, lmax + 1):
            a = np.sqrt((4 * l * l - 1) / (l * l - m * m))
            b = np.sqrt(((l - 1) ** 2 - m * m) / (4 * (l - 1) ** 2 - 1))
            p[l] = a * (z * p[l - 1] - b * p[l - 2])
        for l in range(m, lmax + 1):
            if m == 0:
                out[:, l * l + l] = p[l]
            else:
                out[:, l * l + l + m] = np.sqrt(2.0) * p[l] * np.cos(m * phi)
                out[:, l * l + l - m] = np.sqrt(2.0) * p[l] * np.sin(m * phi)
    return out


def random_dirs(n, seed):
    d = np.random.default_rng(seed).normal(size=(n, 3))
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def special_dirs():
    """Both poles, points on the equator (incl. the axes) and next to the poles."""
    eq = directions_from_angles(np.full(8, np.pi / 2), np.arange(8) * np.pi / 4)
    near = directions_from_angles(np.array([1e-9, np.pi - 1e-9, 1e-4]), np.array([0.3, 2.0, 5.0]))
    return np.vstack([[[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]], eq, near])


def gauss_product_grid(nodes_theta, nodes_phi):
    """Gauss-Legendre in cos(theta) x trapezoid in phi: exact for SH products of
    degree <= 2 nodes_theta - 1 whose azimuthal frequency is < nodes_phi."""
    z, wz = roots_legendre(nodes_theta)
    phi = np.arange(nodes_phi) * (2.0 * np.pi / nodes_phi)
    zz, pp = np.meshgrid(z, phi, indexing="ij")
    s = np.sqrt(1.0 - zz**2)
    dirs = np.column_stack([(s * np.cos(pp)).ravel(), (s * np.sin(pp)).ravel(), zz.ravel()])
    w = np.repeat(wz, nodes_phi) * (2.0 * np.pi / nodes_phi)
    return dirs, w


def exact_grid(degree):
    """A product grid integrating every spherical polynomial of degree <= ``degree``."""
    return gauss_product_grid(degree // 2 + 1, degree + 1)


# ------------------------------------------------------------- the oracle is right


def test_oracle_closed_forms_degree_0_to_2():
    d = np.vstack([random_dirs(50, 0), special_dirs()])
    x, y, z = d.T
    c1 = np.sqrt(3 / FOUR_PI)
    c2 = np.sqrt(15 / FOUR_PI)
    expected = np.column_stack(
        [
            np.full(len(d), 1 / np.sqrt(FOUR_PI)),
            c1 * y, c1 * z, c1 * x,
            c2 * x * y, c2 * y * z, np.sqrt(5 / (16 * np.pi)) * (3 * z * z - 1),
            c2 * x * z, c2 / 2 * (x * x - y * y),
        ]
    )  # fmt: skip
    np.testing.assert_allclose(oracle_real_sh(2, d), expected, atol=1e-14)


def test_oracle_matches_scipy_complex_harmonics():
    # real Y_l^{+-m} = sqrt(2) (-1)^m (Re | Im) Y_l^m(complex, with Condon-Shortley phase)
    lmax = 8
    d = np.vstack([random_dirs(40, 1), special_dirs()])
    theta = np.arctan2(np.hypot(d[:, 0], d[:, 1]), d[:, 2])  # accurate at the poles
    phi = np.arctan2(d[:, 1], d[:, 0])
    ref = np.zeros((len(d), (lmax + 1) ** 2))
    for l in range(lmax + 1):
        for m in range(-l, l + 1):
            yc = sph_harm_y(l, abs(m), theta, phi)
            if m == 0:
                ref[:, l * l + l] = yc.real
            else:
                part = yc.real if m > 0 else yc.imag
                ref[:, l * l + l + m] = np.sqrt(2) * (-1) ** abs(m) * part
    np.testing.assert_allclose(oracle_real_sh(lmax, d), ref, atol=1e-13)


# ------------------------------------------------------------------------ real_sh


@pytest.mark.parametrize("lmax", [0, 1, 2, 7, 20, 50])
def test_real_sh_matches_oracle(lmax):
    d = np.vstack([random_dirs(200, lmax), special_dirs()])
    B = sh.real_sh(lmax, d)
    assert B.shape == (len(d), (lmax + 1) ** 2) and B.dtype == np.float64
    np.testing.assert_allclose(B, oracle_real_sh(lmax, d), rtol=0, atol=1e-10)


def test_real_sh_sign_convention_degree_1():
    # Y_1^-1 ~ +y, Y_1^0 ~ +z, Y_1^1 ~ +x : no Condon-Shortley sign
    B = sh.real_sh(1, np.eye(3))
    c = np.sqrt(3 / FOUR_PI)
    np.testing.assert_allclose(B[:, 1:], c * np.array([[0, 0, 1], [1, 0, 0], [0, 1, 0]]), atol=1e-15)


def test_real_sh_prefix_property_and_float32_input():
    d = random_dirs(30, 3)
    B10, B4 = sh.real_sh(10, d), sh.real_sh(4, d)
    np.testing.assert_array_equal(B10[:, :25], B4)
    # float32 input is promoted to float64; Y is evaluated at x / |x| (float32 rows are
    # unit only to ~1e-7, within check_unit_vectors' tolerance)
    d32 = d.astype(np.float32)
    B32 = sh.real_sh(10, d32)
    assert B32.dtype == np.float64
    d64 = d32.astype(np.float64)
    d64 /= np.linalg.norm(d64, axis=1, keepdims=True)
    np.testing.assert_allclose(B32, oracle_real_sh(10, d64), rtol=0, atol=1e-12)


def test_real_sh_is_thread_safe():
    dirs = [random_dirs(3000, 10 + i) for i in range(6)]
    serial = [sh.real_sh(30, d) for d in dirs]
    with ThreadPoolExecutor(max_workers=3) as pool:
        parallel = list(pool.map(lambda d: sh.real_sh(30, d), dirs))
    for a, b in zip(serial, parallel):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("lmax", [5, 20])
def test_orthonormality_under_exact_quadrature(lmax):
    dirs, w = exact_grid(2 * lmax)
    B = sh.real_sh(lmax, dirs)
    gram = B.T @ (w[:, None] * B)
    np.testing.assert_allclose(gram, np.eye(len(gram)), rtol=0, atol=1e-12)


def test_addition_theorem_eq28():
    lmax = 50
    x = np.vstack([random_dirs(300, 4), special_dirs()])
    y = np.vstack([random_dirs(300, 5), special_dirs()[::-1]])
    y[:3] = x[:3]  # x . y = 1
    y[3:6] = -x[3:6]  # x . y = -1
    Bx, By = sh.real_sh(lmax, x), sh.real_sh(lmax, y)
    cosine = np.clip(np.einsum("ij,ij->i", x, y), -1, 1)
    deg = sh.degree_of_index(lmax)
    sums = np.zeros((len(x), lmax + 1))
    np.add.at(sums.T, deg, (Bx * By).T)
    for l in range(lmax + 1):
        np.testing.assert_allclose(
            sums[:, l], (2 * l + 1) / FOUR_PI * eval_legendre(l, cosine), rtol=0, atol=1e-10
        )


# --------------------------------------------------------------------- indexing


def test_indexing_helpers():
    lmax = 6
    assert sh.n_coefficients(lmax) == 49
    ls = np.concatenate([[l] * (2 * l + 1) for l in range(lmax + 1)])
    ms = np.concatenate([np.arange(-l, l + 1) for l in range(lmax + 1)])
    idx = sh.sh_index(ls, ms)
    np.testing.assert_array_equal(idx, np.arange(49))
    np.testing.assert_array_equal(sh.degree_of_index(lmax), ls)
    assert sh.sh_index(3, -2) == 10 and isinstance(sh.sh_index(3, -2), int)
    assert sh.sh_index(np.int64(0), 0) == 0


# ------------------------------------------------------------ IPI and synthesis


def band_limited(lmax, seed, k=None):
    shape = ((lmax + 1) ** 2,) if k is None else ((lmax + 1) ** 2, k)
    return np.random.default_rng(seed).normal(size=shape)


def test_ipi_exact_with_exact_quadrature():
    lf, lmax = 8, 12  # f of degree 8 projected up to 12: the tail must vanish
    c = band_limited(lf, 6)
    dirs, w = exact_grid(lf + lmax)
    values = oracle_real_sh(lf, dirs) @ c
    got = sh.ipi_coefficients(dirs, values, lmax, weights=w)
    expected = np.concatenate([c, np.zeros((lmax + 1) ** 2 - len(c))])
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)


def test_ipi_constant_gives_f00():
    # f = f_c  ->  f_00 = 2 sqrt(pi) f_c (Section 5.3), every other coefficient ~ 0
    dirs, w = exact_grid(20)
    c = sh.ipi_coefficients(dirs, np.full(len(dirs), 3.0), 10, weights=w)
    assert c[0] == pytest.approx(2 * np.sqrt(np.pi) * 3.0, rel=1e-14)
    np.testing.assert_allclose(c[1:], 0.0, atol=1e-13)


def test_ipi_multi_column_equals_columns_and_default_weights():
    dirs = fibonacci_sphere(1500)
    values = np.random.default_rng(7).normal(size=(1500, 3))
    multi = sh.ipi_coefficients(dirs, values, 9)
    assert multi.shape == (100, 3)
    for j in range(3):
        col = sh.ipi_coefficients(dirs, values[:, j], 9)
        np.testing.assert_allclose(multi[:, j], col, rtol=1e-13, atol=1e-14)
    by_hand = oracle_real_sh(9, dirs).T @ values * (FOUR_PI / 1500)
    np.testing.assert_allclose(multi, by_hand, rtol=1e-12, atol=1e-13)


def test_ipi_converges_on_fibonacci_points():
    lmax = 8
    c = band_limited(lmax, 8)
    ns = [500, 2000, 8000, 32000]
    errs = []
    for n in ns:
        d = fibonacci_sphere(n)
        errs.append(np.linalg.norm(sh.ipi_coefficients(d, oracle_real_sh(lmax, d) @ c, lmax) - c))
    errs = np.array(errs) / np.linalg.norm(c)
    assert np.all(np.diff(errs) < 0)
    slope = np.polyfit(np.log(ns), np.log(errs), 1)[0]
    assert slope < -1.0  # QMC on a smooth integrand beats MC's n^-1/2 clearly (measured ~ -1.5)
    assert errs[-1] < 1e-4


def test_evaluate_round_trip_and_blocks(monkeypatch):
    lmax = 10
    c = band_limited(lmax, 9, k=2)
    dirs, w = exact_grid(2 * lmax)
    f = sh.evaluate(c, dirs)
    np.testing.assert_allclose(f, oracle_real_sh(lmax, dirs) @ c, rtol=1e-12, atol=1e-12)
    rec = sh.ipi_coefficients(dirs, f, lmax, weights=w)
    np.testing.assert_allclose(rec, c, rtol=0, atol=1e-12)
    test_dirs = np.vstack([random_dirs(500, 10), special_dirs()])
    np.testing.assert_allclose(sh.evaluate(rec, test_dirs), sh.evaluate(c, test_dirs), atol=1e-11)
    # tiny blocks: many row blocks inside evaluate/ipi must give the same result
    monkeypatch.setattr(sh, "_BLOCK_BYTES", 8 * 121 * 37)
    np.testing.assert_allclose(sh.evaluate(c, dirs), f, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(sh.ipi_coefficients(dirs, f, lmax, weights=w), rec, atol=1e-13)
    assert sh.evaluate(c[:, 0], dirs).shape == (len(dirs),)


# ------------------------------------------------------------------- reference


class RecordingLookup:
    """Wraps a lookup and records the points it is asked for."""

    def __init__(self, f):
        self.f, self.seen = f, []

    def __call__(self, d):
        self.seen.append(np.array(d))
        return self.f(d)


@pytest.fixture(scope="module")
def image_lookup():
    rng = np.random.default_rng(11)
    return EquirectLookup(rng.random((32, 64)))


def test_reference_uses_the_fibonacci_points_chunk_by_chunk(image_lookup):
    n, lmax = 10007, 12
    look = RecordingLookup(image_lookup)
    chunked = sh.reference_coefficients(look, lmax, n, chunk=997)
    assert max(len(s) for s in look.seen) == 997
    pts = fibonacci_sphere(n)
    np.testing.assert_array_equal(np.vstack(look.seen), pts)  # same points, bit for bit
    whole = sh.reference_coefficients(image_lookup, lmax, n, chunk=n)
    direct = sh.ipi_coefficients(pts, image_lookup(pts), lmax)
    scale = np.linalg.norm(direct)
    for other in (whole, sh.reference_coefficients(image_lookup, lmax, n, chunk=3001)):
        assert np.linalg.norm(chunked - other) < 1e-13 * scale
    assert np.linalg.norm(whole - direct) < 1e-13 * scale


def test_reference_with_rotation_and_colour(image_lookup):
    n, lmax = 5001, 6
    R = random_rotation(3)
    rgb = EquirectLookup(np.random.default_rng(12).random((16, 32, 3)))
    got = sh.reference_coefficients(rgb, lmax, n, chunk=1234, rotation=R)
    pts = fibonacci_sphere(n) @ R.T
    direct = sh.ipi_coefficients(pts, rgb(pts), lmax)
    assert got.shape == (49, 3)
    assert np.linalg.norm(got - direct) < 1e-13 * np.linalg.norm(direct)


def test_reference_converges_on_band_limited_function():
    lmax = 6
    c = band_limited(lmax, 13)
    f = lambda d: oracle_real_sh(lmax, d) @ c  # noqa: E731
    ns = (1000, 10000, 100000)
    errs = [np.linalg.norm(sh.reference_coefficients(f, lmax, n, chunk=4000) - c) for n in ns]
    errs = np.array(errs) / np.linalg.norm(c)
    assert errs[1] < errs[0] / 10 and errs[2] < errs[1] / 10
    assert errs[2] < 1e-5
    # accepts a count written as a float, e.g. n = 1.5e6 in a config
    np.testing.assert_array_equal(
        sh.reference_coefficients(f, 2, 1e3), sh.reference_coefficients(f, 2, 1000)
    )


# ------------------------------------------------------------------- bad inputs

GOOD = random_dirs(10, 14)


def ref(**kw):
    """reference_coefficients with valid defaults, overridden by ``kw``."""
    args = {"lookup": lambda d: d[:, 0], "lmax": 2, "n": 100} | kw
    return sh.reference_coefficients(**args)


@pytest.mark.parametrize(
    "call, word",
    [
        (lambda: sh.real_sh(-1, GOOD), "lmax"),
        (lambda: sh.real_sh(2.0, GOOD), "lmax"),
        (lambda: sh.real_sh(True, GOOD), "lmax"),
        (lambda: sh.n_coefficients(-3), "lmax"),
        (lambda: sh.degree_of_index(1.5), "lmax"),
        (lambda: sh.real_sh(3, GOOD * 1.1), "dirs"),
        (lambda: sh.real_sh(3, GOOD[:, :2]), "dirs"),
        (lambda: sh.real_sh(3, np.vstack([GOOD, [[np.nan, 0, 0]]])), "dirs"),
        (lambda: sh.sh_index(2, 3), "m"),
        (lambda: sh.sh_index(-1, 0), "l"),
        (lambda: sh.sh_index(1.0, 0), "l"),
        (lambda: sh.ipi_coefficients(GOOD, np.ones(9), 2), "values"),
        (lambda: sh.ipi_coefficients(GOOD, np.ones((10, 2, 2)), 2), "values"),
        (lambda: sh.ipi_coefficients(GOOD, np.r_[np.ones(9), np.inf], 2), "values"),
        (lambda: sh.ipi_coefficients(GOOD, np.ones(10), 2, weights=np.ones(9)), "weights"),
        (lambda: sh.ipi_coefficients(GOOD, np.ones(10), 2, weights=np.r_[np.ones(9), -np.inf]), "weights"),
        (lambda: sh.ipi_coefficients(np.zeros((0, 3)), np.ones(0), 2), "dirs"),
        (lambda: sh.evaluate(np.ones(5), GOOD), "coeffs"),
        (lambda: sh.evaluate(np.ones(0), GOOD), "coeffs"),
        (lambda: sh.evaluate(np.ones((4, 2, 2)), GOOD), "coeffs"),
        (lambda: sh.evaluate(np.r_[np.ones(3), np.nan], GOOD), "coeffs"),
        (lambda: sh.evaluate(np.ones(4), GOOD * 2), "dirs"),
        (lambda: ref(lookup="not callable"), "lookup"),
        (lambda: ref(n=0), "n"),
        (lambda: ref(n=10.5), "n"),
        (lambda: ref(chunk=0), "chunk"),
        (lambda: ref(rotation=np.eye(2)), "rotation"),
        (lambda: ref(rotation=-np.eye(3)), "rotation"),
        (lambda: ref(rotation=2 * np.eye(3)), "rotation"),
        (lambda: ref(lookup=lambda d: d[:-1, 0]), "lookup"),
        (lambda: ref(lookup=lambda d: d[:, 0] / 0.0), "lookup"),
        (lambda: ref(lmax=-1), "lmax"),
        (lambda: ref(lookup=lambda d: d[:, 0] if len(d) == 60 else d[:, :2], chunk=60), "lookup"),
        (lambda: ref(n=np.nan), "n"),
    ],
)
def test_bad_inputs_raise_value_error_naming_the_argument(call, word):
    with np.errstate(divide="ignore", invalid="ignore"), pytest.raises(ValueError, match=word):
        call()


def test_ipi_with_a_given_basis_equals_the_block_wise_projection():
    X = fibonacci_sphere(300)
    t = np.random.default_rng(0).normal(size=(300, 4))
    B = sh.real_sh(7, X)
    np.testing.assert_allclose(sh.ipi_coefficients(X, t, 7, basis=B), sh.ipi_coefficients(X, t, 7), rtol=1e-12, atol=1e-14)
    with pytest.raises(ValueError, match="basis must be"):
        sh.ipi_coefficients(X, t, 6, basis=B)
