"""Seeded 3-D value noise, its fractal (fBm) sum with a chosen spectrum, and textures made from it.

Textures of the scenes are evaluated at 3-D points (directions on the unit
sphere, or points on the walls of a room or on the ground), so they have no
seam at the ``phi = 0`` meridian and no pinching at the poles of the equirect
grid.

* :class:`ValueNoise` -- lattice value noise: random values at integer lattice
  points, hashed by a seeded permutation table (period ``PERIOD`` in each axis),
  blended with the quintic fade ``6t^5 - 15t^4 + 10t^3`` (C2 continuous).
* :class:`FractalNoise` -- ``sum_k g^k n(lambda^k f p + o_k) / sum_k g^k``
  (fractional Brownian motion with lacunarity ``lambda`` and gain ``g``).
  :meth:`FractalNoise.power_law` picks the gain from a spectral exponent:
  an octave of frequency ``nu`` has amplitude ``nu^-H``, so on a surface (or
  on the sphere of directions, where ``C_l`` is the 2-D spectrum at ``l``)
  the power spectrum falls as ``l^-(2H + 2)``; ``C_l ~ l^-alpha`` needs
  ``g = lambda^((2 - alpha) / 2)`` (``alpha = 2``, equal variance per octave,
  is the spectrum of natural images). The law holds between the first and
  the last octave's frequency. :meth:`FractalNoise.standard` is the field with
  zero mean and unit variance; :meth:`FractalNoise.uniform` the field pushed
  through its own CDF, so that thresholds are fractions.
* :class:`Texture` -- a log-normal multiplicative texture
  ``exp(s F(p) - s^2 / 2)`` of a standardised power-law field ``F``: a factor
  with mean about 1 and log-standard deviation ``s``, to multiply a
  reflectance or a radiance.

Everything is deterministic given the generator passed in, and independent of
the resolution at which a map is later rendered.
"""

from __future__ import annotations

import numpy as np

from gpcore.sphere import fibonacci_sphere

__all__ = ["PERIOD", "BLEND_WEIGHT", "ValueNoise", "FractalNoise", "Texture"]

PERIOD = 256
#: mean over a lattice cell of the sum of the squared blend weights of one octave: per axis
#: int_0^1 (1 - s)^2 + s^2 dt = 181/231 for the quintic fade s(t); an octave's variance is this
#: times the variance of the lattice values (about 1/3 for values uniform on [-1, 1])
BLEND_WEIGHT = (181.0 / 231.0) ** 3


def _fade(t: np.ndarray) -> np.ndarray:
    """Quintic smoothstep ``6t^5 - 15t^4 + 10t^3`` (zero 1st and 2nd derivative at 0 and 1)."""
    return t * t * t * (t * (t * 6.0 - 15.0) + 10.0)


class ValueNoise:
    """Value noise in ``[-1, 1]`` on the integer lattice of R^3.

    Lattice cells are found in double precision (coordinates may be large)
    and the blend is done in single precision (the maps are stored as float32).

    Parameters
    ----------
    rng : numpy.random.Generator or int
        Source of the permutation table and of the lattice values.
    """

    def __init__(self, rng):
        rng = np.random.default_rng(rng)
        perm = rng.permutation(PERIOD).astype(np.int32)
        self._perm = np.concatenate([perm, perm])  # lets perm[perm[x] + y] skip a modulo
        self._values = rng.uniform(-1.0, 1.0, PERIOD).astype(np.float32)
        values = self._values.astype(np.float64)
        self.mean, self.variance = float(values.mean()), float(values.var())

    def __call__(self, points) -> np.ndarray:
        """Noise at ``points`` of shape ``(..., 3)``; returns float64 of shape ``(...)``."""
        p = np.asarray(points, dtype=np.float64)
        if p.shape[-1:] != (3,):
            raise ValueError(f"points must have shape (..., 3), got {p.shape}")
        return self.at_columns(np.ascontiguousarray(p.reshape(-1, 3).T)).reshape(p.shape[:-1])

    def at_columns(self, p: np.ndarray) -> np.ndarray:
        """Noise at the points stored as the columns of a ``(3, n)`` float64 array (contiguous rows are fast)."""
        cell = np.floor(p)
        u, v, w = _fade((p - cell).astype(np.float32))
        ix, iy, iz = (cell.astype(np.int64) & (PERIOD - 1)).astype(np.int32)
        perm, val = self._perm, self._values
        planes = []
        for dx in (0, 1):
            px = perm[ix + dx]
            lines = []
            for dy in (0, 1):
                pxy = perm[px + iy + dy] + iz
                lo, hi = val[perm[pxy]], val[perm[pxy + 1]]
                lines.append(lo + w * (hi - lo))
            planes.append(lines[0] + v * (lines[1] - lines[0]))
        return (planes[0] + u * (planes[1] - planes[0])).astype(np.float64)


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
        if not (np.isfinite(lacunarity) and lacunarity > 1):
            raise ValueError(f"lacunarity must be a finite number > 1, got {lacunarity!r}")
        if not (np.isfinite(gain) and gain > 0):
            raise ValueError(f"gain must be positive and finite, got {gain!r}")
        rng = np.random.default_rng(rng)
        self._noise = ValueNoise(rng)
        self._offsets = rng.uniform(0.0, PERIOD, (int(octaves), 3))
        self._freqs = frequency * lacunarity ** np.arange(octaves)
        amps = gain ** np.arange(octaves)
        self._amps = amps / amps.sum()
        self._cdf = None

    @classmethod
    def power_law(cls, rng, exponent: float, frequency: float, octaves: int, lacunarity: float = 2.0):
        """The fBm whose power spectrum falls as ``l^-exponent``: gain ``lacunarity^((2 - exponent) / 2)``."""
        if not (np.isfinite(exponent) and 0.0 <= exponent <= 6.0):
            raise ValueError(f"exponent must lie in [0, 6], got {exponent!r}")
        return cls(rng, frequency, octaves, lacunarity, lacunarity ** ((2.0 - exponent) / 2.0))

    def __call__(self, points) -> np.ndarray:
        """Fractal noise at ``points`` ``(..., 3)``, values in ``[-1, 1]``."""
        p = np.asarray(points, dtype=np.float64)
        if p.shape[-1:] != (3,):
            raise ValueError(f"points must have shape (..., 3), got {p.shape}")
        cols = np.ascontiguousarray(p.reshape(-1, 3).T)
        out = np.zeros(cols.shape[1])
        for f, a, o in zip(self._freqs, self._amps, self._offsets):
            out += a * self._noise.at_columns(cols * f + o[:, None])
        return out.reshape(p.shape[:-1])

    def standard(self, points) -> np.ndarray:
        """``(F(p) - m) / sqrt(B v sum_k a_k^2)``: zero mean, unit variance over space.

        Every octave uses the same lattice values (mean ``m``, variance ``v``;
        the permutation uses each value equally often), so ``F`` has mean
        ``m sum_k a_k = m``; the octaves are independent lattices, so its
        variance is the sum of the octaves' ``a_k^2 B v`` (``B`` is
        :data:`BLEND_WEIGHT`).
        """
        var = BLEND_WEIGHT * self._noise.variance * np.sum(self._amps**2)
        return (self(points) - self._noise.mean) / np.sqrt(var)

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


class Texture:
    """Log-normal texture factor ``exp(s F(p) - s^2 / 2)``, ``F`` a standardised power-law fBm.

    ``s = amplitude * sigma`` is the log-standard deviation of the factor
    (``amplitude`` is a scene's ``texture_amplitude`` dial; 0 gives a factor
    of exactly 1); its mean over space is about 1, so multiplying a
    reflectance keeps the mean reflectance. The log-field has the spectrum
    ``C_l ~ l^-exponent`` of :meth:`FractalNoise.power_law`.
    """

    def __init__(self, rng, exponent: float, frequency: float, octaves: int, sigma: float, amplitude: float = 1.0):
        if not (np.isfinite(sigma) and sigma >= 0 and np.isfinite(amplitude) and amplitude >= 0):
            raise ValueError(f"sigma and amplitude must be finite and >= 0, got {sigma!r}, {amplitude!r}")
        self._field = FractalNoise.power_law(rng, exponent, frequency, octaves)
        self.s = float(sigma) * float(amplitude)

    def __call__(self, points) -> np.ndarray:
        """The factor at ``points`` ``(..., 3)``, shape ``(...)``."""
        if self.s == 0.0:
            return np.ones(np.shape(points)[:-1])
        return np.exp(self.s * self._field.standard(points) - 0.5 * self.s**2)
