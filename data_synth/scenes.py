"""Procedural HDR environment maps with the character of real light probes.

Every kind returns a ``(height, width, 3)`` float32 equirectangular map of
linear RGB radiance (convention of :mod:`gpcore.sphere`: +z up, row 0 at the
zenith, ``phi`` from +x toward +y), deterministic given ``seed`` and the
resolution. Units are relative: each kind's docstring names its unit (e.g. the
zenith sky luminance) and the physical ratios it reproduces.

How a map is made (shared helpers, used by several kinds):

* extended content (sky, ground, walls, softboxes) is a *field* ``f(d)`` of
  the direction, evaluated by :func:`_render_field` on a grid at least
  ``_MIN_ROWS`` rows high and area-averaged down, so hard edges (horizon,
  window frames, arch, softbox borders) are anti-aliased at small sizes;
* small sources (sun, lamps, stars, spot) are discs added by
  :func:`_splat_discs` with their exact pixel coverage, so a source's power
  ``sum_pixels L * Omega_pixel = L_disc * 2 pi (1 - cos r)`` does not depend
  on the resolution and sub-pixel sources neither vanish nor alias;
* radiance of diffuse surfaces is ``rho / pi * E`` with ``E`` from the
  sources of the scene (:func:`_lights_irradiance`, :meth:`_Room.sunlit`,
  :func:`_hemisphere_irradiance`), so source/surface ratios are physical;
* colours come from spectra: :func:`spectral_rgb` (black body, optionally
  tilted by ``lambda^-p`` as for Rayleigh-scattered skylight).
"""

from __future__ import annotations

import numpy as np

from gpcore.equirect import luminance, pixel_directions, pixel_solid_angles
from gpcore.sphere import GOLDEN_RATIO, angles_from_directions, directions_from_angles, rotation_about_z

from .noise import FractalNoise, ValueNoise

__all__ = ["SCENE_KINDS", "default_params", "generate", "spectral_rgb"]

_MIN_ROWS = 256  # extended content is rendered on at least this many rows, then area-averaged
_DEG = np.pi / 180.0


# ----------------------------------------------------------------------------- colour


def _cmf(lam: np.ndarray) -> np.ndarray:
    """CIE 1931 2-degree colour matching functions, multi-lobe Gaussian fit of
    Wyman, Sloan & Shirley (JCGT 2013); ``lam`` in nm, returns ``(len, 3)``."""

    def g(mu, s1, s2):
        return np.exp(-0.5 * ((lam - mu) / np.where(lam < mu, s1, s2)) ** 2)

    x = 1.056 * g(599.8, 37.9, 31.0) + 0.362 * g(442.0, 16.0, 26.7) - 0.065 * g(501.1, 20.4, 26.2)
    y = 0.821 * g(568.8, 46.9, 40.5) + 0.286 * g(530.9, 16.3, 31.1)
    z = 1.217 * g(437.0, 11.8, 36.0) + 0.681 * g(459.0, 26.0, 13.8)
    return np.stack([x, y, z], axis=-1)


_XYZ_TO_RGB = np.array(  # linear sRGB / Rec. 709 primaries, D65 white
    [[3.2404542, -1.5371385, -0.4985314], [-0.9692660, 1.8760108, 0.0415560], [0.0556434, -0.2040259, 1.0572252]]
)


def spectral_rgb(kelvin: float, tilt: float = 0.0) -> np.ndarray:
    """Linear sRGB of the spectrum ``B(lambda, T) (lambda / 550 nm)^-tilt``, scaled to luminance 1.

    ``B`` is Planck's law ``lambda^-5 / (exp(c2 / (lambda T)) - 1)``,
    ``c2 = 1.4388e-2 m K``, integrated against the CIE 1931 matching functions
    over 380..780 nm, then ``XYZ -> RGB`` (D65) with negatives clipped.
    ``tilt = 4`` is Rayleigh scattering (clear zenith sky from a 5800 K sun).
    """
    lam = np.linspace(380.0, 780.0, 201)
    spd = lam**-5.0 / np.expm1(1.4388e7 / (lam * float(kelvin))) * (lam / 550.0) ** -float(tilt)
    rgb = np.maximum(_XYZ_TO_RGB @ (spd @ _cmf(lam)), 0.0)
    return rgb / luminance(rgb)


def _lerp(a, b, t):
    t = np.asarray(t, dtype=np.float64)[..., None]
    return np.asarray(a) * (1.0 - t) + np.asarray(b) * t


# ----------------------------------------------------------------------------- rendering


def _render_field(height: int, width: int, field) -> np.ndarray:
    """Evaluate ``field((n, 3) directions) -> (n, 3)`` and area-average it to ``(height, width, 3)``.

    The field is sampled at pixel centres of a grid ``s`` times finer,
    ``s = ceil(_MIN_ROWS / height)``; the coarse pixel is the solid-angle
    weighted mean of its ``s x s`` sub-pixels (exact nesting of the grids).
    """
    s = max(1, -(-_MIN_ROWS // height))
    hs, ws = height * s, width * s
    val = field(pixel_directions(hs, ws).reshape(-1, 3)).reshape(hs, ws, 3)
    if s == 1:
        return val
    wrow = pixel_solid_angles(hs, 1)[:, 0]
    val = (val * wrow[:, None, None]).reshape(height, s, width, s, 3).sum(axis=(1, 3))
    return val / (wrow.reshape(height, s).sum(axis=1) * s)[:, None, None]


def _splat_discs(height, width, centres, radii, radiance, visible=None) -> np.ndarray:
    """Uniform discs (spherical caps) by their pixel coverage, as a ``(height, width, 3)`` map.

    Disc ``k`` (unit centre ``c_k``, angular radius ``r_k``, RGB radiance
    ``L_k``) is represented by ``M_k`` points of a spherical Fibonacci spiral
    in its cap, each carrying ``Omega_k / M_k`` with
    ``Omega_k = 2 pi (1 - cos r_k)``; pixel ``p`` receives
    ``L_k * (weight of the points in p) / Omega_p``. ``M_k`` gives about 64
    points per pixel the disc covers (at least 16). The total power
    ``sum_p value_p Omega_p = sum_k L_k Omega_k`` is exact at any resolution.
    ``visible(points (m, 3)) -> bool`` masks occluded parts (e.g. the arch).
    """
    out = np.zeros((height * width, 3))
    centres = np.atleast_2d(np.asarray(centres, dtype=np.float64))
    if len(centres) == 0:
        return out.reshape(height, width, 3)
    radii = np.broadcast_to(np.asarray(radii, dtype=np.float64), len(centres))
    radiance = np.broadcast_to(np.asarray(radiance, dtype=np.float64), (len(centres), 3))
    omega = _cap_solid_angle(radii)
    theta_c, _ = angles_from_directions(centres)
    pix = (np.pi / height) * (2.0 * np.pi / width) * np.maximum(np.sin(theta_c), np.pi / height)
    m_pts = np.clip(np.ceil(64.0 * omega / pix), 16, 65536).astype(np.int64)
    area = pixel_solid_angles(height, width).ravel()
    for m in np.unique(m_pts):
        sel = m_pts == m
        c, r = centres[sel], radii[sel]
        j = np.arange(m) + 0.5
        one_minus_cos = np.outer(2.0 * np.sin(r / 2.0) ** 2, j / m)  # (k, m): equal-area rings
        cos_a, sin_a = 1.0 - one_minus_cos, np.sqrt(one_minus_cos * (2.0 - one_minus_cos))
        beta = 2.0 * np.pi * np.mod(j / GOLDEN_RATIO, 1.0)
        u, v = _tangent_basis(c)
        pts = (
            sin_a[..., None] * (np.cos(beta)[None, :, None] * u[:, None] + np.sin(beta)[None, :, None] * v[:, None])
            + cos_a[..., None] * c[:, None]
        ).reshape(-1, 3)
        wgt = np.repeat(omega[sel] / m, m)
        if visible is not None:
            wgt = wgt * visible(pts)
        theta, phi = angles_from_directions(pts)
        row = np.minimum((theta * (height / np.pi)).astype(np.int64), height - 1)
        col = (phi * (width / (2.0 * np.pi))).astype(np.int64) % width
        flat = row * width + col
        rad = np.repeat(radiance[sel], m, axis=0)
        for ch in range(3):
            out[:, ch] += np.bincount(flat, weights=wgt * rad[:, ch], minlength=height * width)
    return (out / area[:, None]).reshape(height, width, 3)


def _tangent_basis(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors ``u, v`` with ``(u, v, n)`` orthonormal; ``u`` horizontal unless ``n`` is vertical."""
    n = np.atleast_2d(n)
    ref = np.where(np.abs(n[:, 2:3]) > 0.999, [[1.0, 0.0, 0.0]], [[0.0, 0.0, 1.0]])
    u = np.cross(ref, n)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    return u, np.cross(n, u)


def _direction(elevation_deg, azimuth_deg) -> np.ndarray:
    """Unit vector at ``elevation`` above the horizon and azimuth ``phi`` (degrees)."""
    return directions_from_angles((90.0 - np.asarray(elevation_deg)) * _DEG, np.asarray(azimuth_deg) * _DEG)


def _cap_solid_angle(radius) -> np.ndarray:
    """``Omega = 2 pi (1 - cos r) = 4 pi sin^2(r / 2)`` (the second form keeps tiny caps accurate)."""
    return 4.0 * np.pi * np.sin(np.asarray(radius) / 2.0) ** 2


def _cap_radius(solid_angle) -> np.ndarray:
    """Angular radius of the spherical cap of solid angle ``Omega`` (inverse of :func:`_cap_solid_angle`)."""
    return 2.0 * np.arcsin(np.sqrt(np.asarray(solid_angle) / (4.0 * np.pi)))


# ----------------------------------------------------------------------------- light transport


def _lights_irradiance(p, n, pos, axis, intensity, exponent=1.0, size2=0.0) -> np.ndarray:
    """Irradiance at points ``p`` (normals ``n``) from small emitters.

    ``E(p) = sum_k I_k max(0, -a_k.l)^m max(0, n.l) / (|x_k - p|^2 + s_k)``,
    ``l = (x_k - p) / |x_k - p|``, for emitters at ``x_k`` with axis ``a_k``
    and on-axis RGB intensity ``I_k``; ``m = 1`` is a Lambertian panel,
    ``m = 0`` an isotropic bulb, ``s_k`` (about area / pi) regularises the
    near field of an extended source.
    """
    e = np.zeros(p.shape[:-1] + (3,))
    pos = np.atleast_2d(pos)
    axis = np.broadcast_to(axis, pos.shape)
    intensity = np.broadcast_to(intensity, pos.shape)
    size2 = np.broadcast_to(size2, len(pos))
    for x, a, i, s2 in zip(pos, axis, intensity, size2):
        dl = x - p
        d2 = np.einsum("...i,...i->...", dl, dl)
        l = dl / np.sqrt(d2)[..., None]
        lam = np.maximum(0.0, -(l @ a)) ** exponent * np.maximum(0.0, np.einsum("...i,...i->...", n, l))
        e += (lam / (d2 + s2))[..., None] * i
    return e


def _hemisphere_irradiance(radiance, rows: int = 48) -> np.ndarray:
    """RGB irradiance ``int_{z>0} L(d) cos(theta) d omega`` on a horizontal surface (midpoint rule)."""
    z = (np.arange(rows) + 0.5) / rows  # uniform in cos(theta): d omega = dz dphi
    phi = (np.arange(2 * rows) + 0.5) * (np.pi / rows)
    zz, pp = np.meshgrid(z, phi, indexing="ij")
    d = directions_from_angles(np.arccos(zz), pp).reshape(-1, 3)
    return (radiance(d) * d[:, 2:3]).sum(axis=0) * (1.0 / rows) * (np.pi / rows)


class _Sun:
    """Sun disc: direction from elevation/azimuth, radiance ``ratio * L_zenith``,
    colour of a 5800 K black body reddened toward the horizon."""

    def __init__(self, p: dict, zenith_luminance: float):
        self.direction = _direction(p["sun_elevation_deg"], p["sun_azimuth_deg"])
        self.radius = p["sun_radius_deg"] * _DEG
        kelvin = 5800.0 - 3000.0 * np.exp(-p["sun_elevation_deg"] / 8.0)
        self.radiance = p["sun_to_sky"] * zenith_luminance * spectral_rgb(kelvin)
        self.omega = _cap_solid_angle(self.radius)

    def irradiance(self, normal) -> np.ndarray:
        """``E = L_sun Omega_sun max(0, n.s)`` (RGB)."""
        return self.radiance * self.omega * np.maximum(0.0, np.asarray(normal) @ self.direction)[..., None]

    def splat(self, height, width, visible=None):
        return _splat_discs(height, width, self.direction, self.radius, self.radiance, visible)


# ----------------------------------------------------------------------------- skies and landscape


def _clear_sky(sun_dir, zenith_luminance):
    """CIE standard clear sky (Kittler): ``L/L_z = f(g) phi(t) / (f(t_s) phi(0))``,
    ``f(g) = 0.91 + 10 exp(-3 g) + 0.45 cos^2 g``, ``phi(t) = 1 - exp(-0.32 / cos t)``,
    ``g`` the angle to the sun, ``t`` the zenith angle. Colour: Rayleigh blue at
    the zenith, paler at the horizon, sun-white in the aureole."""
    ts = np.arccos(sun_dir[2])
    norm = zenith_luminance / ((0.91 + 10.0 * np.exp(-3.0 * ts) + 0.45 * np.cos(ts) ** 2) * (1.0 - np.exp(-0.32)))
    c_zen, c_hor, c_sun = spectral_rgb(5800.0, 4.0), spectral_rgb(5800.0, 1.5), spectral_rgb(5800.0)

    def sky(d):
        cz = np.maximum(d[:, 2], 1e-3)
        cg = np.clip(d @ sun_dir, -1.0, 1.0)
        aureole = 10.0 * np.exp(-3.0 * np.arccos(cg))
        f = 0.91 + aureole + 0.45 * cg**2
        lum = norm * f * (1.0 - np.exp(-0.32 / cz))
        col = _lerp(_lerp(c_zen, c_hor, np.exp(-3.0 * cz)), c_sun, aureole / f)
        return lum[:, None] * col

    return sky


def _overcast_sky(zenith_luminance):
    """CIE standard overcast sky (Moon & Spencer): ``L = L_z (1 + 2 cos t) / 3``, neutral 6500 K grey."""
    col = spectral_rgb(6500.0, 0.3)

    def sky(d):
        return (zenith_luminance * (1.0 + 2.0 * np.maximum(d[:, 2], 0.0)) / 3.0)[:, None] * col

    return sky


class _Landscape:
    """Sky over a textured ground plane (eye ``eye_height`` m above it) with distant hills.

    Ground radiance ``rho(x) E / pi``, ``E`` the sky (+ sun) irradiance on the
    horizontal; ``rho`` mixes grass and soil by fractal noise on the ground
    plane; with distance ``t`` it fades to the horizon sky as ``exp(-t / 3 km)``.
    Hills: a silhouette ``h(phi) = hills_deg * max(0, 0.5 + 1.5 F(cos phi, sin phi, 0))``.
    """

    def __init__(self, rng, sky, albedo, sun=None, hills_deg=0.0, eye_height=1.7):
        self.sky, self.eye = sky, eye_height
        e = _hemisphere_irradiance(sky) + (0.0 if sun is None else sun.irradiance([0.0, 0.0, 1.0]))
        grass, soil = np.array([0.5, 1.1, 0.25]), np.array([1.3, 0.95, 0.7])
        self.grass, self.soil = (albedo * c / luminance(c) * e / np.pi for c in (grass, soil))
        self.hill = 0.5 * albedo * grass / luminance(grass) * e / np.pi
        self.hills_deg = hills_deg
        self.tex = FractalNoise(rng, frequency=1.0, octaves=6)
        self.ridge = FractalNoise(rng, frequency=1.5, octaves=5)

    def horizon(self, d) -> np.ndarray:
        """Elevation (radians) of the hill silhouette in the azimuth of ``d``."""
        _, phi = angles_from_directions(d)
        ring = np.stack([np.cos(phi), np.sin(phi), np.zeros_like(phi)], axis=-1)
        return self.hills_deg * _DEG * np.maximum(0.0, 0.5 + 1.5 * self.ridge(ring))

    def __call__(self, d):
        out = np.empty_like(d)
        elev = np.arcsin(np.clip(d[:, 2], -1.0, 1.0))
        sky = elev > self.horizon(d)
        out[sky] = self.sky(d[sky])
        flat = d * [1.0, 1.0, 0.0]
        flat /= np.maximum(np.linalg.norm(flat, axis=1, keepdims=True), 1e-12)
        haze = self.sky(flat)
        hill = ~sky & (elev >= 0)
        out[hill] = _lerp(self.hill, haze[hill], 0.6)
        g = elev < 0
        t = np.minimum(self.eye / np.maximum(-d[g, 2], 1e-9), 1e5)
        q = self.tex.uniform(d[g] * t[:, None])
        fade = np.exp(-t / 3000.0)
        soil = np.clip((q - 0.8) / 0.1, 0.0, 1.0)  # bare patches on ~15% of the ground
        out[g] = _lerp(haze[g], _lerp(self.grass, self.soil, soil) * (0.7 + 0.6 * q[:, None]), fade)
        return out


# ----------------------------------------------------------------------------- rooms


def _tiles(u, v, size_u, size_v, joint, noise, stagger=0.5):
    """Albedo factor of a tiled surface: per-tile value in ``[0.7, 1.3]``, joints 0.45.

    Rows of height ``size_v``; odd rows shifted by ``stagger`` tile. The
    per-tile value is the value noise at the tile's integer index (its
    lattice value), so it is constant over a tile.
    """
    rv = v / size_v
    row = np.floor(rv)
    ru = u / size_u + stagger * np.mod(row, 2.0)
    col = np.floor(ru)
    fu, fv = (ru - col) * size_u, (rv - row) * size_v
    joint_mask = (np.minimum(fu, size_u - fu) < joint / 2) | (np.minimum(fv, size_v - fv) < joint / 2)
    val = 1.0 + 0.3 * noise(np.stack([col, row, np.zeros_like(row) + 7.0], axis=-1))
    return np.where(joint_mask, 0.45, val)


class _Room:
    """Axis-aligned box ``lo <= x <= hi`` around the viewer at the origin.

    Coordinates are the room's own: its ``+x`` axis points to world azimuth
    ``yaw_deg``. Faces: 0 ``-x``, 1 ``+x``, 2 ``-y``, 3 ``+y``, 4 floor, 5
    ceiling. An ``opening(u, v) -> bool`` (``u = y``, ``v = z`` on the ``+x``
    wall) is a hole through which the outside (at infinity) is seen and the
    sun enters. Light positions given to :func:`_interior` are room coordinates.
    """

    def __init__(self, lo, hi, opening=None, yaw_deg=0.0):
        self.lo, self.hi = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
        self.opening = opening
        self.to_room = rotation_about_z(-yaw_deg * _DEG)

    def hit(self, d):
        """Hit point ``p``, face index and inward normal (room coordinates) of world rays ``d``."""
        d = d @ self.to_room.T
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(d > 0, self.hi / d, np.where(d < 0, self.lo / d, np.inf))
        axis = np.argmin(t, axis=-1)
        tmin = np.take_along_axis(t, axis[:, None], -1)
        sign = np.sign(np.take_along_axis(d, axis[:, None], -1))
        normal = np.zeros_like(d)
        np.put_along_axis(normal, axis[:, None], -sign, -1)
        return d * tmin, 2 * axis + (sign[:, 0] > 0), normal

    def uv(self, p, face):
        """Surface coordinates: (horizontal, z) on walls, (x, y) on floor and ceiling."""
        u = np.where(face < 2, p[:, 1], p[:, 0])
        v = np.where(face < 4, p[:, 2], p[:, 1])
        return u, v

    def outside(self, d):
        """True where the ray ``d`` leaves through the opening."""
        p, face, _ = self.hit(d)
        return (face == 1) & self.opening(p[:, 1], p[:, 2])

    def sunlit(self, p, n, s):
        """``max(0, n.s)`` where the ray from ``p`` toward the (world) sun ``s`` passes the opening, else 0."""
        s = self.to_room @ s
        if s[0] <= 0:
            return np.zeros(len(p))
        q = p + ((self.hi[0] - p[:, 0]) / s[0])[:, None] * s
        return np.maximum(0.0, n @ s) * self.opening(q[:, 1], q[:, 2])


def _arch_opening(half_width, sill, top):
    """Round-headed arch centred on ``u = 0``: a rectangle ``|u| <= w`` from ``sill`` to
    the springline ``top - w`` capped by a half disc of radius ``w``."""
    spring = top - half_width
    def opening(u, v):
        head = (v <= spring) | (u**2 + (v - spring) ** 2 <= half_width**2)
        return (np.abs(u) <= half_width) & (v >= sill) & head

    return opening


def _window_opening(centres, half_width, sill, height, panes=(2, 2), bar=0.06):
    """Rectangular windows (centred at ``u = centres``) divided into panes by bars of width ``bar``."""

    def opening(u, v):
        out = np.zeros(np.shape(u), dtype=bool)
        fv = (v - sill) / height
        for c in centres:
            fu = (u - c + half_width) / (2.0 * half_width)
            inside = (fu >= 0) & (fu <= 1) & (fv >= 0) & (fv <= 1)
            gu = np.abs(fu * panes[0] - np.round(fu * panes[0])) * (2.0 * half_width / panes[0])
            gv = np.abs(fv * panes[1] - np.round(fv * panes[1])) * (height / panes[1])
            out |= inside & (gu > bar / 2) & (gv > bar / 2)
        return out

    return opening


def _interior(room, d, albedo, sun, sources, ambient):
    """Radiance ``rho / pi (E_sources + E_ambient + E_sun * sunlit)`` of the room surfaces seen along ``d``.

    ``albedo(p, face) -> (n, 3)`` reflectance; ``sources`` a list of
    :func:`_lights_irradiance` argument tuples ``(pos, axis, intensity, m, s2)``.
    """
    p, face, n = room.hit(d)
    e = np.broadcast_to(ambient, p.shape).copy()
    for src in sources:
        e += _lights_irradiance(p, n, *src)
    if sun is not None:
        e += room.sunlit(p, n, sun.direction)[:, None] * sun.radiance * sun.omega
    return albedo(p, face) * e / np.pi


def _room_with_view(h, w, room, land, sun, albedo, openings, ambient):
    """Render a room whose ``+x``-wall opening shows ``land`` and lets the sun in (arch, window_room).

    Each opening ``(u, v, area)`` (centre on the wall, m^2) lights the room as
    a Lambertian panel of the outside's mean radiance ``E_sky / pi``; add an
    ``ambient`` fraction of that for inter-reflections, the sunlit patches, and
    the sun disc where it is seen through the opening.
    """
    mean_out = _hemisphere_irradiance(land.sky) / np.pi
    sources = [([room.hi[0], u, v], [-1.0, 0.0, 0.0], mean_out * a, 1.0, a / np.pi) for u, v, a in openings]

    def field(d):
        out = np.empty_like(d)
        o = room.outside(d)
        out[o] = land(d[o])
        out[~o] = _interior(room, d[~o], albedo, sun, sources, ambient * mean_out)
        return out

    return _render_field(h, w, field) + sun.splat(h, w, room.outside)


# ----------------------------------------------------------------------------- the kinds


def _arch(h, w, rng, p):
    """Arch: dark stone hall seen toward a round-headed opening onto a sunny landscape.

    Unit: zenith sky luminance. The opening (``opening_width_m`` wide, top at
    ``opening_top_m`` above the floor, 5 m away) faces azimuth 180 deg (the
    middle of the map); the sun (disc of ``sun_to_sky`` times the zenith,
    default elevation 22 deg, inside the opening) is seen through it and casts
    the arch's shape on the floor around the viewer.
    Stone blocks and flagstones of albedo ``stone_albedo`` (~0.25) lit by the
    opening (an area source of the outside's mean radiance) are ~1/50..1/200
    of the sky; the sunlit floor ``rho E_sun sin(elev) / pi`` ~0.25.
    """
    eye = 1.7
    room = _Room([-8.0, -6.0, -eye], [5.0, 6.0, 7.0 - eye],
                 _arch_opening(p["opening_width_m"] / 2, -eye, p["opening_top_m"] - eye), yaw_deg=180.0)
    sun = _Sun(p, 1.0)
    land = _Landscape(rng, _clear_sky(sun.direction, 1.0), p["ground_albedo"], sun, hills_deg=2.0)
    stone, grain = ValueNoise(rng), FractalNoise(rng, frequency=1.5, octaves=5)
    tint = np.array([1.25, 1.0, 0.7])  # sandstone
    width, top = p["opening_width_m"], p["opening_top_m"]
    area = width * (top - width / 2) + np.pi * width**2 / 8

    def albedo(q, face):
        u, v = room.uv(q, face)
        wall = face < 4  # stone courses 0.8 x 0.4 m on walls, 1 m flagstones on floor and vault
        tiles = _tiles(u, v, np.where(wall, 0.8, 1.0), np.where(wall, 0.4, 1.0), 0.03, stone)
        return (p["stone_albedo"] * tiles * (0.8 + 0.2 * grain(q)))[:, None] * tint

    return _room_with_view(h, w, room, land, sun, albedo, [(0.0, 0.45 * top - eye, area)], 0.15)


def _sun_sky(h, w, rng, p):
    """Sun and clear sky: CIE clear sky, a sun disc, textured ground, low hills.

    Unit: zenith sky luminance. The sun disc (radius ``sun_radius_deg``,
    0.265 deg) is ``sun_to_sky`` (1e5) times the zenith (real: 1e5..3e5);
    the sky is 2..10x brighter toward the horizon and the sun; the ground is
    ``rho (E_sky + E_sun) / pi`` with ``rho`` ~ ``ground_albedo``.
    """
    sun = _Sun(p, 1.0)
    land = _Landscape(rng, _clear_sky(sun.direction, 1.0), p["ground_albedo"], sun, p["hills_deg"])
    return _render_field(h, w, land) + sun.splat(h, w)


def _overcast(h, w, rng, p):
    """Overcast: CIE overcast sky ``L_z (1 + 2 cos t) / 3`` over textured ground and hills.

    Unit: zenith luminance. Horizon 1/3 of the zenith, ground
    ``rho * 7/9`` of it (the overcast irradiance is ``7 pi / 9 L_z``): peak/median < 10.
    """
    land = _Landscape(rng, _overcast_sky(1.0), p["ground_albedo"], None, p["hills_deg"])
    return _render_field(h, w, land)


def _studio(h, w, rng, p):
    """Studio: dark cyclorama, ``n_softboxes`` rectangular softboxes and one spot lamp.

    Unit: softbox luminance (5600 K, centre 1.2x the edge, black rim). Walls
    of albedo ``wall_albedo`` (0.06, ~1e-3) and a floor of 1.5x that (~1e-2)
    are lit by the softboxes and by the spot's narrow beam; the spot (tungsten
    3200 K, a Fresnel lens of ``spot_radius_deg``) is ``spot_to_softbox``
    (2000) times brighter than a softbox.
    """
    room = _Room([-6.0, -6.0, -1.6], [6.0, 6.0, 4.4])
    # azimuth, elevation (deg), distance, half width, half height (m): key, fill, strip light
    layout = np.array([[145, 15, 2.5, 0.9, 0.65], [235, 5, 3.0, 1.0, 0.7], [20, 25, 3.0, 0.3, 0.9]])
    boxes = layout[: p["n_softboxes"]].copy()
    boxes[:, 0] += rng.uniform(-15, 15, len(boxes))  # azimuth jitter
    boxes[:, 1] += rng.uniform(-5, 5, len(boxes))
    lum = spectral_rgb(5600.0)
    pos = boxes[:, 2:3] * _direction(boxes[:, 1], boxes[:, 0])
    nrm = -pos / boxes[:, 2:3]
    u, v = _tangent_basis(nrm)
    spot_dir = _direction(rng.uniform(25, 40), rng.uniform(280, 310))
    spot_rgb = p["spot_to_softbox"] * spectral_rgb(3200.0)
    spot_r = p["spot_radius_deg"] * _DEG
    spot_i = spot_rgb * _cap_solid_angle(spot_r) * 16.0  # intensity at 4 m: L Omega d^2
    aim = np.array([2.5, 1.5, -1.6]) - 4.0 * spot_dir  # a pool on the floor in front of the key light
    sources = [(pos, nrm, 4.0 * boxes[:, 3:4] * boxes[:, 4:5] * lum, 1.0, 0.3),
               (4.0 * spot_dir, aim / np.linalg.norm(aim), spot_i, 200.0, 0.0)]

    def albedo(q, face):
        a = np.where(face == 4, 1.5 * p["wall_albedo"], p["wall_albedo"])
        return a[:, None] * np.array([1.0, 1.0, 1.0])

    def field(d):
        out = _interior(room, d, albedo, None, sources, 0.02 * lum)
        for k in range(len(boxes)):
            dn = d @ nrm[k]
            with np.errstate(divide="ignore"):
                t = np.where(dn < 0, (pos[k] @ nrm[k]) / dn, -1.0)
            rel = d * t[:, None] - pos[k]
            x, y = np.abs(rel @ u[k]) / boxes[k, 3], np.abs(rel @ v[k]) / boxes[k, 4]
            inside = (t > 0) & (x <= 1) & (y <= 1)
            rim = np.maximum(x, y) > 0.94
            prof = np.where(rim, 0.01, 1.2 - 0.2 * np.maximum(x, y) ** 2)
            out[inside] = prof[inside, None] * lum
        return out

    return _render_field(h, w, field) + _splat_discs(h, w, spot_dir, spot_r, spot_rgb)


def _window_room(h, w, rng, p):
    """Window room: white room, ``n_windows`` paned windows in one wall onto a sunny landscape.

    The window wall (2.5 m away) faces azimuth 180 deg, the middle of the map.
    Unit: zenith sky luminance. The sun (``sun_to_sky`` 1e5 times the
    zenith, default above the window tops so it is not seen directly) casts
    the panes onto the wooden floor (``rho E_sun sin(elev) / pi`` ~0.2);
    plaster walls (albedo 0.7) and ceiling lit by the windows as area
    sources are ~1/10..1/50 of the sky seen through them.
    """
    eye, half, sill, height = 1.6, 0.7, 0.9, 1.5
    centres = 2.0 * (np.arange(p["n_windows"]) - (p["n_windows"] - 1) / 2)
    side = max(3.2, p["n_windows"] + 0.5)  # half length of the window wall
    room = _Room([-3.5, -side, -eye], [2.5, side, 2.7 - eye], _window_opening(centres, half, sill - eye, height),
                 yaw_deg=180.0)
    sun = _Sun(p, 1.0)
    land = _Landscape(rng, _clear_sky(sun.direction, 1.0), p["ground_albedo"], sun, hills_deg=1.5)
    plank, grain = ValueNoise(rng), FractalNoise(rng, frequency=2.0, octaves=4)
    wood, plaster = np.array([0.45, 0.28, 0.14]), np.array([0.72, 0.70, 0.66])

    def albedo(q, face):
        u, v = room.uv(q, face)
        floor = (face == 4)[:, None]
        boards = (_tiles(v, u, 2.0, 0.15, 0.008, plank) * (0.85 + 0.15 * grain(q * [0.3, 3.0, 1.0])))[:, None]
        return np.where(floor, wood * boards, plaster * (0.97 + 0.03 * grain(q))[:, None])

    openings = [(c, sill + height / 2 - eye, 2 * half * height) for c in centres]
    return _room_with_view(h, w, room, land, sun, albedo, openings, 0.1)


def _warehouse_lamps(h, w, rng, p):
    """Warehouse: ``lamp_rows`` x ``lamps_per_row`` high-bay lamps under a dark roof.

    Unit: lamp luminance (4000 K metal halide, 0.25 m discs facing down, a
    few dimmed or off by seed), hung 7 m above the floor on a grid of
    ``lamp_spacing_m`` x ``row_spacing_m`` (~100 m^2 per lamp, as in real
    high-bay lighting); the viewer stands 1 m beside a row, between two lamps.
    Concrete floor (albedo 0.2, ~5e-4 of a lamp), pallet racking to 7 m (0.1)
    and steel walls (0.3, ~1e-4) are lit by the lamps (``E = sum I cos cos / d^2``);
    the roof deck (0.1, ~4e-5) only receives light from the floor.
    """
    eye, top = 1.7, 8.0
    dx, dy = p["lamp_spacing_m"], p["row_spacing_m"]
    xs = dx * (np.arange(p["lamps_per_row"]) - (p["lamps_per_row"] - 1) // 2 - 0.75)
    ys = dy * (np.arange(p["lamp_rows"]) - (p["lamp_rows"] - 1) // 2) + 1.0
    room = _Room([xs[0] - dx / 2 - 3, ys[0] - dy / 2, -eye], [xs[-1] + dx / 2 + 3, ys[-1] + dy / 2, top - eye])
    pos = np.stack(np.broadcast_arrays(xs[None, :], ys[:, None], top - eye - 1.0), axis=-1).reshape(-1, 3)
    lit = rng.choice([0.0, 0.6, 1.0], size=len(pos), p=[0.04, 0.06, 0.9]) * rng.uniform(0.9, 1.1, len(pos))
    lamp_rgb = lit[:, None] * spectral_rgb(4000.0)
    r_lamp = 0.25
    dist = np.linalg.norm(pos, axis=1)
    omega = np.pi * r_lamp**2 * pos[:, 2] / dist**3  # foreshortened downward disc
    sources = [(pos, [0.0, 0.0, -1.0], lamp_rgb * np.pi * r_lamp**2, 1.0, 0.0)]
    col = spectral_rgb(4000.0)
    e_mean = float(luminance(lamp_rgb.sum(0))) * np.pi**2 * r_lamp**2 / np.prod(room.hi[:2] - room.lo[:2])
    slab, racks, grain = ValueNoise(rng), ValueNoise(rng), FractalNoise(rng, frequency=1.0, octaves=4)

    concrete, cardboard, steel = (c / luminance(c) for c in ([0.5, 0.5, 0.47], [0.8, 0.55, 0.3], [0.85, 0.9, 1.0]))

    def albedo(q, face):  # concrete slabs, pallet racking up to 7 m, corrugated steel, dark roof deck
        u, v = room.uv(q, face)
        a = np.empty((len(q), 3))
        floor, ceil, wall = face == 4, face == 5, face < 4
        a[floor] = (0.2 * _tiles(u[floor] + 3.0, v[floor] + 3.0, 6.0, 6.0, 0.05, slab, 0.0)
                    * (0.8 + 0.2 * grain(q[floor])))[:, None] * concrete
        a[ceil] = (0.1 * np.where(np.mod(u[ceil], 6.0) < 0.4, 0.3, 1.0))[:, None] * concrete
        low = wall & (v < 7.0 - eye)
        a[low] = (0.1 * _tiles(u[low], v[low] + eye, 2.7, 1.5, 0.12, racks, 0.0))[:, None] * cardboard
        hi = wall & ~low
        a[hi] = (0.3 * (0.8 + 0.2 * np.cos(2 * np.pi * u[hi] / 1.0)))[:, None] * steel
        return a

    def field(d):
        p_, face, _ = room.hit(d)
        ceil = face == 5
        out = np.empty_like(d)
        out[~ceil] = _interior(room, d[~ceil], albedo, None, sources, 0.1 * e_mean * col)
        out[ceil] = albedo(p_[ceil], face[ceil]) * 0.2 * e_mean * col / np.pi  # lit by the floor only
        return out

    return _render_field(h, w, field) + _splat_discs(h, w, pos / dist[:, None], _cap_radius(omega), lamp_rgb)


def _night_city(h, w, rng, p):
    """Night city from a rooftop: dark sky, stars, a sodium skyglow, a lit building ring, street lamps.

    Unit: night sky zenith luminance. Skyglow ``skyglow`` (15) times that at
    the horizon (2100 K); street lamps (0.25 m globes, 2100 K sodium or
    4000 K LED) ``lamp_to_sky`` (3e5) times the sky, with pools of light on the
    asphalt (albedo 0.05, ``E = I h / r^3``) up to ~10x the sky; lit windows
    ``window_to_sky`` (30) times; dark blocks ~0.3x; stars of magnitude -1.5..5.
    """
    eye, r_city, r_bld = p["eye_height_m"], 380.0, 400.0
    c_zen, c_glow = spectral_rgb(4500.0, 2.0), spectral_rgb(2100.0)

    def sky(d):
        e = np.maximum(d[:, 2], 0.0)
        return _lerp(c_zen, c_glow, np.exp(-e / 0.25)) * (1.0 + p["skyglow"] * np.exp(-e / 0.12))[:, None]

    widths = rng.uniform(0.6, 4.0, 400)
    edges = np.concatenate([[0.0], np.cumsum(widths)])
    edges = edges[: np.searchsorted(edges, 360.0) + 1] * (360.0 / edges[np.searchsorted(edges, 360.0)]) * _DEG
    heights = np.clip(rng.lognormal(np.log(35.0), 0.6, len(edges) - 1), 10.0, 250.0)
    top = np.arctan((heights - eye) / r_bld)
    lit_frac = rng.uniform(0.1, 0.6, len(heights))
    windows = ValueNoise(rng)

    def skyline(d):
        return top[np.clip(np.searchsorted(edges, angles_from_directions(d)[1]) - 1, 0, len(top) - 1)]

    spacing, lamp_sp, lamp_h = p["street_spacing_m"], 40.0, 8.0
    off = rng.uniform(0, spacing, 2)
    lines = np.arange(-r_city // spacing - 1, r_city // spacing + 2) * spacing
    along = np.arange(-r_city // lamp_sp - 1, r_city // lamp_sp + 2) * lamp_sp
    a1, l1 = np.meshgrid(along, lines + off[0], indexing="ij")  # lamps on streets x = const
    l2, a2 = np.meshgrid(lines + off[1], along, indexing="ij")  # and on streets y = const
    pos = np.stack([np.concatenate([l1.ravel(), a2.ravel()]), np.concatenate([a1.ravel(), l2.ravel()])], -1)
    pos = np.column_stack([pos, np.full(len(pos), lamp_h - eye)])
    pos = pos[(np.hypot(pos[:, 0], pos[:, 1]) < r_city) & (rng.random(len(pos)) < 0.9)]
    led = rng.random(len(pos)) < 0.3
    lamp_rgb = p["lamp_to_sky"] * np.where(led[:, None], spectral_rgb(4000.0), c_glow)
    dist = np.linalg.norm(pos, axis=1)
    i_lamp = p["lamp_to_sky"] * np.pi * 0.25**2  # a glowing globe of radius 0.25 m
    blocks = ValueNoise(rng)

    def ground(d):
        t = eye / np.maximum(-d[:, 2], 1e-9)
        q = d[:, :2] * t[:, None]
        perp = np.abs(np.mod(q - off + spacing / 2, spacing) - spacing / 2)  # to the nearest street, per axis
        e = np.zeros(len(d))
        for k in range(2):  # pools of E = I h / r^3 under the two nearest lamps of each nearest street
            a = np.mod(q[:, 1 - k], lamp_sp)
            for dx in (a, lamp_sp - a):
                e += i_lamp * lamp_h / (dx**2 + perp[:, k] ** 2 + lamp_h**2) ** 1.5
        street = perp.min(axis=1) < 4.0
        roof = 0.5 + 0.5 * blocks(np.column_stack([np.floor((q - off) / spacing), np.full(len(d), 3.0)]))
        base = np.where(street, 0.05, 0.02 * roof) * e / np.pi + 0.03 * roof * ~street
        flat = d * [1.0, 1.0, 0.0] / np.linalg.norm(d[:, :2], axis=1, keepdims=True)
        return _lerp(sky(flat), base[:, None] * c_glow, np.exp(-t / 2000.0))  # haze, 2 km

    def facade(d):
        theta, phi = angles_from_directions(d)
        elev = np.pi / 2 - theta
        b = np.clip(np.searchsorted(edges, phi) - 1, 0, len(top) - 1)
        fu, fv = phi * r_bld / 4.0, np.tan(elev) * r_bld / 3.5 + eye / 3.5
        on = (windows(np.stack([np.floor(fu), np.floor(fv), b + 0.5], -1)) * 0.5 + 0.5) < lit_frac[b]
        frame = (np.mod(fu, 1.0) > 0.2) & (np.mod(fu, 1.0) < 0.8) & (np.mod(fv, 1.0) > 0.3) & (np.mod(fv, 1.0) < 0.85)
        return (0.4 + p["window_to_sky"] * (on & frame))[:, None] * spectral_rgb(3000.0)

    def field(d):
        out = np.empty_like(d)
        elev = np.arcsin(np.clip(d[:, 2], -1, 1))
        up = elev > skyline(d)
        bld = ~up & (elev > -np.arctan(eye / r_bld))
        low = ~up & ~bld
        out[up], out[bld], out[low] = sky(d[up]), facade(d[bld]), ground(d[low])
        return out

    mag = np.log10(rng.uniform(10 ** (0.3 * -1.5), 10 ** (0.3 * 5.0), p["n_stars"])) / 0.3
    star_dir = rng.normal(size=(p["n_stars"], 3))
    star_dir[:, 2] = np.abs(star_dir[:, 2])
    star_dir /= np.linalg.norm(star_dir, axis=1, keepdims=True)
    extinction = 10 ** (-0.4 * 0.3 / np.maximum(star_dir[:, 2], 0.05))
    star_r = 0.01 * _DEG
    flux = 2e-3 * 10 ** (-0.4 * mag) * extinction  # zenith-sky units x sr; m = 0 ~ 50x the sky in a 0.35 deg pixel
    star_rgb = flux[:, None] / _cap_solid_angle(star_r) * np.array(
        [spectral_rgb(t) for t in rng.uniform(3500, 10000, p["n_stars"])])

    def above_skyline(x):
        return np.arcsin(np.clip(x[:, 2], -1, 1)) > skyline(x)

    return (_render_field(h, w, field)
            + _splat_discs(h, w, pos / dist[:, None], np.arctan(0.25 / dist), lamp_rgb)
            + _splat_discs(h, w, star_dir, star_r, star_rgb, above_skyline))


def _forest_canopy(h, w, rng, p):
    """Forest: looking up through a fractal canopy with bright sky gaps; trunks; leaf litter.

    Unit: zenith sky luminance (a sunless clear sky). Gaps follow the
    Beer-Lambert gap fraction ``P(t) = exp(-0.5 LAI / cos t)``
    (``leaf_area_index`` 2.5: 29% at the zenith, none at the horizon), placed
    where the canopy's fractal noise is below its ``P`` quantile. Under the
    canopy ``E = E_sky * 2 int P(mu) mu dmu``; translucent leaves
    (``tau E_sky / pi``, dimmer with depth) are 1/10..1/50 of the sky, leaf
    litter (albedo 0.12) ~1/30 and bark ~1/30..1/150.
    """
    sky = _clear_sky(_direction(40.0, 200.0), 1.0)
    lai = p["leaf_area_index"]
    canopy = FractalNoise(rng, frequency=p["canopy_frequency"], octaves=p["canopy_octaves"], gain=0.6)
    leaf_light = FractalNoise(rng, frequency=12.0, octaves=4)
    litter, bark_tex = FractalNoise(rng, frequency=1.5, octaves=6), FractalNoise(rng, frequency=4.0, octaves=4)
    n = p["n_trunks"]
    t_phi, t_dist = rng.uniform(0, 2 * np.pi, n), rng.uniform(2.0, 25.0, n)
    t_half, t_top = np.arctan(rng.uniform(0.12, 0.35, n) / t_dist), np.arctan(rng.uniform(6, 14, n) / t_dist)
    order = np.argsort(-t_dist)  # paint far to near
    mu = (np.arange(200) + 0.5) / 200
    e_under = _hemisphere_irradiance(sky) * 2.0 * np.mean(np.exp(-0.5 * lai / mu) * mu)
    leaf, bark, soil = (c / luminance(c) for c in (np.array([0.3, 0.6, 0.1]), np.array([0.5, 0.4, 0.3]),
                                                   np.array([0.55, 0.38, 0.2])))

    def field(d):
        out = np.empty_like(d)
        elev = np.arcsin(np.clip(d[:, 2], -1, 1))
        up = elev >= 0
        du = d[up]
        cz = np.maximum(du[:, 2], 1e-3)
        gap = canopy.uniform(du) < np.exp(-0.5 * lai / cz)
        lit = leaf_light.uniform(du)
        val = (0.1 * (0.15 + 0.85 * lit**2) * np.exp(-0.25 * lai / cz))[:, None] * luminance(e_under) * 4 * leaf
        val[gap] = sky(du[gap])
        out[up] = val
        dl = d[~up]
        q = litter.uniform(dl * (1.7 / np.maximum(-dl[:, 2], 1e-3))[:, None])
        out[~up] = (0.12 * (0.5 + q) * luminance(e_under) / np.pi)[:, None] * soil
        _, phi = angles_from_directions(d)
        for k in order:
            x = (np.mod(phi - t_phi[k] + np.pi, 2 * np.pi) - np.pi) / t_half[k]
            trunk = (np.abs(x) <= 1) & (elev <= t_top[k]) & (elev >= -np.arctan(1.7 / t_dist[k]))
            xt = x[trunk]
            grain = bark_tex.uniform(np.column_stack([xt * 2.0, np.tan(elev[trunk]) * t_dist[k], np.full(len(xt), k)]))
            shade = (0.3 + 0.7 * np.clip(0.5 + 0.5 * xt, 0, 1)) * (0.2 + 0.8 * np.sqrt(np.maximum(0.0, 1 - xt**2)))
            out[trunk] = (0.12 * shade * (0.6 + 0.8 * grain) * luminance(e_under) / np.pi)[:, None] * bark
        return out

    return _render_field(h, w, field)


# ----------------------------------------------------------------------------- registry and API

_SUN = {"sun_elevation_deg": 35.0, "sun_azimuth_deg": 120.0, "sun_to_sky": 1e5, "sun_radius_deg": 0.265}
_REGISTRY = {
    "arch": (_arch, {**_SUN, "sun_elevation_deg": 22.0, "sun_azimuth_deg": 188.0,
                     "opening_width_m": 6.0, "opening_top_m": 6.7, "stone_albedo": 0.25, "ground_albedo": 0.18}),
    "sun_sky": (_sun_sky, {**_SUN, "ground_albedo": 0.18, "hills_deg": 2.0}),
    "overcast": (_overcast, {"ground_albedo": 0.2, "hills_deg": 3.0}),
    "studio": (_studio, {"n_softboxes": 3, "spot_to_softbox": 2000.0, "spot_radius_deg": 1.2, "wall_albedo": 0.06}),
    "window_room": (_window_room, {**_SUN, "sun_elevation_deg": 50.0, "sun_azimuth_deg": 200.0,
                                   "n_windows": 2, "ground_albedo": 0.18}),
    "warehouse_lamps": (_warehouse_lamps, {"lamp_rows": 4, "lamps_per_row": 8, "lamp_spacing_m": 9.0,
                                           "row_spacing_m": 11.0}),
    "night_city": (_night_city, {"n_stars": 600, "skyglow": 15.0, "lamp_to_sky": 3e5, "window_to_sky": 30.0,
                                 "street_spacing_m": 90.0, "eye_height_m": 30.0}),
    "forest_canopy": (_forest_canopy, {"leaf_area_index": 2.5, "canopy_frequency": 6.0, "canopy_octaves": 6,
                                       "n_trunks": 40}),
}
SCENE_KINDS: tuple[str, ...] = tuple(_REGISTRY)

_RANGES = {  # (low, high) inclusive, for parameters whose range matters; others must be >= 0
    "sun_elevation_deg": (0.5, 90.0), "sun_radius_deg": (1e-3, 5.0), "n_softboxes": (1, 3), "n_windows": (1, 4),
    "lamp_rows": (1, 20), "lamps_per_row": (1, 50), "lamp_spacing_m": (2.0, 50.0), "row_spacing_m": (2.0, 50.0),
    "canopy_octaves": (1, 10), "opening_width_m": (0.5, 11.0), "opening_top_m": (1.0, 7.0),
    "eye_height_m": (10.0, 200.0), "street_spacing_m": (20.0, 500.0), "sun_azimuth_deg": (-360.0, 360.0),
}


def _kind(kind) -> tuple:
    if kind not in _REGISTRY:
        raise ValueError(f"unknown scene kind {kind!r}; known: {', '.join(SCENE_KINDS)}")
    return _REGISTRY[kind]


def default_params(kind: str) -> dict:
    """Every tunable parameter of ``kind`` with its default (a fresh dict of JSON-able scalars)."""
    return dict(_kind(kind)[1])


def _merge_params(kind: str, params: dict | None) -> dict:
    merged = default_params(kind)
    for key, value in (params or {}).items():
        if key not in merged:
            raise ValueError(f"scene kind {kind!r}: unknown parameter {key!r}; known: {', '.join(sorted(merged))}")
        is_int = isinstance(merged[key], int)
        ok = (not isinstance(value, bool) and isinstance(value, (int, float, np.integer, np.floating))
              and np.isfinite(value) and (not is_int or float(value).is_integer()))
        if not ok:
            want = "an integer" if is_int else "a finite number"
            raise ValueError(f"scene kind {kind!r}: parameter {key!r} must be {want}, got {value!r}")
        merged[key] = int(value) if is_int else float(value)
    for key, value in merged.items():
        lo, hi = _RANGES.get(key, (0.0, np.inf))
        if not lo <= value <= hi:
            raise ValueError(f"scene kind {kind!r}: parameter {key!r} must lie in [{lo}, {hi}], got {value!r}")
    return merged


def generate(kind: str, width: int, height: int, seed: int, params: dict | None = None) -> np.ndarray:
    """Render scene ``kind`` as a ``(height, width, 3)`` float32 equirect map of linear RGB radiance.

    ``width`` must equal ``2 * height``; ``params`` overrides
    :func:`default_params`; the same ``(kind, width, height, seed, params)``
    gives a bit-identical array.
    """
    fn = _kind(kind)[0]
    for name, value in (("width", width), ("height", height)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value <= 0:
            raise ValueError(f"{name} must be a positive integer, got {value!r}")
    if width != 2 * height:
        raise ValueError(f"width must equal 2 * height for an equirect map, got width={width}, height={height}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    rgb = fn(int(height), int(width), np.random.default_rng(int(seed)), _merge_params(kind, params))
    if not np.isfinite(rgb).all() or (rgb < 0).any():
        raise RuntimeError(f"scene kind {kind!r} produced non-finite or negative radiance")  # a bug, not user input
    return rgb.astype(np.float32)
