"""Fibonacci sets, rotations and the direction convention (gpcore.sphere)."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gpcore import sphere


def test_fibonacci_formula_and_unit_norm():
    n = 17
    X = sphere.fibonacci_sphere(n)
    i = np.arange(n)
    assert X.shape == (n, 3)
    np.testing.assert_allclose(X[:, 2], 1 - (2 * i + 1) / n, atol=1e-15)
    phi = np.mod(np.arctan2(X[:, 1], X[:, 0]), 2 * np.pi)
    expected = 2 * np.pi * np.mod(i / sphere.GOLDEN_RATIO, 1.0)
    d = np.angle(np.exp(1j * (phi - expected)))
    assert np.abs(d).max() < 1e-12
    np.testing.assert_allclose(np.linalg.norm(X, axis=1), 1.0, atol=1e-15)


@pytest.mark.parametrize(
    "f, exact",
    [
        (lambda X: X[:, 2] ** 2, 4 * np.pi / 3),
        (lambda X: np.exp(X[:, 0]), 4 * np.pi * np.sinh(1.0)),
        (lambda X: (X[:, 0] > 0.3).astype(float), 2 * np.pi * 0.7),  # a cap not aligned with z
    ],
)
def test_fibonacci_integration_error_shrinks(f, exact):
    errors = [abs(4 * np.pi * f(sphere.fibonacci_sphere(n)).mean() - exact) for n in (1000, 10000, 100000)]
    assert errors[2] < errors[0] / 10
    assert errors[2] < 2e-3 * abs(exact)


@given(st.integers(0, 2**32 - 1))
@settings(max_examples=25, deadline=None)
def test_random_rotation_is_proper_orthonormal(seed):
    R = sphere.random_rotation(seed)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-14)
    assert abs(np.linalg.det(R) - 1.0) < 1e-13


def test_random_rotations_are_uniform():
    # the image of +z under Haar rotations is uniform on the sphere: mean 0, E[z^2] = 1/3
    zs = np.array([sphere.random_rotation(s)[:, 2] for s in range(4000)])
    assert np.abs(zs.mean(axis=0)).max() < 0.05
    np.testing.assert_allclose((zs**2).mean(axis=0), 1 / 3, atol=0.03)


def test_rotation_about_z_shifts_phi():
    theta, phi = 0.7, 1.1
    d = sphere.directions_from_angles(theta, phi)
    t2, p2 = sphere.angles_from_directions(sphere.rotation_about_z(0.4) @ d)
    assert t2 == pytest.approx(theta) and p2 == pytest.approx(phi + 0.4)


def test_angles_round_trip_and_convention():
    np.testing.assert_allclose(sphere.directions_from_angles(0.0, 0.0), [0, 0, 1], atol=1e-15)
    np.testing.assert_allclose(sphere.directions_from_angles(np.pi / 2, np.pi / 2), [0, 1, 0], atol=1e-15)
    rng = np.random.default_rng(0)
    theta, phi = rng.uniform(0, np.pi, 100), rng.uniform(0, 2 * np.pi, 100)
    t2, p2 = sphere.angles_from_directions(sphere.directions_from_angles(theta, phi))
    np.testing.assert_allclose(t2, theta, atol=1e-7)
    np.testing.assert_allclose(p2, phi, atol=1e-12)


def test_rotated_sets_share_pairwise_distances():
    X, R = sphere.rotated_fibonacci_set(300, seed=5, r=2)
    base = sphere.fibonacci_sphere(300)
    np.testing.assert_allclose(X, base @ R.T)
    np.testing.assert_allclose(sphere.chordal_distances(X), sphere.chordal_distances(base), atol=1e-7)
    # deterministic, and different rotations differ
    X2, _ = sphere.rotated_fibonacci_set(300, seed=5, r=2)
    assert np.array_equal(X, X2)
    assert not np.allclose(sphere.dataset_rotation(5, 300, 3), R)


def test_chordal_distances_range_and_diagonal():
    X = sphere.fibonacci_sphere(200)
    r = sphere.chordal_distances(X)
    assert np.all(np.diag(r) == 0) and r.min() >= 0 and r.max() <= 2
    np.testing.assert_allclose(r, np.linalg.norm(X[:, None] - X[None], axis=2), atol=1e-7)


@pytest.mark.parametrize("bad", [0, -3, 2.5, True])
def test_fibonacci_rejects_bad_n(bad):
    with pytest.raises(ValueError, match="n must be a positive integer"):
        sphere.fibonacci_sphere(bad)


def test_check_unit_vectors_messages():
    with pytest.raises(ValueError, match=r"shape \(n, 3\)"):
        sphere.check_unit_vectors(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="1 non-finite"):
        sphere.check_unit_vectors(np.array([[0, 0, 1.0], [np.nan, 0, 0]]))
    with pytest.raises(ValueError, match="unit vectors"):
        sphere.check_unit_vectors(np.array([[0, 0, 2.0]]), name="X")
