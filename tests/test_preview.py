"""Tone mapping, preview PNGs and the contact sheet (data_synth.preview)."""
import numpy as np
import pytest
from matplotlib.image import imread

from data_synth import preview, scenes


@pytest.mark.parametrize("kind", scenes.SCENE_KINDS)
def test_tonemap_of_each_scene_is_a_sensible_image(kind):
    img = preview.tonemap(scenes.generate(kind, 128, 64, 2))
    assert img.dtype == np.uint8 and img.shape == (64, 128, 3)
    assert 25 < img.mean() < 225
    mid = ((img > 5) & (img < 250)).mean()
    assert mid > 0.3  # neither crushed to black nor blown to white


def test_srgb_oetf_known_values():
    v = np.array([0.0, 0.0031308, 0.18, 0.5, 1.0])
    np.testing.assert_allclose(preview._srgb_oetf(v), [0.0, 0.04045, 0.46135, 0.73536, 1.0], atol=2e-5)


def test_reinhard_values_with_fixed_exposure():
    grey = np.full((4, 8, 3), 0.18)
    # white point max(1, Y) = 1: Y_d = 0.18 (1 + 0.18) / 1.18 = 0.18 -> sRGB 0.46135 -> 118
    assert (preview.tonemap(grey, exposure=1.0) == 118).all()
    assert (preview.tonemap(np.ones((4, 8, 3)), exposure=1.0) == 255).all()  # Y = Y_w maps to 1


def test_auto_exposure_is_scale_invariant_and_monotone():
    rgb = scenes.generate("arch", 128, 64, 1).astype(np.float64)
    base = preview.tonemap(rgb).astype(int)
    for k in (1e-6, 1e4):
        assert np.abs(preview.tonemap(k * rgb).astype(int) - base).max() <= 1
    ramp = np.repeat(np.logspace(-4, 4, 200)[None, :, None], 3, axis=2)
    out = preview.tonemap(ramp)[0, :, 0].astype(int)
    assert (np.diff(out) >= 0).all() and out[0] < 10 and out[-1] == 255


def test_tonemap_finite_and_safe_for_extreme_inputs():
    assert (preview.tonemap(np.zeros((2, 4, 3))) == 0).all()
    rng = np.random.default_rng(0)
    wild = 10.0 ** rng.uniform(-300, 300, (8, 16, 3))
    wild[0, 0] = -5.0  # negative radiance counts as 0
    for x in (wild, np.full((2, 4, 3), 1e300), np.full((2, 4, 3), 1e-300)):
        out = preview.tonemap(x)
        assert out.dtype == np.uint8
    with pytest.raises(ValueError, match="non-finite"):
        preview.tonemap(np.full((2, 4, 3), np.nan))
    with pytest.raises(ValueError, match="shape"):
        preview.tonemap(np.ones((2, 4)))
    with pytest.raises(ValueError, match="exposure"):
        preview.tonemap(np.ones((2, 4, 3)), exposure=0.0)


def test_dynamic_range():
    rgb = np.ones((2, 4, 3))
    rgb[0, 0] = 500.0
    assert preview.dynamic_range(rgb) == pytest.approx(500.0)
    assert preview.dynamic_range(np.zeros((2, 4, 3))) == 1.0


def test_write_preview_round_trips(tmp_path):
    rgb = scenes.generate("studio", 64, 32, 1)
    path = tmp_path / "studio.png"
    preview.write_preview(rgb, path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    back = imread(path)
    assert back.shape[:2] == (32, 64)
    np.testing.assert_array_equal(np.round(back[..., :3] * 255).astype(np.uint8), preview.tonemap(rgb))


def test_contact_sheet_writes_png(tmp_path):
    items = [(k, scenes.generate(k, 32, 16, 1)) for k in ("overcast", "studio", "night_city")]
    path = tmp_path / "sheet.png"
    preview.contact_sheet(items, path, ncols=2)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    img = imread(path)
    assert img.ndim == 3 and img.shape[0] > 100 and img.shape[1] > 100
    assert img[..., :3].std() > 0.05  # not a blank canvas
    with pytest.raises(ValueError, match="items"):
        preview.contact_sheet([], path)
    with pytest.raises(ValueError, match="ncols"):
        preview.contact_sheet(items, path, ncols=0)
