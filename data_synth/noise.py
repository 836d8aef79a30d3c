"""Seeded 3-D value noise and its fractal (fBm) sum, for procedural textures.

Textures of the scenes are evaluated at 3-D points (directions on the unit
sphere, or points on the walls of a room), so they have no seam at the
``phi = 0`` meridian and no pinching at the poles of the equirect grid.

* :class:`ValueNoise` -- lattice value noise: random values at integer lattice
  points, hashed by a seeded permutation table (period ``PERIOD`` in each axis),
  blended with the quintic fade ``6t^5 - 15t^4 + 10t^3`` (C2 continuous).
* :class:`FractalNoise` -- ``sum_k g^k n(lambda^k f p + o_k) / sum_k g^k``
  (fractional Brownian motion with lacunarity ``lambda`` and gain ``g``), and
  :meth:`FractalNoise.uniform`, the same field pushed through its own CDF
  (estimated once from a fixed point set) so that thresholds are fractions.

Everything is deterministic given the generator passed in, and independent of
the resolution at which a map is later rendered.
"""

from __future__ import annotations

import numpy as np

from gpcore.sphere import fibonacci_sphere

__all__ = ["PERIOD", "ValueNoise", "FractalNoise"]

PERIOD = 256


def _fade(t: np.ndarray) -> np.ndarray:
    """Quintic smoothstep ``6t^5 - 15t^4 + 10t^3`` (zero 1st and 2nd derivative at 0 and 1)."""
    return t * t * t * (t * (t * 6.0 - 15.0) + 10.0)


class ValueNoise:
    """Value noise in ``[-1, 1]`` on the integer lattice of R^3.

    Parameters
    ----------
    rng : numpy.random.Generator or int
        Source of the permutation table and of the lattice values.
    """

    def __init__(self, rng):
        rng = np.random.default_rng(rng)
        perm = rng.permutation(PERIOD)
        self._perm = np.concatenate([perm, perm])  # lets perm[perm[x] + y] skip a modulo
        self._values = rng.uniform(-1.0, 1.0, PERIOD)

    def __call__(self, points) -> np.ndarray:
        """Noise at ``points`` of shape ``(..., 3)``; returns shape ``(...)``."""
        p = np.asarray(points, dtype=np.float64)
        if p.shape[-1:] != (3,):
            raise ValueError(f"points must have shape (..., 3), got {p.shape}")
        cell = np.floor(p)
        f = p - cell
        i = cell.astype(np.int64) & (PERIOD - 1)
        u, v, w = (_fade(f[..., k]) for k in range(3))
        perm, val = self._perm, self._values
        ix, iy, iz = i[..., 0], i[..., 1], i[..., 2]
        out = 0.0
        for dx, wx in ((0, 1.0 - u), (1, u)):
            px = perm[ix + dx]
            for dy, wy in ((0, 1.0 - v), (1, v)):
                pxy = perm[px + iy + dy]
                lo = val[perm[pxy + iz]]
                hi = val[perm[pxy + iz + 1]]
                out = out + wx * wy * (lo + w * (hi - lo))
        return out


class FractalNoise:
    """Fractal sum of ``octaves`` value-noise octaves, normalised to ``[-1, 1]``.

    ``F(p) = sum_{k<K} g^k n(f lambda^k p + o_k) / sum_{k<K} g^k`` with random
    offsets ``o_k`` that decorrelate the octaves (and the lattice axes).

    Parameters
    ----------
    rng : numpy.random.Generator or int
    frequency : float
        Lattice cells per unit length of the first octave (for unit directions,
        features of about ``1 / frequency`` radians).
    octaves : int
    lacunarity, gain : float
        Frequency ratio and amplitude ratio of successive octaves.
    """

    def __init__(self, rng, frequency: float, octaves: int, lacunarity: float = 2.0, gain: float = 0.5):
        if not (np.isfinite(frequency) and frequency > 0):
            raise ValueError(f"frequency must be positive and finite, got {frequency!r}")
        if isinstance(octaves, bool) or int(octaves) != octaves or octaves < 1:
            raise ValueError(f"octaves must be a positive integer, got {octaves!r}")
        rng = np.random.default_rng(rng)
        self._noise = ValueNoise(rng)
        self._offsets = rng.uniform(0.0, PERIOD, (int(octaves), 3))
        self._freqs = frequency * lacunarity ** np.arange(octaves)
        amps = gain ** np.arange(octaves)
        self._amps = amps / amps.sum()
        self._cdf = None

    def __call__(self, points) -> np.ndarray:
        """Fractal noise at ``points`` ``(..., 3)``, values in ``[-1, 1]``."""
        p = np.asarray(points, dtype=np.float64)
        out = 0.0
        for f, a, o in zip(self._freqs, self._amps, self._offsets):
            out = out + a * self._noise(p * f + o)
        return out

    def uniform(self, points) -> np.ndarray:
        """``CDF(F(p))``: the field mapped to ``[0, 1]`` through its own distribution.

        The CDF is the empirical one of ``F`` on 20000 spherical Fibonacci
        points (fixed, so the mapping does not depend on the caller's grid);
        ``uniform(p) < q`` then selects about a fraction ``q`` of the sphere.
        """
        if self._cdf is None:
            self._cdf = np.sort(self(fibonacci_sphere(20000)))
        ref = self._cdf
        return np.interp(self(points), ref, (np.arange(len(ref)) + 0.5) / len(ref))
