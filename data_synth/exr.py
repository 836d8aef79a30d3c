"""OpenEXR input/output of equirectangular environment maps, with validation.

Everything goes through the ASWF ``OpenEXR`` 3.x Python bindings. Maps are
``(H, W, 3)`` float32 linear RGB with ``W = 2 H``. Reading accepts RGB, RGBA
(alpha ignored) or a single ``Y`` channel (replicated to grey RGB, which has
the same luminance), half or float. Any defect is an :class:`ExrError` naming
the file and what is wrong, with counts.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np
import OpenEXR

from gpcore.equirect import luminance
from gpcore.values import VALUE_KINDS, map_values

__all__ = ["ExrError", "write_exr", "read_rgb", "read_values", "validate_map", "VALUE_KINDS"]


class ExrError(ValueError):
    """An environment map file is unreadable or its pixels are not a valid map."""


def validate_map(rgb: np.ndarray, source: str = "map") -> None:
    """Check an ``(H, W, 3)`` radiance map; raise :class:`ExrError` naming ``source``.

    Requires a 2:1 equirect shape and pixels that are finite and non-negative,
    reporting how many pixels break each rule.
    """
    a = np.asarray(rgb)
    if a.ndim != 3 or a.shape[2] != 3:
        raise ExrError(f"{source}: expected an (H, W, 3) RGB map, got shape {a.shape}")
    h, w = a.shape[:2]
    if h < 1 or w != 2 * h:
        raise ExrError(
            f"{source}: an equirectangular map must be 2:1 (width = 2 x height), got {w}x{h}"
        )
    problems = []
    nan = np.isnan(a).any(axis=2)
    inf = np.isinf(a).any(axis=2)
    with np.errstate(invalid="ignore"):
        neg = (a < 0).any(axis=2)
    for count, what in ((nan.sum(), "NaN"), (inf.sum(), "Inf"), (neg.sum(), "negative")):
        if count:
            problems.append(f"{int(count)} pixel(s) with {what} values")
    if problems:
        raise ExrError(f"{source}: invalid radiance map ({h * w} pixels): " + ", ".join(problems))


def write_exr(path, rgb: np.ndarray, *, half: bool = False) -> None:
    """Write an ``(H, W, 3)`` map as a ZIP-compressed scanline EXR, atomically.

    The map is validated first; the file appears only once completely written
    (temporary file in the same folder, then rename), so an interrupted write
    leaves nothing behind. ``half=True`` stores 16-bit floats.
    """
    path = Path(path)
    validate_map(rgb, str(path))
    dtype = np.float16 if half else np.float32
    pixels = np.ascontiguousarray(np.asarray(rgb, dtype=dtype))
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        with OpenEXR.File(header, {"RGB": pixels}) as f:
            f.write(tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def read_rgb(path) -> np.ndarray:
    """Read an equirect EXR as ``(H, W, 3)`` float32 linear RGB and validate it.

    Raises :class:`ExrError` if the file is missing, truncated or not an EXR,
    lacks colour channels, is not 2:1, or holds NaN/Inf/negative pixels.
    """
    path = Path(path)
    if not path.is_file():
        raise ExrError(f"{path}: no such file")
    try:
        with OpenEXR.File(str(path), separate_channels=True) as f:
            channels = {name: np.asarray(ch.pixels) for name, ch in f.channels().items()}
    except Exception as exc:  # the bindings raise RuntimeError/ValueError for broken files
        raise ExrError(f"{path}: not a readable OpenEXR file ({exc})") from None
    if all(c in channels for c in "RGB"):
        rgb = np.stack([channels[c] for c in "RGB"], axis=-1)
    elif "Y" in channels:
        rgb = np.repeat(channels["Y"][..., None], 3, axis=-1)
    else:
        found = ", ".join(sorted(channels)) or "none"
        raise ExrError(f"{path}: missing colour channels: need R, G, B (or Y), found {found}")
    rgb = rgb.astype(np.float32, copy=False)
    validate_map(rgb, str(path))
    return rgb


def read_values(path, value="luminance") -> np.ndarray:
    """The scalar map fed to the GP, ``(H, W)`` float64 (default: linear luminance Y).

    ``value`` is a kind of :data:`VALUE_KINDS` or the workflow's value spec
    ``{"kind": ..., "eps": ...}`` (``eps`` for ``log_luminance``); the
    transform is :func:`gpcore.values.map_values`. Every stage that feeds a map
    to the GP reads it through here, so all of them see the same function.
    """
    spec = {"kind": value} if isinstance(value, str) else dict(value)
    if spec.get("kind") not in VALUE_KINDS or set(spec) - {"kind", "eps"}:
        raise ValueError(f"{path}: value must be one of {VALUE_KINDS} or {{kind: ..., eps: ...}}, got {value!r}")
    return map_values(luminance(read_rgb(path)), spec["kind"], spec.get("eps"))
