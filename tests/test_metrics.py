"""Error measures (gpcore.metrics) against hand computation and quadrature on the sphere."""

from pathlib import Path

import numpy as np
import pytest
import yaml

from gpcore.equirect import pixel_directions, pixel_solid_angles
from gpcore.metrics import (DEFAULT_CLAMP_QUANTILE, DEFAULT_LOG_FLOOR, clamped_rmse, log_rmse, log_values,
                            relative_rmse, rmse,
                            scene_scales, solid_angle_quantile, solid_angle_rmse, weighted_quantile)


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


# ------------------------------------------------------------------ RMSE variants for small bright sources
def test_clamped_rmse_bites_on_a_peak_and_not_below_the_clamp():
    ref = np.array([1.0, 2.0, 100.0, 1.0])  # one "sun" pixel the estimate misses
    est = np.array([1.5, 2.0, 3.0, 1.0])
    # c = 4: the sun pixel counts min(3, 4) - min(100, 4) = -1, the others as they are
    assert clamped_rmse(est, ref, 4.0) == pytest.approx(np.sqrt((0.25 + 0 + 1 + 0) / 4), rel=1e-15)
    assert rmse(est, ref) == pytest.approx(np.sqrt((0.25 + 97**2) / 4), rel=1e-15)
    # a clamp at or above both images' peaks does not bite: the plain RMSE
    assert clamped_rmse(est, ref, 100.0) == rmse(est, ref)
    # both above the clamp: equal; weights as for rmse
    assert clamped_rmse([5.0, 1.0], [9.0, 2.0], 4.0, weights=[1.0, 3.0]) == pytest.approx(np.sqrt(3 / 4), rel=1e-15)


def test_clamped_rmse_takes_one_clamp_per_column():
    ref = np.array([1.0, 10.0])
    est = np.column_stack([[1.0, 0.0], [1.0, 0.0]])
    out = clamped_rmse(est, ref, np.array([2.0, 20.0]))
    assert out == pytest.approx([np.sqrt(4 / 2), np.sqrt(100 / 2)], rel=1e-15)
    with pytest.raises(ValueError, match="clamp must be a scalar or have shape"):
        clamped_rmse(est, ref, np.array([1.0, 2.0, 3.0]))


def test_log_rmse_with_its_floor():
    e = 0.5
    ref = np.array([1.0, 0.0, 3.5])
    est = np.array([2.0, -1.0, 3.5])  # a negative prediction counts as 0
    want = np.sqrt((np.log(2.5 / 1.5) ** 2 + 0.0 + 0.0) / 3)
    assert log_rmse(est, ref, e) == pytest.approx(want, rel=1e-14)
    # the floor keeps dark pixels from dominating: 0 against 0.01 costs log(1.01) with e = 1, log(2) with e = 0.01
    assert log_rmse([0.0], [0.01], 1.0) == pytest.approx(np.log(1.01), rel=1e-12)
    assert log_rmse([0.0], [0.01], 0.01) == pytest.approx(np.log(2.0), rel=1e-12)
    # scale-free where f >> e: 10 % everywhere is log(1.1)
    assert log_rmse(np.full(3, 1100.0), np.full(3, 1000.0), 1e-9) == pytest.approx(np.log(1.1), rel=1e-9)
    with pytest.raises(ValueError, match="floor must be > 0"):
        log_rmse(est, ref, 0.0)


def test_weighted_quantile_by_hand():
    v, w = [3.0, 1.0, 2.0, 10.0], [1.0, 1.0, 1.0, 1.0]
    assert weighted_quantile(v, w, 0.5) == 2.0  # the smallest v with half the weight at or below it
    assert weighted_quantile(v, w, 0.51) == 3.0
    assert weighted_quantile(v, w, 1.0) == 10.0
    assert weighted_quantile(v, [1.0, 1.0, 1.0, 0.0], 1.0) == 3.0  # a value of zero weight is never the top
    assert weighted_quantile(v, [0.1, 5.0, 0.1, 0.1], 0.9) == 1.0  # the heavy value holds 94 % of the weight
    with pytest.raises(ValueError, match="quantile q"):
        weighted_quantile(v, w, 1.5)
    with pytest.raises(ValueError, match="quantile q"):
        weighted_quantile(v, w, [0.5, -0.1])


def test_quantiles_from_one_sort_equal_each_quantile_alone():
    """scene_scales takes the median and the clamp quantile from one sort: the same values bit for bit."""
    rng = np.random.default_rng(7)
    v, w = np.round(rng.lognormal(size=5000), 2), rng.uniform(0.1, 1.0, 5000)  # rounded: ties
    qs = [0.0, 0.5, 0.9, 0.999, 1.0]
    got = weighted_quantile(v, w, qs)
    assert got.shape == (5,) and got.tolist() == [weighted_quantile(v, w, q) for q in qs]
    assert isinstance(weighted_quantile(v, w, 0.5), float)


def test_solid_angle_quantile_weights_the_pixels_by_solid_angle():
    """A bright polar cap of 20 % of the pixels holds ~1 % of the solid angle: Q_0.98 is the dark value."""
    h, w = 50, 100
    img = np.ones((h, w))
    img[:10] = 50.0  # rows 0..9: theta < 36 deg, solid-angle fraction (1 - cos 36 deg) / 2 = 0.095
    frac = (1 - np.cos(np.pi * 10 / h)) / 2
    assert solid_angle_quantile(img, 1 - frac - 0.01) == 1.0
    assert solid_angle_quantile(img, 1 - frac + 0.01) == 50.0
    # unweighted, 20 % of the pixels are bright: the pixel quantile at 0.85 would be 50
    assert np.quantile(img, 0.85) == 50.0 and solid_angle_quantile(img, 0.85) == 1.0


def test_scene_scales_and_their_bounds():
    img = np.ones((100, 200))
    img[50, 5] = 1e4  # a one-pixel sun at the equator, 8e-5 of the sphere: above the 99.9 % quantile
    sc = scene_scales(img, 0.999, 0.01)
    assert sc.clamp == 1.0 and sc.log_floor == pytest.approx(0.01, rel=1e-15)
    assert scene_scales(img, 1.0, 0.5).clamp == 1e4 and scene_scales(img, 1.0, 0.5).log_floor == 0.5
    for q in (0.5, 1.01):
        with pytest.raises(ValueError, match="clamp_quantile"):
            scene_scales(img, q)
    with pytest.raises(ValueError, match="log_floor"):
        scene_scales(img, 0.999, 0.0)
    # no positive median (a black map, or values that are logarithms): no log RMSE, NaN, not an error
    for no_median in (np.zeros((20, 40)), np.log(np.full((20, 40), 0.02))):
        none = scene_scales(no_median)
        assert np.isnan(none.log_floor) and np.isfinite(none.clamp)
        assert np.isnan(log_rmse(no_median.ravel() + 1.0, no_median.ravel(), none.log_floor))
        assert np.isnan(log_rmse(no_median + 1.0, no_median, none.log_floor)).all()  # (P, k): every column
    # the floor is per column: a NaN one empties its column only
    two = log_values(np.ones((3, 2)), np.array([0.5, np.nan]))
    assert np.isfinite(two[:, 0]).all() and np.isnan(two[:, 1]).all()


def test_default_scales_are_the_schema_defaults():
    schema = yaml.safe_load((Path(__file__).parent.parent / "workflow/schemas/config.schema.yaml").read_text())
    metrics = schema["properties"]["metrics"]["properties"]
    assert metrics["clamp_quantile"]["default"] == DEFAULT_CLAMP_QUANTILE
    assert metrics["log_floor"]["default"] == DEFAULT_LOG_FLOOR
