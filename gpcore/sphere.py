"""Points, rotations and the one direction convention of the project.

Direction convention (shared by every module, the equirect lookup included):

* right-handed world frame, **+z is up**;
* ``theta`` is the polar angle from +z, in ``[0, pi]`` (0 = zenith);
* ``phi`` is the azimuth from +x towards +y, in ``[0, 2 pi)``;
* a direction is ``(sin theta cos phi, sin theta sin phi, cos theta)``.

An equirectangular map of ``H`` rows and ``W = 2 H`` columns stores row ``i``
at ``theta = (i + 0.5) pi / H`` (row 0 is the zenith side) and column ``j``
at ``phi = (j + 0.5) 2 pi / W`` (column 0 starts at phi = 0, i.e. +x).
"""

from __future__ import annotations

import numpy as np

from ._checks import check_integer, check_unit_vectors

GOLDEN_RATIO = (1.0 + np.sqrt(5.0)) / 2.0

# below this squared chordal distance r^2 is recomputed from x - y (see chordal_distances)
_EXACT_R2 = 1e-2

__all__ = [
    "GOLDEN_RATIO",
    "fibonacci_sphere",
    "random_rotation",
    "rotation_about_z",
    "directions_from_angles",
    "angles_from_directions",
    "chordal_distances",
    "dataset_rotation",
    "rotated_fibonacci_set",
    "check_unit_vectors",
]


def fibonacci_sphere(n: int, start: int = 0, stop: int | None = None) -> np.ndarray:
    """Spherical Fibonacci point set of ``n`` points (Marques et al. 2013).

    For ``i = 0 .. n-1``: ``z_i = 1 - (2 i + 1) / n``, ``phi_i = 2 pi frac(i / Phi)``
    with ``Phi`` the golden ratio. Returns an ``(n, 3)`` float64 array of unit
    vectors; each point carries the solid angle ``4 pi / n``. ``start``/``stop``
    select rows ``start:stop`` of the set without building the rest (for
    chunked transforms of very large sets).
    """
    n = check_integer(n, "n", low=1, integral_float=True)
    stop = n if stop is None else int(stop)
    if not 0 <= int(start) <= stop <= n:
        raise ValueError(f"need 0 <= start <= stop <= n, got start={start}, stop={stop}, n={n}")
    i = np.arange(int(start), stop, dtype=np.float64)
    z = 1.0 - (2.0 * i + 1.0) / n
    phi = 2.0 * np.pi * np.mod(i / GOLDEN_RATIO, 1.0)
    s = np.sqrt(np.maximum(0.0, 1.0 - z * z))
    return np.column_stack([s * np.cos(phi), s * np.sin(phi), z])


def random_rotation(rng: np.random.Generator | int) -> np.ndarray:
    """A rotation matrix drawn uniformly (Haar measure) from SO(3).

    Uses a uniformly random unit quaternion (Shoemake 1992). ``rng`` is a
    ``numpy.random.Generator`` or an integer seed. ``det = +1`` exactly up to
    rounding.
    """
    rng = np.random.default_rng(rng)
    u1, u2, u3 = rng.random(3)
    a, b = np.sqrt(1.0 - u1), np.sqrt(u1)
    w, x = a * np.sin(2 * np.pi * u2), a * np.cos(2 * np.pi * u2)
    y, z = b * np.sin(2 * np.pi * u3), b * np.cos(2 * np.pi * u3)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def rotation_about_z(angle: float) -> np.ndarray:
    """Rotation matrix by ``angle`` radians about +z (adds ``angle`` to phi)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def dataset_rotation(seed: int, n: int, r: int) -> np.ndarray:
    """The random rotation of sample set ``(n, r)`` under master ``seed``.

    Seeded by ``SeedSequence([seed, n, r])`` and independent of the scene, so
    every scene is sampled with the same rotated point sets.
    """
    return random_rotation(np.random.default_rng(np.random.SeedSequence([int(seed), int(n), int(r)])))


def rotated_fibonacci_set(n: int, seed: int, r: int) -> tuple[np.ndarray, np.ndarray]:
    """``(dirs, rotation)``: the Fibonacci set of ``n`` points rotated by :func:`dataset_rotation`.

    ``dirs = fibonacci_sphere(n) @ rotation.T``; pairwise distances (hence the
    kernel matrix) are those of the unrotated set.
    """
    rotation = dataset_rotation(seed, n, r)
    return fibonacci_sphere(n) @ rotation.T, rotation


def directions_from_angles(theta, phi) -> np.ndarray:
    """Unit vectors ``(..., 3)`` from polar angle ``theta`` and azimuth ``phi``."""
    theta = np.asarray(theta, dtype=np.float64)
    phi = np.asarray(phi, dtype=np.float64)
    st = np.sin(theta)
    return np.stack([st * np.cos(phi), st * np.sin(phi), np.cos(theta)], axis=-1)


def angles_from_directions(dirs) -> tuple[np.ndarray, np.ndarray]:
    """``(theta, phi)`` of unit vectors, ``theta`` in [0, pi], ``phi`` in [0, 2 pi)."""
    d = np.asarray(dirs, dtype=np.float64)
    theta = np.arccos(np.clip(d[..., 2], -1.0, 1.0))
    phi = np.mod(np.arctan2(d[..., 1], d[..., 0]), 2.0 * np.pi)
    return theta, phi


def chordal_distances(X, Y=None) -> np.ndarray:
    """Matrix of chordal distances ``r = |x - y| = sqrt(max(0, 2 - 2 x.y))``.

    Computed from one Gram matrix, so ``r`` lies in ``[0, 2]``, except where
    ``r^2 < 1e-2``: there the Gram formula has lost its leading digits (its
    absolute error ~1e-16 makes ``r`` of a point with itself ~1e-8 instead of
    0, which kernels linear in ``r`` near 0 -- kp0, kgd -- turn into a 1e-8
    error) and ``|x - y|`` is recomputed from the differences. The diagonal of
    ``chordal_distances(X)`` is exactly 0.
    """
    X = np.asarray(X, dtype=np.float64)
    Y = X if Y is None else np.asarray(Y, dtype=np.float64)
    g = X @ Y.T
    np.multiply(g, -2.0, out=g)
    g += 2.0
    np.maximum(g, 0.0, out=g)
    near = np.flatnonzero(g < _EXACT_R2)  # g is C-ordered (a new matrix product)
    if near.size:
        i, j = np.divmod(near, g.shape[1])
        d = X[i] - Y[j]
        g.flat[near] = np.einsum("ij,ij->i", d, d)
    return np.sqrt(g, out=g)
