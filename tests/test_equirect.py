"""Equirect grid, solid angles and the bilinear lookup (gpcore.equirect)."""
import numpy as np
import pytest

from gpcore import equirect, sphere


def test_solid_angles_sum_to_4pi():
    w = equirect.pixel_solid_angles(32, 64)
    assert w.shape == (32, 64)
    assert w.sum() == pytest.approx(4 * np.pi, rel=1e-13)


def test_pixel_centres_round_trip():
    h, w = 16, 32
    d = equirect.pixel_directions(h, w).reshape(-1, 3)
    row, col = equirect.pixel_coordinates(d, h, w)
    ii, jj = np.meshgrid(np.arange(h), np.arange(w), indexing="ij")
    np.testing.assert_allclose(row, ii.ravel(), atol=1e-9)
    np.testing.assert_allclose(col, jj.ravel(), atol=1e-9)


def test_lookup_constant_and_pixel_centres():
    rng = np.random.default_rng(1)
    img = rng.random((8, 16))
    look = equirect.EquirectLookup(img)
    d = equirect.pixel_directions(8, 16).reshape(-1, 3)
    np.testing.assert_allclose(look(d), img.ravel(), atol=1e-12)
    const = equirect.EquirectLookup(np.full((8, 16, 3), 2.5))
    np.testing.assert_allclose(const(sphere.fibonacci_sphere(500)), 2.5)


def test_lookup_reproduces_function_linear_in_phi_away_from_seam():
    h, w = 32, 64
    theta, phi = equirect.pixel_angles(h, w)
    img = 3.0 * theta + 0.5  # linear in theta: bilinear is exact between rows
    look = equirect.EquirectLookup(img)
    rng = np.random.default_rng(2)
    t = rng.uniform(np.pi / h, np.pi - np.pi / h, 300)  # between first and last row centres
    p = rng.uniform(0, 2 * np.pi, 300)
    np.testing.assert_allclose(look(sphere.directions_from_angles(t, p)), 3 * t + 0.5, atol=1e-12)


def test_lookup_wraps_in_phi_and_is_continuous_over_poles():
    h, w = 16, 32
    rng = np.random.default_rng(3)
    img = rng.random((h, w))
    look = equirect.EquirectLookup(img)
    eps = 1e-9
    a = look(sphere.directions_from_angles(np.array([1.0]), np.array([eps])))
    b = look(sphere.directions_from_angles(np.array([1.0]), np.array([2 * np.pi - eps])))
    assert a == pytest.approx(b, abs=1e-6)
    # the pole itself: one value whatever phi
    at_pole = look(np.array([[0, 0, 1.0], [0, 0, 1.0]]) * 1.0)
    near = look(sphere.directions_from_angles(np.full(50, 1e-10), np.linspace(0, 2 * np.pi, 50)))
    np.testing.assert_allclose(near, at_pole[0], atol=1e-8)
    # the pole value is the mean of the first row; the south pole that of the last
    assert at_pole[0] == pytest.approx(img[0].mean(), abs=1e-12)
    assert look(np.array([[0, 0, -1.0]]))[0] == pytest.approx(img[-1].mean(), abs=1e-12)
    # continuous where the cap meets the first row of pixel centres
    t0 = np.pi / (2 * h)
    p = np.linspace(0, 2 * np.pi, 7)
    inside = look(sphere.directions_from_angles(np.full(7, t0 - 1e-9), p))
    outside = look(sphere.directions_from_angles(np.full(7, t0 + 1e-9), p))
    np.testing.assert_allclose(inside, outside, atol=1e-6)


def test_lookup_of_smooth_field_converges():
    f = lambda d: np.exp(d[..., 0]) + d[..., 2] ** 2
    X = sphere.fibonacci_sphere(2000)
    errs = []
    for h in (16, 64, 256):
        look = equirect.EquirectLookup(f(equirect.pixel_directions(h, 2 * h)))
        errs.append(np.abs(look(X) - f(X)).max())
    assert errs[2] < errs[0] / 50  # second order: x16 resolution -> ~x256 smaller


def test_luminance_weights():
    assert equirect.luminance(np.array([1.0, 1.0, 1.0])) == pytest.approx(1.0)
    assert equirect.luminance(np.array([0, 1.0, 0])) == pytest.approx(0.7152)


@pytest.mark.parametrize("shape", [(8,), (2, 2, 2, 2), (1, 1)])
def test_lookup_rejects_bad_shapes(shape):
    with pytest.raises(ValueError, match="image must"):
        equirect.EquirectLookup(np.zeros(shape))


def test_stacked_lookup_equals_each_map_and_refuses_mixed_sizes():
    rng = np.random.default_rng(0)
    maps = [equirect.EquirectLookup(rng.random((8, 16))) for _ in range(3)]
    d = rng.normal(size=(200, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    both = equirect.EquirectLookup.stacked(maps)(d)
    assert both.shape == (200, 3)
    for s, f in enumerate(maps):
        np.testing.assert_allclose(both[:, s], f(d), rtol=1e-14, atol=0)
    assert equirect.EquirectLookup.stacked(maps + [equirect.EquirectLookup(rng.random((4, 8)))]) is None
    assert equirect.EquirectLookup.stacked([lambda x: x[:, 0]]) is None
    assert equirect.EquirectLookup.stacked([]) is None
    with pytest.raises(ValueError):
        maps[0].image[0, 0] = 1.0
