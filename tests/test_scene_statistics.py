"""gpcore.scene_statistics on maps whose spectrum and power are known."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.special import eval_legendre

from gpcore import scene_statistics as st
from gpcore import sh
from gpcore.equirect import pixel_angles, pixel_directions, pixel_solid_angles


def _map_of_coefficients(coeffs, height):
    """The equirect map of a band-limited function with SH coefficients ``coeffs``."""
    d = pixel_directions(height, 2 * height).reshape(-1, 3)
    return sh.evaluate(np.asarray(coeffs, float), d).reshape(height, 2 * height)


def test_a_single_harmonic_has_all_its_power_in_its_degree():
    l, m = 5, -2
    c = np.zeros(sh.n_coefficients(8))
    c[sh.sh_index(l, m)] = 1.0
    C = st.power_spectrum(_map_of_coefficients(c, 128), 8)
    assert C[l] == pytest.approx(1.0 / (2 * l + 1), rel=2e-3)
    others = np.delete(C, l)
    assert others.max() < 1e-5 * C[l]


def test_a_band_limited_sum_gives_its_degree_powers():
    rng = np.random.default_rng(3)
    L = 6
    c = rng.normal(size=sh.n_coefficients(L))
    expected = np.array([np.sum(c[l * l : (l + 1) ** 2] ** 2) / (2 * l + 1) for l in range(L + 1)])
    C = st.power_spectrum(_map_of_coefficients(c, 128), 10)
    np.testing.assert_allclose(C[: L + 1], expected, rtol=5e-3)
    assert C[L + 1 :].max() < 1e-4 * expected.min()


def test_a_polar_cap_matches_its_legendre_spectrum():
    """A cap of angular radius a, value 1: c_l0 = 2 pi sqrt((2l+1)/(4 pi)) (P_{l-1}(cos a) - P_{l+1}(cos a)) / (2l+1)."""
    H = 512
    a = 85 * np.pi / H  # on a row boundary: the pixels hold exactly the cap
    theta, _ = pixel_angles(H, 2 * H)
    img = (theta <= a).astype(float)
    lmax = 12
    C = st.power_spectrum(img, lmax)
    l = np.arange(1, lmax + 1)
    x = np.cos(a)
    c = 2 * np.pi * np.sqrt((2 * l + 1) / (4 * np.pi)) * (eval_legendre(l - 1, x) - eval_legendre(l + 1, x)) / (2 * l + 1)
    exact = c * c / (2 * l + 1)
    big = exact > 1e-3 * exact.max()  # degrees near a zero of the cap's spectrum are compared absolutely
    np.testing.assert_allclose(C[1:][big], exact[big], rtol=0.03)
    np.testing.assert_allclose(C[1:][~big], exact[~big], atol=2e-3 * exact.max())
    # C_0 is the mean squared: (cap solid angle)^2 / (4 pi)
    assert C[0] == pytest.approx((2 * np.pi * (1 - x)) ** 2 / (4 * np.pi), rel=3e-3)


def test_area_average_keeps_the_power_and_refuses_odd_factors():
    rng = np.random.default_rng(0)
    img = rng.gamma(0.5, size=(64, 128))
    small = st.area_average(img, 16)
    assert small.shape == (16, 32)
    total = lambda m: np.sum(m * pixel_solid_angles(*m.shape))  # noqa: E731
    assert total(small) == pytest.approx(total(img), rel=1e-12)
    assert st.area_average(img, 64) is not None and st.area_average(img, 128).shape == img.shape
    with pytest.raises(ValueError, match="multiple"):
        st.area_average(img, 24)


def test_slope_of_a_power_law_and_of_a_flat_spectrum():
    l = np.arange(0, 49, dtype=float)
    C = np.r_[1.0, l[1:] ** -2.5]
    assert st.spectrum_slope(C, 4, 48) == pytest.approx(-2.5, abs=1e-12)
    assert st.spectrum_slope(np.ones(49), 4, 48) == pytest.approx(0.0, abs=1e-12)
    assert np.isnan(st.spectrum_slope(np.r_[np.ones(10), np.zeros(39)], 4, 48))
    with pytest.raises(ValueError, match="lmax"):
        st.spectrum_slope(np.ones(20), 4, 48)


def test_high_frequency_fraction():
    C = np.zeros(49)
    C[1:16] = 1.0
    C[16:] = 3.0  # 33 degrees at 3 against 15 at 1
    assert st.high_frequency_fraction(C, 16, 48) == pytest.approx(99 / 114)
    assert st.high_frequency_fraction(np.r_[5.0, np.zeros(48)]) != st.high_frequency_fraction(np.r_[5.0, np.zeros(48)])


def test_peak_to_median_and_brightest_share_of_a_lamp():
    H = 64
    img = np.ones((H, 2 * H))
    img[H // 2, H] = 1e6  # one bright pixel near the equator
    w = pixel_solid_angles(H, 2 * H)
    assert st.peak_to_median(img) == pytest.approx(1e6)
    lamp = 1e6 * w[H // 2, H]
    share = st.brightest_share(img, fraction=w[H // 2, H] / (4 * np.pi))
    assert share == pytest.approx(lamp / (lamp + w.sum() - w[H // 2, H]), rel=1e-12)
    # a constant map: the brightest x % of the solid angle holds x % of the power
    assert st.brightest_share(np.full((H, 2 * H), 2.0), 1e-3) == pytest.approx(1e-3, rel=1e-9)
    assert np.isnan(st.brightest_share(np.zeros((H, 2 * H))))


def test_log_histogram_counts_solid_angle():
    H = 32
    theta, _ = pixel_angles(H, 2 * H)
    img = np.where(theta < np.pi / 2, 100.0, 1.0)  # upper hemisphere 1e2, lower 1e0
    hist = st.log_luminance_histogram(img, np.linspace(-1, 3, 5))  # bins [-1,0), [0,1), [1,2), [2,3]
    np.testing.assert_allclose(hist, [0.0, 0.5, 0.0, 0.5], atol=1e-12)
    img[0] = 0.0  # black pixels are not counted
    assert st.log_luminance_histogram(img, [-1, 3]).sum() < 0.5 + 1e-12 + 0.5


def test_source_dominated_rule():
    assert st.source_dominated(0.5, -0.2)
    assert not st.source_dominated(0.5, -1.0)
    assert not st.source_dominated(0.1, -0.2)


@pytest.mark.parametrize("bad, match", [
    (np.ones((4, 4)), "equirect map"),
    (np.full((4, 8), np.nan), "non-finite"),
    (-np.ones((4, 8)), "negative"),
])
def test_bad_maps_are_refused(bad, match):
    with pytest.raises(ValueError, match=match):
        st.peak_to_median(bad)
    if match != "negative":  # the spectrum of a real map may be taken whatever its sign
        with pytest.raises(ValueError, match=match):
            st.power_spectrum(bad, 2)
