"""gpcore.band_limit: prefilters on the sphere and resampling of equirect maps."""

from __future__ import annotations

import numpy as np
import pytest

from gpcore import sh
from gpcore.band_limit import prefilter, resample
from gpcore.equirect import pixel_angles, pixel_directions, pixel_solid_angles
from gpcore.scene_statistics import power_spectrum
from gpcore.sphere import directions_from_angles


def _harmonic_map(l, m, height):
    c = np.zeros(sh.n_coefficients(l))
    c[sh.sh_index(l, m)] = 1.0
    return sh.evaluate(c, pixel_directions(height, 2 * height).reshape(-1, 3)).reshape(height, 2 * height)


def _power(img):
    return float(np.sum(img * pixel_solid_angles(*img.shape[:2])))


@pytest.mark.parametrize("kind", ["gaussian", "box"])
def test_a_constant_map_stays_constant(kind):
    img = np.full((32, 64, 3), 2.5)
    np.testing.assert_allclose(prefilter(img, kind, 7.0), img, rtol=1e-12)


@pytest.mark.parametrize("m", [0, 3, 10])
def test_gaussian_damps_a_harmonic_like_the_heat_kernel(m):
    """A spherical Gaussian of small width s multiplies degree l by ~exp(-l(l+1) s^2 / 2)."""
    l, deg, H = 10, 3.0, 256
    s = np.radians(deg)
    img = _harmonic_map(l, m, H)
    out = prefilter(img, "gaussian", deg)
    C0, C1 = power_spectrum(img, l + 2), power_spectrum(out, l + 2)
    expected = np.exp(-l * (l + 1) * s * s)  # power: the amplitude factor squared
    assert C1[l] / C0[l] == pytest.approx(expected, rel=0.005)
    assert np.delete(C1, l).max() < 1e-5 * C1[l]  # the filter is isotropic: no power moves degree


def test_gaussian_keeps_the_total_power_of_a_smooth_map():
    H = 64
    theta, phi = pixel_angles(H, 2 * H)
    img = 1.0 + np.cos(theta) ** 2 + 0.5 * np.sin(theta) * np.cos(3 * phi)
    assert _power(prefilter(img, "gaussian", 5.0)) == pytest.approx(_power(img), rel=1e-4)


def test_box_spreads_a_point_over_a_cap_of_half_its_width():
    H, deg = 180, 10.0
    img = np.zeros((H, 2 * H))
    img[H // 2, H // 2] = 1.0  # a pixel on the equator
    out = prefilter(img, "box", deg)
    d = pixel_directions(H, 2 * H)
    centre = d[H // 2, H // 2]
    dist = np.degrees(np.arccos(np.clip(d @ centre, -1, 1)))
    pixel = 180.0 / H
    assert np.abs(out[dist > deg / 2 + 1.5 * pixel]).max() < 1e-12 * out.max()  # 0 up to FFT rounding
    assert out[dist < deg / 2 - 1.5 * pixel].min() > 1e-3 * out.max()


def test_filters_cross_the_poles_and_stay_finite():
    H = 32
    theta, _ = pixel_angles(H, 2 * H)
    img = np.where(theta < 0.2, 10.0, 1.0)  # a bright polar cap
    for kind, deg in (("gaussian", 20.0), ("box", 400.0)):  # the box covers every row
        out = prefilter(img, kind, deg)
        assert np.isfinite(out).all()
        assert out.min() >= 1.0 - 1e-12 and out.max() <= 10.0 + 1e-12
    # a polar cap centred on the pole stays a set of rings
    out = prefilter(img, "gaussian", 15.0)
    np.testing.assert_allclose(out[0], out[0].mean(), rtol=1e-9)


def test_zero_width_is_the_identity_and_bad_arguments_are_named():
    img = np.random.default_rng(0).uniform(size=(8, 16))
    np.testing.assert_array_equal(prefilter(img, "box", 0.0), img)
    with pytest.raises(ValueError, match="kind"):
        prefilter(img, "median", 1.0)
    with pytest.raises(ValueError, match="degrees"):
        prefilter(img, "gaussian", -1.0)
    with pytest.raises(ValueError, match="equirect"):
        prefilter(np.ones((8, 8)), "gaussian", 1.0)
    with pytest.raises(ValueError, match="height"):
        resample(img, 0)


def test_resample_down_keeps_power_and_up_interpolates():
    rng = np.random.default_rng(1)
    img = rng.gamma(1.0, size=(64, 128, 3))
    down = resample(img, 16)
    assert down.shape == (16, 32, 3)
    for c in range(3):
        assert _power(down[..., c]) == pytest.approx(_power(img[..., c]), rel=1e-12)
    # a smooth map upsampled (bilinear) agrees with the map at the new pixel centres
    f = lambda d: 1.0 + d[..., 2] ** 2 + 0.3 * d[..., 0]  # noqa: E731
    small = f(pixel_directions(32, 64))
    up = resample(small, 96)
    np.testing.assert_allclose(up, f(pixel_directions(96, 192)), atol=5e-3)
    assert resample(small, 24).shape == (24, 48)  # not an integer factor: bilinear
    np.testing.assert_array_equal(resample(small, 32), small)


def test_directions_helper_matches_the_grid():  # the test helper's geometry is the module's
    theta, phi = pixel_angles(4, 8)
    np.testing.assert_allclose(directions_from_angles(theta, phi), pixel_directions(4, 8))


# ---- the band limit of SH coefficients


def test_coefficient_band_limit_of_exactly_band_limited_coefficients():
    from gpcore.band_limit import coefficient_band_limit

    rng = np.random.default_rng(3)
    c = np.zeros((7 + 1) ** 2)
    c[: (3 + 1) ** 2] = rng.normal(size=16)  # degrees 0..3 only
    assert coefficient_band_limit(c, 0.0) == 3
    c2 = c.copy()
    c2[60] = 1e-7 * np.linalg.norm(c)  # 1e-14 of the energy at degree 7
    assert coefficient_band_limit(c2, 1e-12) == 3 and coefficient_band_limit(c2, 0.0) == 7
    np.testing.assert_array_equal(coefficient_band_limit(np.stack([c, c2, np.zeros_like(c)], axis=1), 0.0), [3, 7, 0])
    for bad in (np.ones(5), np.full(4, np.nan)):
        with pytest.raises(ValueError, match=r"\(lmax\+1\)\^2 rows"):
            coefficient_band_limit(bad, 1e-8)
    with pytest.raises(ValueError, match="tolerance"):
        coefficient_band_limit(c, 1.0)


def test_a_constant_maps_band_limit_is_zero_at_the_default_tolerance():
    """The quadrature of a constant map leaves ~1e-10 of its energy above degree 0 (not exactly 0):
    the schema's default tolerance 1e-8 reads it as band limit 0, a harmonic of degree 2 as 2."""
    from gpcore.band_limit import coefficient_band_limit

    y = np.ones((32, 64))
    assert coefficient_band_limit(sh.equirect_quadrature_coefficients(y, 8, nodes=2), 1e-8) == 0
    d = pixel_directions(32, 64)
    y2 = 1.0 + 0.5 * (3 * d[..., 2] ** 2 - 1)  # Y_00 and Y_20 only
    assert coefficient_band_limit(sh.equirect_quadrature_coefficients(y2, 8, nodes=2), 1e-8) == 2
