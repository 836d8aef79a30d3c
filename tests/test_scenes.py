"""Procedural HDR maps (data_synth.scenes) and their noise (data_synth.noise)."""
import json
from functools import lru_cache

import numpy as np
import pytest

from data_synth import noise, render, scenes
from gpcore import equirect, scene_statistics, sphere

HIGH_DR = ("sun_sky", "studio", "warehouse_lamps", "night_city")
SMOKE, FULL = 32, 512  # heights: 64x32 (smoke scale) and 1024x512


@lru_cache(maxsize=None)
def _map(kind, height, seed=1, items=()):
    return scenes.generate(kind, 2 * height, height, seed, dict(items))


def _power(rgb, mask=None):
    """Luminous 'power' sum_p Y_p Omega_p (optionally over a pixel mask)."""
    h, w = rgb.shape[:2]
    y = equirect.luminance(rgb) * equirect.pixel_solid_angles(h, w)
    return float(y.sum() if mask is None else y[mask].sum())


def _cone(height, centre, radius_deg):
    d = equirect.pixel_directions(height, 2 * height)
    return d @ centre > np.cos(np.radians(radius_deg))


# ----------------------------------------------------------------------------- the API contract


def test_kinds_and_defaults_are_json_and_fresh():
    assert scenes.SCENE_KINDS == ("arch", "sun_sky", "overcast", "studio", "window_room", "warehouse_lamps",
                                  "night_city", "forest_canopy")
    for kind in scenes.SCENE_KINDS:
        p = scenes.default_params(kind)
        assert p and json.loads(json.dumps(p)) == p
        p["bogus"] = 1  # a fresh copy each call
        assert "bogus" not in scenes.default_params(kind)


@pytest.mark.parametrize("kind", scenes.SCENE_KINDS)
def test_every_kind_is_finite_nonnegative_float32(kind):
    for h in (8, SMOKE):
        rgb = _map(kind, h)
        assert rgb.dtype == np.float32 and rgb.shape == (h, 2 * h, 3)
        assert np.isfinite(rgb).all() and (rgb >= 0).all()
        assert equirect.luminance(rgb).max() > 0


@pytest.mark.parametrize("kind", scenes.SCENE_KINDS)
def test_seed_determinism(kind):
    a = scenes.generate(kind, 64, 32, 1)
    assert np.array_equal(a, _map(kind, SMOKE))  # an independent run with the same seed
    assert not np.array_equal(a, scenes.generate(kind, 64, 32, 2))


@pytest.mark.parametrize("kind", scenes.SCENE_KINDS)
def test_defaults_passed_explicitly_change_nothing(kind):
    assert np.array_equal(_map(kind, SMOKE), scenes.generate(kind, 64, 32, 1, scenes.default_params(kind)))


def test_validation_messages():
    with pytest.raises(ValueError, match="unknown scene kind 'beach'"):
        scenes.generate("beach", 64, 32, 0)
    with pytest.raises(ValueError, match="scene kind 'studio': unknown parameter 'lamps'; known: .*n_softboxes"):
        scenes.generate("studio", 64, 32, 0, {"lamps": 3})
    with pytest.raises(ValueError, match="width"):
        scenes.generate("overcast", 60, 32, 0)
    with pytest.raises(ValueError, match="height"):
        scenes.generate("overcast", 64, 32.0, 0)
    with pytest.raises(ValueError, match="width"):
        scenes.generate("overcast", -2, 32, 0)
    with pytest.raises(ValueError, match="seed"):
        scenes.generate("overcast", 64, 32, -1)
    with pytest.raises(ValueError, match="'n_softboxes' must be an integer"):
        scenes.generate("studio", 64, 32, 0, {"n_softboxes": 2.5})
    with pytest.raises(ValueError, match="'sun_to_sky' must be a finite number"):
        scenes.generate("sun_sky", 64, 32, 0, {"sun_to_sky": float("nan")})
    with pytest.raises(ValueError, match="'sun_elevation_deg' must lie in"):
        scenes.generate("sun_sky", 64, 32, 0, {"sun_elevation_deg": -10})


# ----------------------------------------------------------------------------- dynamic range and power


@pytest.mark.parametrize("kind", HIGH_DR)
@pytest.mark.parametrize("height", [SMOKE, FULL])
def test_high_dynamic_range_kinds(kind, height):
    y = equirect.luminance(_map(kind, height))
    assert y.max() / np.median(y) >= 1e3


@pytest.mark.parametrize("height", [SMOKE, 256])
def test_overcast_is_low_dynamic_range(height):
    y = equirect.luminance(_map("overcast", height))
    assert y.max() / np.median(y) < 10


@pytest.mark.parametrize("kind", scenes.SCENE_KINDS)
def test_total_power_is_resolution_independent(kind):
    """Extended content is area-averaged from >= 256 rows and sources splatted exactly, so a
    64x32 map carries the power of the 256x128 one (up to float32 rounding)."""
    assert _power(_map(kind, SMOKE)) == pytest.approx(_power(_map(kind, 128)), rel=2e-5)


@pytest.mark.parametrize("kind", HIGH_DR)
def test_total_power_converges_at_full_resolution(kind):
    assert _power(_map(kind, FULL)) == pytest.approx(_power(_map(kind, 128)), rel=0.03)


@pytest.mark.parametrize("height", [SMOKE, 128, FULL])
def test_sun_power_is_the_analytic_disc_power(height):
    """Sun power = L_sun * 2 pi (1 - cos r), at every resolution (the sky near it does not
    depend on the sun's radiance, so the difference of two maps isolates the disc)."""
    p = scenes.default_params("sun_sky")
    sun = sphere.directions_from_angles(np.radians(90 - p["sun_elevation_deg"]), np.radians(p["sun_azimuth_deg"]))
    diff = _map("sun_sky", height).astype(np.float64) - _map("sun_sky", height, 1, (("sun_to_sky", 1e-6),))
    exact = p["sun_to_sky"] * 2 * np.pi * (1 - np.cos(np.radians(p["sun_radius_deg"])))
    near = _cone(height, sun, 12.0)
    assert _power(diff, near) == pytest.approx(exact, rel=1e-4)
    sky = equirect.pixel_directions(height, 2 * height)[..., 2] > np.sin(np.radians(10))
    assert np.abs(diff[sky & ~near]).max() == 0.0  # the sky elsewhere does not see the sun's radiance


def test_sun_lands_where_the_convention_says():
    """Row 0 = zenith, phi from +x toward +y: the peak pixel is at (elevation, azimuth) of the sun."""
    h = 128
    rgb = scenes.generate("sun_sky", 2 * h, h, 3, {"sun_elevation_deg": 20.0, "sun_azimuth_deg": 250.0})
    row, col = np.unravel_index(np.argmax(equirect.luminance(rgb)), (h, 2 * h))
    assert abs((row + 0.5) * 180 / h - 70.0) <= 180 / h
    assert abs((col + 0.5) * 360 / (2 * h) - 250.0) <= 180 / h


def test_arch_sun_is_seen_through_the_opening_and_window_room_sun_is_not():
    for kind, seen in (("arch", True), ("window_room", False)):
        p = scenes.default_params(kind)
        sun = sphere.directions_from_angles(np.radians(90 - p["sun_elevation_deg"]), np.radians(p["sun_azimuth_deg"]))
        diff = _map(kind, 128).astype(np.float64) - _map(kind, 128, 1, (("sun_to_sky", 1e-6),))
        exact = p["sun_to_sky"] * 2 * np.pi * (1 - np.cos(np.radians(p["sun_radius_deg"])))
        disc = _power(diff, _cone(128, sun, 0.5))
        assert disc == pytest.approx(exact if seen else 0.0, rel=1e-4, abs=1e-4 * exact)


def test_overcast_sky_follows_cie_overcast():
    """Above the hills, L(theta) / L_zenith = (1 + 2 cos theta) / 3 at pixel centres."""
    h = 256  # no supersampling at this height: values are the formula at pixel centres
    y = equirect.luminance(_map("overcast", h))
    theta = (np.arange(h) + 0.5) * np.pi / h
    rows = theta < np.radians(75)
    np.testing.assert_allclose(y[rows], ((1 + 2 * np.cos(theta[rows])) / 3)[:, None] * np.ones(2 * h), rtol=1e-5)


def test_studio_softbox_power_is_its_solid_angle_integral():
    """With black walls and no spot only the key softbox remains: its power is
    int prof(x/a, y/b) D / (x^2 + y^2 + D^2)^1.5 dx dy over the rectangle seen on axis
    (half sizes a = 0.9, b = 0.65 m at D = 2.5 m; prof = 1.2 - 0.2 max(|x|/a, |y|/b)^2, rim 0.01)."""
    a, b, dist, n = 0.9, 0.65, 2.5, 2000
    x = (np.arange(n) + 0.5) / n * 2 - 1
    xx, yy = np.meshgrid(x, x, indexing="ij")
    m = np.maximum(np.abs(xx), np.abs(yy))
    prof = np.where(m > 0.94, 0.01, 1.2 - 0.2 * m**2)
    exact = (prof * dist / ((a * xx) ** 2 + (b * yy) ** 2 + dist**2) ** 1.5).sum() * (2 * a / n) * (2 * b / n)
    only_key = (("n_softboxes", 1), ("spot_to_softbox", 0.0), ("wall_albedo", 0.0))
    assert _power(_map("studio", 256, 1, only_key)) == pytest.approx(exact, rel=0.01)
    three = _power(_map("studio", 128, 1, (("spot_to_softbox", 0.0), ("wall_albedo", 0.0))))
    assert three > 1.5 * exact


def test_warehouse_lamp_rows_are_visible():
    def bright(items):
        return int((equirect.luminance(_map("warehouse_lamps", 128, 1, items)) > 0.02).sum())

    assert bright((("lamp_rows", 1),)) < 0.6 * bright(())
    assert bright((("lamp_rows", 8),)) > bright(())


# ----------------------------------------------------------------------------- shared helpers


def _coverage_bruteforce(h, w, centre, radius, sub=48):
    """Fraction of each pixel inside the cap, from sub x sub samples equal-area in (cos theta, phi)."""
    zt = np.cos(np.arange(h) * np.pi / h)
    zb = np.cos(np.arange(1, h + 1) * np.pi / h)
    f = (np.arange(sub) + 0.5) / sub
    z = zt[:, None] + (zb - zt)[:, None] * f[None, :]  # (h, sub)
    phi = (np.arange(w)[:, None] + f[None, :]) * 2 * np.pi / w  # (w, sub)
    s = np.sqrt(1 - z**2)
    cp, sp = np.cos(phi)[None, :, None, :], np.sin(phi)[None, :, None, :]
    dots = s[:, None, :, None] * (cp * centre[0] + sp * centre[1]) + z[:, None, :, None] * centre[2]
    return (dots > np.cos(radius)).mean(axis=(2, 3))


def test_disc_splat_coverage_matches_bruteforce():
    h, w = 32, 64
    c = sphere.directions_from_angles(1.1, 2.3)
    r = np.radians(12.0)
    img = render.splat_discs(h, w, c, r, [1.0, 1.0, 1.0])
    ref = _coverage_bruteforce(h, w, c, r)
    assert np.abs(img[..., 0] - ref).max() < 0.05
    omega = equirect.pixel_solid_angles(h, w)
    assert (img[..., 0] * omega).sum() == pytest.approx(2 * np.pi * (1 - np.cos(r)), rel=1e-12)


def test_tiny_disc_stays_in_its_pixel_and_keeps_its_power():
    h, w = 16, 32
    c = sphere.directions_from_angles((5.5 / h) * np.pi, (11.5 / w) * 2 * np.pi)  # centre of pixel (5, 11)
    r = np.radians(0.01)
    img = render.splat_discs(h, w, c, r, [2.0, 2.0, 2.0])
    omega = equirect.pixel_solid_angles(h, w)
    assert np.count_nonzero(img[..., 0]) == 1 and img[5, 11, 0] > 0
    assert img[5, 11, 0] * omega[5, 11] == pytest.approx(2.0 * 2 * np.pi * (1 - np.cos(r)), rel=1e-9)


def test_disc_splat_visibility_mask():
    c = np.array([0.0, 0.0, 1.0])
    full = render.splat_discs(16, 32, c, 0.2, [1.0, 1.0, 1.0])
    half = render.splat_discs(16, 32, c, 0.2, [1.0, 1.0, 1.0], visible=lambda p: p[:, 0] > 0)
    omega = equirect.pixel_solid_angles(16, 32)
    assert (half[..., 0] * omega).sum() == pytest.approx(0.5 * (full[..., 0] * omega).sum(), rel=0.02)


def test_render_field_preserves_integrals():
    """Area averaging from the fine grid keeps int f d omega (z^2 -> 4 pi / 3; a cap -> 2 pi (1 - z0))."""
    h = 16
    omega = equirect.pixel_solid_angles(h, 2 * h)
    smooth = render.render_field(h, 2 * h, lambda d: np.repeat(d[:, 2:3] ** 2, 3, axis=1))
    assert (smooth[..., 0] * omega).sum() == pytest.approx(4 * np.pi / 3, rel=1e-4)
    step = (equirect.pixel_directions(256, 512)[..., 2] > 0.3) * 1.0  # the fine grid, point-sampled
    edge = render.render_field(h, 2 * h, lambda d: np.repeat((d[:, 2:3] > 0.3) * 1.0, 3, axis=1))
    fine = (step * equirect.pixel_solid_angles(256, 512)).sum()
    assert (edge[..., 0] * omega).sum() == pytest.approx(fine, rel=1e-12)  # exact conservation
    assert fine == pytest.approx(2 * np.pi * 0.7, rel=0.01)
    assert ((edge > 0) & (edge < 1)).any()  # the edge row is partially covered: anti-aliased


def test_hemisphere_irradiance_analytic():
    def uniform(d):
        return np.ones((len(d), 3))

    np.testing.assert_allclose(render.hemisphere_irradiance(uniform), np.pi, rtol=1e-12)
    e = render.hemisphere_irradiance(render.overcast_sky(1.0))
    assert equirect.luminance(e) == pytest.approx(7 * np.pi / 9, rel=1e-3)  # int (1 + 2 cos)/3 cos d omega


def test_lights_irradiance_inverse_square_and_cosines():
    p = np.array([[0.0, 0.0, 0.0], [3.0, 0.0, 0.0]])
    n = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]])
    e = render.lights_irradiance(p, n, [[0.0, 0.0, 4.0]], [0.0, 0.0, -1.0], [2.0, 2.0, 2.0])
    assert e[0, 0] == pytest.approx(2.0 / 16)
    assert e[1, 0] == pytest.approx(2.0 * 0.8 * 0.8 / 25)  # I cos cos / d^2 with cos = 4/5, d = 5


def test_spectral_rgb_on_the_planckian_locus():
    """Chromaticity of a 2856 K black body is CIE illuminant A (0.4476, 0.4074); 5000 K and
    6500 K black bodies sit at (0.3451, 0.3516) and (0.3135, 0.3236)."""
    to_xyz = np.linalg.inv(render.XYZ_TO_RGB)
    for kelvin, xy in ((2856, (0.4476, 0.4074)), (5000, (0.3451, 0.3516)), (6500, (0.3135, 0.3236))):
        rgb = scenes.spectral_rgb(kelvin)
        assert equirect.luminance(rgb) == pytest.approx(1.0)
        xyz = to_xyz @ rgb
        np.testing.assert_allclose(xyz[:2] / xyz.sum(), xy, atol=2e-3)
    sky = scenes.spectral_rgb(5800, tilt=4.0)
    assert sky[2] > sky[1] > sky[0]  # Rayleigh sky is blue


# ----------------------------------------------------------------------------- noise


def test_value_noise_lattice_range_period_and_seed():
    n = noise.ValueNoise(3)
    rng = np.random.default_rng(0)
    p = rng.uniform(-50, 50, (4000, 3))
    v = n(p)
    assert v.min() >= -1 and v.max() <= 1 and v.std() > 0.2
    np.testing.assert_allclose(n(p + [noise.PERIOD, 0, -noise.PERIOD]), v, atol=1e-9)
    lattice = np.floor(p)
    assert np.isin(n(lattice), n._values).all()  # interpolates lattice values
    assert np.array_equal(v, noise.ValueNoise(3)(p)) and not np.allclose(v, noise.ValueNoise(4)(p))


def test_value_noise_is_continuous():
    n = noise.ValueNoise(5)
    p = np.random.default_rng(1).uniform(-20, 20, (2000, 3))
    step = 1e-4
    diff = np.abs(n(p + step) - n(p))
    # |grad| <= 3 * max|fade'| * max|value difference| = 3 * 1.875 * 2 per axis
    assert diff.max() <= 3 * 1.875 * 2 * step * np.sqrt(3) + 1e-12


def test_fractal_uniform_maps_to_fractions():
    f = noise.FractalNoise(2, frequency=4.0, octaves=5)
    d = np.random.default_rng(9).normal(size=(20000, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    u = f.uniform(d)
    assert u.min() >= 0 and u.max() <= 1
    for q in (0.1, 0.3, 0.7):
        assert np.mean(u < q) == pytest.approx(q, abs=0.03)
    with pytest.raises(ValueError, match="octaves"):
        noise.FractalNoise(0, 1.0, 0)


@pytest.mark.parametrize("exponent", [1.0, 2.0, 3.0])
def test_power_law_noise_has_its_spectral_exponent(exponent):
    """On the sphere of directions, fBm of gain lambda^((2 - alpha) / 2) has C_l ~ l^-alpha (over l = 4..48)."""
    field = noise.FractalNoise.power_law(3, exponent, frequency=1.0, octaves=8)
    y = field.standard(equirect.pixel_directions(256, 512)).reshape(256, 512)
    C = scene_statistics.power_spectrum(scene_statistics.area_average(y, 128), 48)
    assert scene_statistics.spectrum_slope(C) == pytest.approx(-exponent, abs=0.2)
    with pytest.raises(ValueError, match="exponent"):
        noise.FractalNoise.power_law(3, 7.0, 1.0, 4)


def test_standard_noise_has_zero_mean_and_unit_variance():
    p = np.random.default_rng(4).uniform(-300, 300, (200000, 3))
    for gain in (0.5, 1.0):
        v = noise.FractalNoise(5, frequency=0.7, octaves=6, gain=gain).standard(p)
        assert abs(v.mean()) < 0.02 and v.std() == pytest.approx(1.0, abs=0.03)


def test_texture_is_lognormal_with_mean_one():
    p = np.random.default_rng(6).uniform(-300, 300, (200000, 3))
    tex = noise.Texture(8, 2.0, 0.5, 6, sigma=0.4, amplitude=1.5)
    f = tex(p)
    assert tex.s == pytest.approx(0.6) and (f > 0).all()
    assert f.mean() == pytest.approx(1.0, abs=0.03) and np.log(f).std() == pytest.approx(0.6, abs=0.03)
    flat = noise.Texture(8, 2.0, 0.5, 6, sigma=0.4, amplitude=0.0)
    np.testing.assert_array_equal(flat(p[:10]), np.ones(10))
    with pytest.raises(ValueError, match="sigma and amplitude"):
        noise.Texture(8, 2.0, 0.5, 6, sigma=-0.1)
