"""Error measures (gpcore.metrics) against hand computation and quadrature on the sphere."""

import numpy as np
import pytest

from gpcore.equirect import pixel_directions, pixel_solid_angles
from gpcore.metrics import relative_rmse, rmse, solid_angle_rmse


def test_rmse_by_hand_and_batch_axis():
    est = np.array([1.0, 2.0, 4.0])
    ref = np.array([1.0, 0.0, 1.0])
    assert rmse(est, ref) == pytest.approx(np.sqrt((0 + 4 + 9) / 3), rel=1e-15)
    assert rmse(est, ref, weights=[1, 0, 1]) == pytest.approx(np.sqrt(9 / 2), rel=1e-15)
    batch = np.column_stack([est, ref, 2 * est])
    out = rmse(batch, ref)
    assert out.shape == (3,)
    assert out[1] == 0.0
    assert out[2] == pytest.approx(rmse(2 * est, ref), rel=1e-15)
    # reference given per column
    assert np.allclose(rmse(batch, np.column_stack([ref, ref, ref])), out, rtol=0, atol=0)


def test_solid_angle_rmse_is_the_l2_norm_on_the_sphere():
    """sqrt( int z^2 dOmega / 4 pi ) = 1/sqrt(3) for f = z against 0; the plain pixel RMSE is not."""
    h, w = 90, 180
    z = pixel_directions(h, w)[..., 2]
    zero = np.zeros_like(z)
    assert solid_angle_rmse(z, zero, h, w) == pytest.approx(1 / np.sqrt(3), rel=2e-4)
    # the same with explicit weights on flattened pixels
    assert rmse(z.ravel(), 0.0 * z.ravel(), pixel_solid_angles(h, w).ravel()) == pytest.approx(1 / np.sqrt(3), rel=2e-4)
    # plain pixel average over-weights the poles (|z| large there): mean of cos^2 over theta rows = 1/2
    assert rmse(z.ravel(), zero.ravel()) == pytest.approx(np.sqrt(0.5), rel=1e-3)


def test_relative_rmse():
    ref = np.array([3.0, 4.0])
    assert relative_rmse(ref * 1.1, ref) == pytest.approx(0.1, rel=1e-12)
    with pytest.raises(ValueError, match="identically zero"):
        relative_rmse([1.0, 2.0], [0.0, 0.0])


@pytest.mark.parametrize(
    "est, ref, weights, match",
    [
        ([1.0, np.nan], [1.0, 1.0], None, "estimate has 1 non-finite"),
        ([1.0, 2.0], [1.0, np.inf], None, "reference has 1 non-finite"),
        ([1.0, 2.0], [1.0, 2.0, 3.0], None, "reference must have shape"),
        ([1.0, 2.0], [1.0, 2.0], [1.0], "weights must have 2"),
        ([1.0, 2.0], [1.0, 2.0], [-1.0, 1.0], "weights must be finite"),
        ([], [], None, "estimate must have shape"),
    ],
)
def test_bad_input_is_named(est, ref, weights, match):
    with pytest.raises(ValueError, match=match):
        rmse(est, ref, weights)
