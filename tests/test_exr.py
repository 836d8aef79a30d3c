"""OpenEXR round trip and every bad-input case (data_synth.exr)."""
import numpy as np
import OpenEXR
import pytest

from data_synth import exr


def _map(h=8, seed=0):
    return (np.random.default_rng(seed).random((h, 2 * h, 3)) * 100).astype(np.float32)


def _write_channels(path, channels):
    hdr = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    with OpenEXR.File(hdr, channels) as f:
        f.write(str(path))


def test_round_trip_is_bit_identical(tmp_path):
    rgb = _map()
    exr.write_exr(tmp_path / "m.exr", rgb)
    back = exr.read_rgb(tmp_path / "m.exr")
    assert back.dtype == np.float32 and back.shape == rgb.shape
    assert np.array_equal(back, rgb)
    assert [p.name for p in tmp_path.iterdir()] == ["m.exr"]  # no temporary left behind


def test_half_write_and_reads(tmp_path):
    rgb = _map()
    exr.write_exr(tmp_path / "h.exr", rgb, half=True)
    np.testing.assert_allclose(exr.read_rgb(tmp_path / "h.exr"), rgb, rtol=1e-3)


def test_reads_rgba_and_y(tmp_path):
    rgb = _map()
    rgba = np.concatenate([rgb, np.ones_like(rgb[..., :1])], axis=-1)
    _write_channels(tmp_path / "a.exr", {"RGBA": rgba})
    assert np.array_equal(exr.read_rgb(tmp_path / "a.exr"), rgb)
    _write_channels(tmp_path / "y.exr", {"Y": rgb[..., 1].astype(np.float16)})
    y = exr.read_values(tmp_path / "y.exr")
    np.testing.assert_allclose(y, rgb[..., 1].astype(np.float16), rtol=1e-6)


def test_luminance_values(tmp_path):
    rgb = _map()
    exr.write_exr(tmp_path / "m.exr", rgb)
    y = exr.read_values(tmp_path / "m.exr")
    np.testing.assert_allclose(y, rgb.astype(float) @ [0.2126, 0.7152, 0.0722], rtol=1e-12)
    with pytest.raises(ValueError, match="value must be"):
        exr.read_values(tmp_path / "m.exr", value="hue")


@pytest.mark.parametrize(
    "defect, message",
    [("nan", r"2 pixel\(s\) with NaN"), ("inf", r"1 pixel\(s\) with Inf"), ("neg", r"3 pixel\(s\) with negative")],
)
def test_bad_pixels_named_with_counts(tmp_path, defect, message):
    rgb = _map()
    if defect == "nan":
        rgb[0, 0, 0] = rgb[3, 4, 2] = np.nan
    elif defect == "inf":
        rgb[1, 1, 1] = np.inf
    else:
        rgb[2, 0:3, 0] = -1.0
    path = tmp_path / "bad.exr"
    with pytest.raises(exr.ExrError, match=message):
        exr.write_exr(path, rgb)
    assert not path.exists() and not list(tmp_path.iterdir())
    _write_channels(path, {"RGB": rgb})  # a foreign writer: the reader must catch it too
    with pytest.raises(exr.ExrError, match=f"{path}.*{message}"):
        exr.read_rgb(path)


def test_truncated_and_foreign_files(tmp_path):
    good = tmp_path / "good.exr"
    exr.write_exr(good, _map(32))
    data = good.read_bytes()
    for cut in (10, 200, len(data) // 2, len(data) - 20):
        p = tmp_path / f"trunc{cut}.exr"
        p.write_bytes(data[:cut])
        with pytest.raises(exr.ExrError, match=f"{p}"):
            exr.read_rgb(p)
    txt = tmp_path / "notes.exr"
    txt.write_text("not an image")
    with pytest.raises(exr.ExrError, match="not a readable OpenEXR"):
        exr.read_rgb(txt)
    with pytest.raises(exr.ExrError, match="no such file"):
        exr.read_rgb(tmp_path / "missing.exr")


def test_missing_channels_and_wrong_aspect(tmp_path):
    p = tmp_path / "z.exr"
    _write_channels(p, {"Z": np.ones((4, 8), np.float32)})
    with pytest.raises(exr.ExrError, match="missing colour channels.*found Z"):
        exr.read_rgb(p)
    sq = tmp_path / "sq.exr"
    _write_channels(sq, {"RGB": np.ones((8, 8, 3), np.float32)})
    with pytest.raises(exr.ExrError, match="must be 2:1.*8x8"):
        exr.read_rgb(sq)
