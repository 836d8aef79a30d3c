"""Procedural HDR environment maps with the statistics of real light probes.

Every kind returns a ``(height, width, 3)`` float32 equirectangular map of
linear RGB radiance (convention of :mod:`gpcore.sphere`: +z up, row 0 at the
zenith, ``phi`` from +x toward +y), deterministic given ``seed``, the
resolution and the parameters. Units are relative: each kind's docstring names
its unit (its reference light) and the physical ratios it reproduces.

What makes them stand in for real probes (``gpcore.scene_statistics``):

* texture at every scale: skies, clouds, walls, foliage and ground carry
  multiplicative textures whose log-field has a power-law spectrum
  ``C_l ~ l^-alpha`` (:class:`data_synth.noise.Texture`), on top of the drawn
  shapes, so the luminance spectrum falls as a power of ``l`` rather than
  being flat or empty;
* lights with a size and a share: every light source (sun, glow of a hidden
  sun, softboxes, spot, lamps, street lamps, lit windows) has a parameter for
  its angular size (or physical size at a given distance) and
  ``<name>_share``, the fraction of the map's luminous power
  ``sum_p Y_p Omega_p`` that reaches the viewer from it, directly or reflected
  (:func:`data_synth.render.mix_lights`); the reference light (the sky, the
  house lights, the skylights) holds the rest;
* three dials on every kind: ``source_share`` multiplies every source's share
  (0 removes the sources, the scaled shares must add up to less than 1),
  ``texture_amplitude`` multiplies every texture's log-deviation (0 leaves
  the untextured shapes), and ``photo_noise`` adds photographic noise (below).

The defaults are calibrated against measured statistics of real light probes
(spectrum slope, high-frequency power fraction, peak/median luminance), never
against the paper's results; at most two kinds (sun_sky and night_city, whose
sources are a clear sun and street lamps) are source-dominated.

Photographic noise: ``photo_noise`` is the relative standard deviation of a
multiplicative per-pixel, per-channel noise ``L (1 + sigma z)`` (clipped at
0) at 1024x512, scaled as ``sigma = photo_noise * height / 512`` at other
heights (averaging ``k x k`` pixels divides the deviation by ``k``). Relative
noise of constant level is what an exposure-bracketed HDR merge leaves: each
pixel comes from an exposure near its best level. It is off by default: the
paper states that its environment-map experiments are noise-free, and the
textures already give the unresolved, sample-to-sample variance that the GP's
noise term models.

This module holds the registry (:data:`SCENE_KINDS`, :func:`default_params`,
:func:`generate` and the parameter validation) and one function per kind; the
rendering helpers they share live in :mod:`data_synth.render`.
"""

from __future__ import annotations

import numpy as np
from scipy.special import ndtri

from gpcore.equirect import luminance
from gpcore.sphere import angles_from_directions

from .noise import FractalNoise, Texture, ValueNoise
from .render import (
    DEG,
    Glow,
    Landscape,
    Light,
    Room,
    Sun,
    cap_radius,
    cap_solid_angle,
    clear_sky,
    direction,
    hemisphere_irradiance,
    interior,
    lerp,
    mix_lights,
    overcast_sky,
    render_field,
    room_with_view,
    spectral_rgb,
    splat_discs,
    tangent_basis,
    tile_pattern,
)

__all__ = ["SCENE_KINDS", "DEGENERATE_KINDS", "default_params", "generate", "light_layers", "source_share_limit",
           "spectral_rgb"]


def _shares(p, *names) -> dict:
    """``{name: p[name + '_share'] * p['source_share']}`` in the order of the scene's light layers."""
    return {name: p[f"{name}_share"] * p["source_share"] for name in names}


def _sun(p) -> Sun:
    return Sun(p["sun_elevation_deg"], p["sun_azimuth_deg"], p["sun_radius_deg"])


# ----------------------------------------------------------------------------- openings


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


# ----------------------------------------------------------------------------- outdoor kinds


def _arch(h, w, rng, p):
    """Arch: dark stone hall seen toward a round-headed opening onto a sunny landscape.

    Unit: zenith sky luminance (the reference light is the sky, with fair-weather
    clouds). The opening (``opening_width_m`` wide, top at ``opening_top_m``
    above the floor, 8 m away) faces azimuth 180 deg (the middle of the map).
    The sun (disc of ``sun_radius_deg``) stands above the opening by default,
    so it is not seen but casts the arch's shape on the flagstones in front of
    the viewer; ``sun_share`` 0.16 makes it ~1e5 times the zenith, as on a
    clear day. Lowered into the opening (``sun_elevation_deg`` below ~35) it
    is seen through it, and with ``sun_share`` ~0.65 (again ~1e5 times the
    zenith) it dominates the map. Stone courses and flagstones of albedo
    ``stone_albedo`` (0.2, grain ``l^-2``) lit by the opening (an area source
    of the outside's mean radiance) are ~1/50..1/200 of the sky; the sunlit
    floor ``rho E_sun sin(elev) / pi`` is about as bright as the sky.
    """
    eye, width, top = 1.7, p["opening_width_m"], p["opening_top_m"]
    room = Room([-7.0, -7.0, -eye], [8.0, 7.0, 8.0 - eye], _arch_opening(width / 2, -eye, top - eye), yaw_deg=180.0)
    sun, amp = _sun(p), p["texture_amplitude"]
    land = Landscape(rng, clear_sky(sun.direction, 1.0), p["ground_albedo"], sun, 2.0, amp, cloud_sigma=0.4)
    stone, grain = ValueNoise(rng), Texture(rng, 2.0, 1.0, 7, 0.3, amp)
    tint = np.array([1.25, 1.0, 0.7])  # sandstone
    area = width * (top - width / 2) + np.pi * width**2 / 8

    def albedo(q, face):
        u, v = room.uv(q, face)
        wall = face < 4  # stone courses 0.8 x 0.4 m on walls, 1 m flagstones on floor and vault
        tiles = tile_pattern(u, v, np.where(wall, 0.8, 1.0), np.where(wall, 0.4, 1.0), 0.03, stone)
        return (p["stone_albedo"] * tiles * grain(q))[:, None] * tint

    return room_with_view(h, w, room, land, sun, albedo, [(0.0, 0.45 * top - eye, area)], 0.1)


def _sun_sky(h, w, rng, p):
    """Sun and clear sky: CIE clear sky, a sun disc, textured ground, wooded hills.

    Unit: zenith sky luminance (the reference light is the sky). The sun disc
    (radius ``sun_radius_deg``, 0.265 deg) and the ground it lights hold
    ``sun_share`` (0.4) of the power, which makes the disc ~1e5 times the
    zenith (real: 1e5..3e5); the sky is 2..10x brighter toward the horizon
    and the sun, with faint haze texture; the ground is
    ``rho (E_sky + E_sun) / pi`` with ``rho`` ~ ``ground_albedo``. The one
    source-dominated daylight kind, as real probes with an unclouded sun are.
    """
    sun = _sun(p)
    land = Landscape(rng, clear_sky(sun.direction, 1.0), p["ground_albedo"], sun, p["hills_deg"],
                     p["texture_amplitude"])
    layers = render_field(h, w, land)
    layers[:, :, 1] += sun.splat(h, w, lambda x: np.arcsin(np.clip(x[:, 2], -1, 1)) > land.horizon(x))
    return layers


def _overcast(h, w, rng, p):
    """Overcast: CIE overcast sky ``L_z (1 + 2 cos t) / 3`` with cloud texture, over textured ground and hills.

    Unit: zenith luminance of the untextured overcast sky (the reference
    light). The cloud deck carries a texture of log-deviation 0.6 with the
    ``l^-8/3`` spectrum of cloud fields; the hidden sun is a glow
    (``glow_radius_deg`` 7 deg) that holds ``glow_share`` (0.15) of the
    power, ~15 times the zenith at its centre. Horizon 1/3 of the zenith,
    ground ``rho * 7/9`` of it (the overcast irradiance is ``7 pi / 9 L_z``,
    ``rho`` ~ ``ground_albedo`` 0.12): peak/median ~1e2, the smoothest
    spectrum of the set.
    """
    glow = Glow(p["glow_elevation_deg"], p["glow_azimuth_deg"], p["glow_radius_deg"])
    land = Landscape(rng, overcast_sky(1.0), p["ground_albedo"], glow, p["hills_deg"], p["texture_amplitude"],
                     cloud_sigma=0.6)
    return render_field(h, w, land)


# ----------------------------------------------------------------------------- interiors


def _studio_boxes(rng, p):
    """Softbox layout: centre positions, inward normals, tangent bases and half sizes (m)."""
    # azimuth, elevation (deg), distance, half width, half height (m): key, fill, strip light
    layout = np.array([[145, 15, 2.5, 0.9, 0.65], [235, 5, 3.0, 1.0, 0.7], [20, 25, 3.0, 0.3, 0.9]])
    boxes = layout[: p["n_softboxes"]].copy()
    boxes[:, 0] += rng.uniform(-15, 15, len(boxes))  # azimuth jitter
    boxes[:, 1] += rng.uniform(-5, 5, len(boxes))
    boxes[:, 3:] *= p["softbox_scale"]
    pos = boxes[:, 2:3] * direction(boxes[:, 1], boxes[:, 0])
    nrm = -pos / boxes[:, 2:3]
    u, v = tangent_basis(nrm)
    return pos, nrm, u, v, boxes[:, 3:]


def _studio(h, w, rng, p):
    """Studio: mid-grey cyclorama, ``n_softboxes`` rectangular softboxes and one spot lamp.

    Unit: the radiance of a white surface under the dim house lights (the
    reference light, a uniform ambient). Softboxes (5600 K, centre 1.2x the
    edge, black rim, fabric texture; ``softbox_scale`` scales their size, the
    key light is ~40 x 30 deg) hold ``softbox_share`` (0.85) of the power,
    ~1e2 times the walls; the spot (tungsten 3200 K, a Fresnel lens of
    ``spot_radius_deg``) and its pool of light on the floor ``spot_share``
    (0.05), ~3e3 times the walls. Walls of albedo ``wall_albedo`` (0.18) and
    a scuffed floor carry ``l^-2`` textures; the ceiling holds a dark
    lighting grid.
    """
    room, amp = Room([-6.0, -6.0, -1.6], [6.0, 6.0, 4.4]), p["texture_amplitude"]
    pos, nrm, u, v, half = _studio_boxes(rng, p)
    lum = spectral_rgb(5600.0)
    spot_dir = direction(rng.uniform(25, 40), rng.uniform(280, 310))
    spot_rgb, spot_r = spectral_rgb(3200.0), p["spot_radius_deg"] * DEG
    aim = np.array([2.5, 1.5, -1.6]) - 4.0 * spot_dir  # a pool on the floor in front of the key light
    box_i = 4.0 * half[:, :1] * half[:, 1:] * lum
    lights = [Light([], None, np.pi * spectral_rgb(4000.0)),
              Light([(pos, nrm, box_i, 1.0, 0.3)], None, p["wall_albedo"] * np.pi * box_i.sum(0) / room.area()),
              Light([(4.0 * spot_dir, aim / np.linalg.norm(aim), spot_rgb * cap_solid_angle(spot_r) * 16.0, 200.0)])]
    paint, scuffs, fabric = (Texture(rng, e, f, o, s, amp) for e, f, o, s in
                             ((2.5, 0.5, 8, 0.15), (2.0, 1.0, 8, 0.35), (2.0, 4.0, 6, 0.05)))

    def albedo(q, face):
        floor, ceil = face == 4, face == 5
        a = np.empty(len(q))
        a[floor], a[~floor] = 1.5 * p["wall_albedo"] * scuffs(q[floor]), p["wall_albedo"] * paint(q[~floor])
        grid = ceil & ((np.mod(q[:, 0], 1.5) < 0.08) | (np.mod(q[:, 1], 1.5) < 0.08))
        return np.where(grid, 0.02, a)[:, None] * np.ones(3)

    def field(d):
        out = interior(room, d, albedo, lights)
        for k in range(len(pos)):
            dn = d @ nrm[k]
            with np.errstate(divide="ignore"):
                t = np.where(dn < 0, (pos[k] @ nrm[k]) / dn, -1.0)
            rel = d * t[:, None] - pos[k]
            x, y = np.abs(rel @ u[k]) / half[k, 0], np.abs(rel @ v[k]) / half[k, 1]
            inside = (t > 0) & (x <= 1) & (y <= 1)
            prof = np.where(np.maximum(x, y) > 0.94, 0.01, 1.2 - 0.2 * np.maximum(x, y) ** 2)
            out[inside] = 0.0
            out[inside, 1] = (prof[inside] * fabric(rel[inside] * 10.0))[:, None] * lum
        return out

    layers = render_field(h, w, field)
    layers[:, :, 2] += splat_discs(h, w, spot_dir, spot_r, spot_rgb)
    return layers


def _window_room(h, w, rng, p):
    """Window room: white room, ``n_windows`` paned windows in one wall onto a sunny landscape.

    The window wall (2.5 m away) faces azimuth 180 deg, the middle of the map;
    the windows (``window_width_m`` x ``window_height_m``, sill 0.9 m) are its
    sources of skylight. Unit: zenith sky luminance (the reference light is
    the sky). The sun (above the window tops by default, so it is not seen)
    holds ``sun_share`` (0.3) of the power, ~1e5 times the zenith, and casts
    the panes onto the wooden floor (``rho E_sun sin(elev) / pi`` ~0.3);
    plaster walls (``wall_albedo`` 0.7, faint ``l^-3`` texture) and ceiling
    lit by the windows as area sources are ~1/30..1/100 of the sky seen
    through them (fair-weather clouds); boards with ``l^-2`` grain.
    """
    eye, half, sill, height = 1.6, p["window_width_m"] / 2, 0.9, p["window_height_m"]
    centres = (2.0 * half + 0.6) * (np.arange(p["n_windows"]) - (p["n_windows"] - 1) / 2)
    side = max(3.2, centres[-1] + half + 1.0)  # half length of the window wall
    room = Room([-3.5, -side, -eye], [2.5, side, 2.7 - eye], _window_opening(centres, half, sill - eye, height),
                yaw_deg=180.0)
    sun, amp = _sun(p), p["texture_amplitude"]
    land = Landscape(rng, clear_sky(sun.direction, 1.0), p["ground_albedo"], sun, 1.5, amp, cloud_sigma=0.4)
    plank = ValueNoise(rng)
    grain, plaster_tex = Texture(rng, 2.0, 2.0, 8, 0.25, amp), Texture(rng, 3.0, 0.5, 8, 0.1, amp)
    wood, plaster = np.array([0.45, 0.28, 0.14]), p["wall_albedo"] * np.array([1.03, 1.0, 0.94])

    def albedo(q, face):
        u, v = room.uv(q, face)
        floor = face == 4
        out = plaster * np.ones((len(q), 1))
        out[floor] = wood * (tile_pattern(v[floor], u[floor], 2.0, 0.15, 0.008, plank)
                             * grain(q[floor] * [0.3, 3.0, 1.0]))[:, None]
        out[~floor] *= plaster_tex(q[~floor])[:, None]
        return out

    area = 2 * half * height
    openings = [(c, sill - eye + height / 2, area) for c in centres]
    return room_with_view(h, w, room, land, sun, albedo, openings, 0.1)


def _warehouse_albedo(rng, room, eye, amp):
    """Reflectance of the warehouse (concrete slabs 0.2, pallet racking up to 7 m 0.1, corrugated steel 0.3,
    dark roof deck 0.1) with ``l^-2`` stains, and the mottle texture of the skylight panels."""
    slab, racks = ValueNoise(rng), ValueNoise(rng)
    stains, mottle, boxes = (Texture(rng, 2.0, f, 8, s, amp) for f, s in ((0.3, 0.35), (0.5, 0.2), (2.0, 0.3)))
    concrete, cardboard, steel = (c / luminance(c) for c in ([0.5, 0.5, 0.47], [0.8, 0.55, 0.3], [0.85, 0.9, 1.0]))

    def albedo(q, face):
        u, v = room.uv(q, face)
        a = np.empty((len(q), 3))
        floor, ceil, wall = face == 4, face == 5, face < 4
        a[floor] = (0.2 * tile_pattern(u[floor] + 3.0, v[floor] + 3.0, 6.0, 6.0, 0.05, slab, 0.0)
                    * stains(q[floor]))[:, None] * concrete
        a[ceil] = (0.1 * np.where(np.mod(u[ceil], 6.0) < 0.4, 0.3, 1.0))[:, None] * concrete
        low = wall & (v < 7.0 - eye)
        racking = tile_pattern(u[low], v[low] + eye, 2.7, 1.5, 0.12, racks, 0.0) * boxes(q[low])
        a[low] = (0.1 * racking)[:, None] * cardboard
        hi = wall & ~low
        a[hi] = (0.3 * (0.8 + 0.2 * np.cos(2 * np.pi * u[hi] / 1.0)))[:, None] * steel
        return a

    return albedo, mottle


def _warehouse_lamps(h, w, rng, p):
    """Warehouse: rows of high-bay lamps under a dark roof with skylight strips, racking, concrete floor.

    Unit: luminance of the skylight panels (the reference light: translucent
    strips of the roof, 0.8 m wide every 12 m, mottled ``l^-2``). Lamps
    (4000 K, downward discs of ``lamp_radius_m`` at 1 m below the 8 m roof,
    a few dim or dead) hold ``lamp_share`` (0.4) of the power, ~20 times the
    skylights and ~1e3 times the floor. Concrete slabs (albedo 0.2, stains ``l^-2``), cardboard on
    pallet racking (0.1) and corrugated steel (0.3) are lit by the lamps
    (``E = sum I cos cos / d^2``) and by the skylights (uniform
    ``E = pi L f F``, ``f`` the panel fraction, ``F`` the view factor); the
    roof deck (0.1) only receives light from the floor.
    """
    eye, top = 1.7, 8.0
    dx, dy = p["lamp_spacing_m"], p["row_spacing_m"]
    xs = dx * (np.arange(p["lamps_per_row"]) - (p["lamps_per_row"] - 1) // 2 - 0.75)
    ys = dy * (np.arange(p["lamp_rows"]) - (p["lamp_rows"] - 1) // 2) + 1.0
    room = Room([xs[0] - dx / 2 - 3, ys[0] - dy / 2, -eye], [xs[-1] + dx / 2 + 3, ys[-1] + dy / 2, top - eye])
    pos = np.stack(np.broadcast_arrays(xs[None, :], ys[:, None], top - eye - 1.0), axis=-1).reshape(-1, 3)
    lit = rng.choice([0.0, 0.6, 1.0], size=len(pos), p=[0.04, 0.06, 0.9]) * rng.uniform(0.9, 1.1, len(pos))
    col, r_lamp = spectral_rgb(4000.0), p["lamp_radius_m"]
    lamp_rgb = lit[:, None] * col
    dist = np.linalg.norm(pos, axis=1)
    omega = np.pi * r_lamp**2 * pos[:, 2] / dist**3  # foreshortened downward disc
    floor_area = np.prod(room.hi[:2] - room.lo[:2])
    e_lamp = float(luminance(lamp_rgb.sum(0))) * np.pi**2 * r_lamp**2 / floor_area * col
    e_sky = 0.5 * np.pi * (0.8 / 12.0) * spectral_rgb(6500.0)  # pi L f F, F ~ 0.5 between floor and walls
    lights = [Light([], None, e_sky),
              Light([(pos, [0.0, 0.0, -1.0], lamp_rgb * np.pi * r_lamp**2, 1.0, 0.0)], None, 0.1 * e_lamp)]
    albedo, mottle = _warehouse_albedo(rng, room, eye, p["texture_amplitude"])

    def field(d):
        p_, face, _ = room.hit(d)
        ceil = face == 5
        out = np.empty((len(d), 2, 3))
        out[~ceil] = interior(room, d[~ceil], albedo, lights)
        floor_lit = 0.2 * np.stack([e_sky, e_lamp])  # the floor's bounce onto the roof
        out[ceil] = (albedo(p_[ceil], face[ceil]) / np.pi)[:, None] * floor_lit
        panel = np.mod(p_[ceil, 0] - 3.0, 12.0) < 0.8
        out[np.flatnonzero(ceil)[panel], 0] = mottle(p_[ceil][panel])[:, None] * spectral_rgb(6500.0)
        out[np.flatnonzero(ceil)[panel], 1] = 0.0
        return out

    layers = render_field(h, w, field)
    layers[:, :, 1] += splat_discs(h, w, pos / dist[:, None], cap_radius(omega), lamp_rgb)
    return layers


# ----------------------------------------------------------------------------- night city


def _city_skyline(rng, eye, r_bld):
    """Building ring: azimuth edges (rad), roof elevations (rad) and lit-window fractions."""
    widths = rng.uniform(0.6, 4.0, 400)
    edges = np.concatenate([[0.0], np.cumsum(widths)])
    edges = edges[: np.searchsorted(edges, 360.0) + 1] * (360.0 / edges[np.searchsorted(edges, 360.0)]) * DEG
    heights = np.clip(rng.lognormal(np.log(35.0), 0.6, len(edges) - 1), 10.0, 250.0)
    return edges, np.arctan((heights - eye) / r_bld), rng.uniform(0.1, 0.6, len(heights))


def _street_lamps(rng, spacing, lamp_sp, lamp_h, eye, r_city):
    """Lamp positions (viewer-relative, m) along a street grid of ``spacing``, and the grid offset."""
    off = rng.uniform(0, spacing, 2)
    lines = np.arange(-r_city // spacing - 1, r_city // spacing + 2) * spacing
    along = np.arange(-r_city // lamp_sp - 1, r_city // lamp_sp + 2) * lamp_sp
    a1, l1 = np.meshgrid(along, lines + off[0], indexing="ij")  # lamps on streets x = const
    l2, a2 = np.meshgrid(lines + off[1], along, indexing="ij")  # and on streets y = const
    pos = np.stack([np.concatenate([l1.ravel(), a2.ravel()]), np.concatenate([a1.ravel(), l2.ravel()])], -1)
    pos = np.column_stack([pos, np.full(len(pos), lamp_h - eye)])
    return pos[(np.hypot(pos[:, 0], pos[:, 1]) < r_city) & (rng.random(len(pos)) < 0.9)], off


def _stars(rng, n, h, w, visible):
    """``n`` stars of magnitude -1.5..5 (uniform in flux^0.3), extinction ``0.3 / sin(elev)`` mag."""
    mag = np.log10(rng.uniform(10 ** (0.3 * -1.5), 10 ** (0.3 * 5.0), n)) / 0.3
    star_dir = rng.normal(size=(n, 3))
    star_dir[:, 2] = np.abs(star_dir[:, 2])
    star_dir /= np.linalg.norm(star_dir, axis=1, keepdims=True)
    extinction = 10 ** (-0.4 * 0.3 / np.maximum(star_dir[:, 2], 0.05))
    star_r = 0.01 * DEG
    flux = 2e-3 * 10 ** (-0.4 * mag) * extinction  # zenith-sky units x sr; m = 0 ~ 50x the sky in a 0.35 deg pixel
    colours = np.array([spectral_rgb(t) for t in rng.uniform(3500, 10000, n)])
    star_rgb = flux[:, None] / cap_solid_angle(star_r) * colours
    return splat_discs(h, w, star_dir, star_r, star_rgb, visible)


class _City:
    """The night city seen from a rooftop, as a field of three light layers.

    Layer 0 the sky (with its haze texture) and the dim ambient of the city
    (dark blocks, grimy facades), layer 1 the street lamps' pools of light on
    the ground (the globes themselves are splatted), layer 2 the lit windows.
    """

    R_CITY, R_BUILDINGS, LAMP_SPACING, LAMP_HEIGHT = 380.0, 400.0, 40.0, 8.0

    def __init__(self, rng, p):
        self.p, self.eye, amp = p, p["eye_height_m"], p["texture_amplitude"]
        self.c_zen, self.c_glow = spectral_rgb(4500.0, 2.0), spectral_rgb(2100.0)
        self.haze, self.grime = Texture(rng, 3.0, 1.0, 7, 0.15, amp), Texture(rng, 2.0, 0.05, 9, 0.4, amp)
        self.edges, self.top, self.lit_frac = _city_skyline(rng, self.eye, self.R_BUILDINGS)
        self.windows = ValueNoise(rng)
        self.lamps, self.off = _street_lamps(rng, p["street_spacing_m"], self.LAMP_SPACING, self.LAMP_HEIGHT,
                                             self.eye, self.R_CITY)
        led = rng.random(len(self.lamps)) < 0.3
        self.lamp_rgb = np.where(led[:, None], spectral_rgb(4000.0), self.c_glow)
        self.blocks = ValueNoise(rng)

    def sky(self, d):
        e = np.maximum(d[:, 2], 0.0)
        return lerp(self.c_zen, self.c_glow, np.exp(-e / 0.25)) * (1.0 + self.p["skyglow"] * np.exp(-e / 0.12))[:, None]

    def skyline(self, d):
        """Elevation (rad) of the roofs in the azimuth of ``d``."""
        b = np.searchsorted(self.edges, angles_from_directions(d)[1]) - 1
        return self.top[np.clip(b, 0, len(self.top) - 1)]

    def ground(self, d):
        """Streets and blocks below the building ring, fading into the skyglow with distance (2 km haze)."""
        spacing, lamp_sp, lamp_h = self.p["street_spacing_m"], self.LAMP_SPACING, self.LAMP_HEIGHT
        t = self.eye / np.maximum(-d[:, 2], 1e-9)
        q = d[:, :2] * t[:, None]
        perp = np.abs(np.mod(q - self.off + spacing / 2, spacing) - spacing / 2)  # to the nearest street, per axis
        e = np.zeros(len(d))
        for k in range(2):  # pools of E = I h / r^3 under the two nearest lamps of each nearest street
            a = np.mod(q[:, 1 - k], lamp_sp)
            for dx in (a, lamp_sp - a):  # I = pi r^2: a globe of unit luminance
                e += np.pi * self.p["lamp_radius_m"] ** 2 * lamp_h / (dx**2 + perp[:, k] ** 2 + lamp_h**2) ** 1.5
        street = perp.min(axis=1) < 4.0
        roof = 0.5 + 0.5 * self.blocks(np.column_stack([np.floor((q - self.off) / spacing), np.full(len(d), 3.0)]))
        tex = self.grime(np.column_stack([q, np.zeros(len(d))]))
        fade = np.exp(-t / 2000.0)[:, None]
        flat = d * [1.0, 1.0, 0.0] / np.linalg.norm(d[:, :2], axis=1, keepdims=True)
        out = np.zeros((len(d), 3, 3))
        out[:, 0] = self.sky(flat) * (1.0 - fade) + ((0.03 * roof * ~street) * tex)[:, None] * self.c_glow * fade
        out[:, 1] = ((np.where(street, 0.05, 0.02 * roof) * e / np.pi) * tex)[:, None] * self.c_glow * fade
        return out

    def facade(self, d):
        """The building ring: 4 x 3.5 m cells, each a window of ``window_width_m`` x ``window_height_m``;
    a fraction ``lit_frac`` of each building's windows is lit."""
        theta, phi = angles_from_directions(d)
        b = np.clip(np.searchsorted(self.edges, phi) - 1, 0, len(self.top) - 1)
        fu, fv = phi * self.R_BUILDINGS / 4.0, (np.tan(np.pi / 2 - theta) * self.R_BUILDINGS + self.eye) / 3.5
        on = (self.windows(np.stack([np.floor(fu), np.floor(fv), b + 0.5], -1)) * 0.5 + 0.5) < self.lit_frac[b]
        frame = ((np.abs(np.mod(fu, 1.0) - 0.5) < self.p["window_width_m"] / 8.0)
                 & (np.abs(np.mod(fv, 1.0) - 0.575) < self.p["window_height_m"] / 7.0))
        out = np.zeros((len(d), 3, 3))
        out[:, 0] = (0.4 * self.grime(np.stack([fu, fv, b + 0.5], -1) * 4.0))[:, None] * spectral_rgb(3000.0)
        out[:, 2] = (on & frame)[:, None] * spectral_rgb(3000.0)
        return out

    def __call__(self, d):
        """``(n, 3, 3)``: the three layers along ``d``."""
        out = np.zeros((len(d), 3, 3))
        elev = np.arcsin(np.clip(d[:, 2], -1, 1))
        up = elev > self.skyline(d)
        bld = ~up & (elev > -np.arctan(self.eye / self.R_BUILDINGS))
        low = ~up & ~bld
        out[up, 0] = self.sky(d[up]) * self.haze(d[up])[:, None]
        out[bld], out[low] = self.facade(d[bld]), self.ground(d[low])
        return out


def _night_city(h, w, rng, p):
    """Night city from a rooftop: dark sky, stars, a sodium skyglow, a lit building ring, street lamps.

    Unit: night sky zenith luminance (the reference light: sky, stars and
    the dim ambient of the city). Skyglow ``skyglow`` (15) times that at the
    horizon (2100 K) with ``l^-3`` haze texture; street lamps (globes of
    ``lamp_radius_m``, 2100 K sodium or 4000 K LED) and their pools of light
    on the asphalt (albedo 0.05, ``E = I h / r^3``) hold ``lamp_share``
    (0.5), ~1e4 times the sky; lit windows (3000 K, ``window_width_m`` x
    ``window_height_m`` in 4 x 3.5 m cells of a ring 400 m away, ~0.3 deg)
    ``window_share`` (0.2), ~1e2 times; dark blocks ~0.4x with ``l^-2`` texture; stars of magnitude
    -1.5..5. Source-dominated, as a view over street lamps is.
    """
    city = _City(rng, p)
    layers = render_field(h, w, city)
    layers[:, :, 0] += _stars(rng, p["n_stars"], h, w, lambda x: np.arcsin(np.clip(x[:, 2], -1, 1)) > city.skyline(x))
    dist = np.linalg.norm(city.lamps, axis=1)
    layers[:, :, 1] += splat_discs(h, w, city.lamps / dist[:, None], np.arctan(p["lamp_radius_m"] / dist),
                                   city.lamp_rgb)
    return layers


# ----------------------------------------------------------------------------- forest


def _forest_canopy(h, w, rng, p):
    """Forest: looking up through a fractal canopy with bright sky gaps; trunks; leaf litter with sunflecks.

    Unit: zenith sky luminance (the reference light is the sky). Gaps follow
    the Beer-Lambert gap fraction ``P(t) = exp(-0.5 LAI / cos t)``
    (``leaf_area_index`` 2.5: 29% at the zenith, none at the horizon), placed
    where the canopy's fractal noise is below its ``P`` quantile. Under the
    canopy ``E = E_sky * 2 int P(mu) mu dmu``; translucent leaves
    (``tau E_sky / pi``, dimmer with depth, ``l^-2`` texture) are 1/20..1/100
    of the sky, leaf litter (albedo 0.12, ``l^-2``) ~1/30 and bark, lit by
    the skylight under the canopy only, ~1/30..1/150. The sun stands behind a
    leaf cluster, so only its direction and ``sun_share`` (0.25 of the power,
    a sun ~7e4 times the zenith) matter: its light falls through the gaps as
    sunflecks on the litter (gaps of the canopy 15 m up, toward the sun) and
    lights the leaves toward it.
    """
    sun, amp = Sun(p["sun_elevation_deg"], p["sun_azimuth_deg"], 0.265), p["texture_amplitude"]
    sky = clear_sky(sun.direction, 1.0)
    lai = p["leaf_area_index"]
    canopy = FractalNoise(rng, frequency=p["canopy_frequency"], octaves=p["canopy_octaves"], gain=0.6)
    leaf_tex, litter_tex = Texture(rng, 2.0, 12.0, 5, 0.6, amp), Texture(rng, 2.0, 1.5, 8, 0.5, amp)
    flecks, bark_tex = FractalNoise(rng, frequency=2.0, octaves=5, gain=0.6), FractalNoise(rng, 4.0, 4)
    trunks = _trunks(rng, p["n_trunks"])
    mu = (np.arange(200) + 0.5) / 200
    e_under = luminance(hemisphere_irradiance(sky)) * 2.0 * np.mean(np.exp(-0.5 * lai / mu) * mu)
    e_sun = float(luminance(sun.irradiance([0.0, 0.0, 1.0])))
    p_sun = np.exp(-0.5 * lai / max(sun.direction[2], 0.05))  # gap fraction toward the sun
    leaf, bark, soil = (c / luminance(c) for c in (np.array([0.3, 0.6, 0.1]), np.array([0.5, 0.4, 0.3]),
                                                   np.array([0.55, 0.38, 0.2])))

    def canopy_layer(du):
        cz = np.maximum(du[:, 2], 1e-3)
        gap = (canopy.uniform(du) < np.exp(-0.5 * lai / cz)) & (du @ sun.direction < np.cos(4.0 * DEG))
        out = np.zeros((len(du), 2, 3))
        dim = (np.exp(-0.25 * lai / cz) * leaf_tex(du))[:, None]
        out[:, 0] = 0.12 * dim * e_under * leaf
        out[:, 1] = 0.1 * dim * e_sun * np.maximum(0.0, du @ sun.direction)[:, None] ** 2 * leaf
        out[gap, 0], out[gap, 1] = sky(du[gap]), 0.0
        return out

    def litter_layer(dl):
        q = dl * (1.7 / np.maximum(-dl[:, 2], 1e-3))[:, None]
        fleck = flecks.standard(q + sun.direction * (15.0 / max(sun.direction[2], 0.05))) < ndtri(p_sun)
        rho = (0.12 * litter_tex(q) / np.pi)[:, None, None] * soil
        return rho * np.stack([np.full(len(dl), e_under), e_sun * fleck], axis=1)[:, :, None]

    def field(d):
        out = np.empty((len(d), 2, 3))
        up = d[:, 2] >= 0
        out[up], out[~up] = canopy_layer(d[up]), litter_layer(d[~up])
        _paint_trunks(out, d, trunks, bark_tex, 0.12 * e_under / np.pi * bark)
        return out

    return render_field(h, w, field)


def _trunks(rng, n):
    """Tree trunks around the viewer: azimuth, angular half width, top elevation, distance (far to near)."""
    t_phi, t_dist = rng.uniform(0, 2 * np.pi, n), rng.uniform(2.0, 25.0, n)
    t_half, t_top = np.arctan(rng.uniform(0.12, 0.35, n) / t_dist), np.arctan(rng.uniform(6, 14, n) / t_dist)
    order = np.argsort(-t_dist)
    return t_phi[order], t_half[order], t_top[order], t_dist[order]


def _paint_trunks(out, d, trunks, bark_tex, rgb):
    """Paint the trunks (far to near): lit by the skylight ``rgb`` (layer 0), in the sun's shade (layer 1)."""
    elev = np.arcsin(np.clip(d[:, 2], -1, 1))
    _, phi = angles_from_directions(d)
    for k, (t_phi, t_half, t_top, t_dist) in enumerate(zip(*trunks)):
        x = (np.mod(phi - t_phi + np.pi, 2 * np.pi) - np.pi) / t_half
        trunk = (np.abs(x) <= 1) & (elev <= t_top) & (elev >= -np.arctan(1.7 / t_dist))
        xt = x[trunk]
        grain = bark_tex.uniform(np.column_stack([xt * 2.0, np.tan(elev[trunk]) * t_dist, np.full(len(xt), k)]))
        shade = (0.3 + 0.7 * np.clip(0.5 + 0.5 * xt, 0, 1)) * (0.2 + 0.8 * np.sqrt(np.maximum(0.0, 1 - xt**2)))
        out[trunk, 0] = (shade * (0.6 + 0.8 * grain))[:, None] * rgb
        out[trunk, 1] = 0.0


def _constant(h, w, rng, p):
    """A uniform map of luminance ``value`` (0: all black): the degenerate scene of the workflow's tests.

    No sources and no texture; every sample set of it is constant, so the
    learning and regression stages skip it (gpcore.values.degenerate_reason)
    while the SH study sees its one coefficient ``c_00``.
    """
    return np.full((h, w, 1, 3), p["value"])


# ----------------------------------------------------------------------------- registry and API

_DIALS = {"source_share": 1.0, "texture_amplitude": 1.0, "photo_noise": 0.0}
_SUN = {"sun_elevation_deg": 35.0, "sun_azimuth_deg": 120.0, "sun_radius_deg": 0.265}
_REGISTRY = {  # kind: (function, defaults, the names of its sources' shares in layer order)
    "arch": (_arch, {**_SUN, "sun_elevation_deg": 60.0, "sun_azimuth_deg": 188.0, "sun_share": 0.16,
                     "opening_width_m": 6.0, "opening_top_m": 6.7, "stone_albedo": 0.2, "ground_albedo": 0.18},
             ("sun",)),
    "sun_sky": (_sun_sky, {**_SUN, "sun_share": 0.4, "ground_albedo": 0.18, "hills_deg": 2.0}, ("sun",)),
    "overcast": (_overcast, {"glow_elevation_deg": 40.0, "glow_azimuth_deg": 150.0, "glow_radius_deg": 7.0,
                             "glow_share": 0.15, "ground_albedo": 0.12, "hills_deg": 3.0}, ("glow",)),
    "studio": (_studio, {"n_softboxes": 3, "softbox_scale": 1.0, "softbox_share": 0.85, "spot_radius_deg": 1.2,
                         "spot_share": 0.05, "wall_albedo": 0.18}, ("softbox", "spot")),
    "window_room": (_window_room, {**_SUN, "sun_elevation_deg": 50.0, "sun_azimuth_deg": 200.0, "sun_share": 0.3,
                                   "n_windows": 2, "window_width_m": 1.4, "window_height_m": 1.5,
                                   "wall_albedo": 0.7, "ground_albedo": 0.18}, ("sun",)),
    "warehouse_lamps": (_warehouse_lamps, {"lamp_rows": 4, "lamps_per_row": 8, "lamp_spacing_m": 9.0,
                                           "row_spacing_m": 11.0, "lamp_radius_m": 0.25, "lamp_share": 0.4},
                        ("lamp",)),
    "night_city": (_night_city, {"n_stars": 600, "skyglow": 15.0, "lamp_radius_m": 0.25, "lamp_share": 0.5,
                                 "window_share": 0.2, "window_width_m": 2.4, "window_height_m": 1.925,
                                 "street_spacing_m": 90.0, "eye_height_m": 30.0}, ("lamp", "window")),
    "forest_canopy": (_forest_canopy, {"sun_elevation_deg": 50.0, "sun_azimuth_deg": 200.0, "sun_share": 0.25,
                                       "leaf_area_index": 2.5, "canopy_frequency": 6.0, "canopy_octaves": 6,
                                       "n_trunks": 40}, ("sun",)),
}
#: the procedural scene set; the registry also holds the degenerate kinds, made for tests
SCENE_KINDS: tuple[str, ...] = tuple(_REGISTRY)
_REGISTRY["constant"] = (_constant, {"value": 1.0}, ())
DEGENERATE_KINDS: tuple[str, ...] = ("constant",)

_RANGES = {  # (low, high) inclusive, for parameters whose range matters; others must be >= 0
    "sun_elevation_deg": (0.5, 90.0), "sun_radius_deg": (1e-3, 5.0), "n_softboxes": (1, 3), "n_windows": (1, 4),
    "lamp_rows": (1, 20), "lamps_per_row": (1, 50), "lamp_spacing_m": (2.0, 50.0), "row_spacing_m": (2.0, 50.0),
    "canopy_octaves": (1, 10), "opening_width_m": (0.5, 11.0), "opening_top_m": (1.0, 7.0),
    "eye_height_m": (10.0, 200.0), "street_spacing_m": (20.0, 500.0), "sun_azimuth_deg": (-360.0, 360.0),
    "glow_elevation_deg": (0.5, 90.0), "glow_azimuth_deg": (-360.0, 360.0), "glow_radius_deg": (2.0, 45.0),
    "softbox_scale": (0.2, 2.0), "spot_radius_deg": (0.05, 5.0), "lamp_radius_m": (0.02, 1.0),
    "window_width_m": (0.3, 3.6), "window_height_m": (0.3, 3.2), "wall_albedo": (0.0, 0.95),
    "stone_albedo": (0.0, 0.95), "ground_albedo": (0.0, 0.95), "texture_amplitude": (0.0, 3.0),
    "photo_noise": (0.0, 0.5), "sun_share": (0.0, 0.99), "glow_share": (0.0, 0.99), "softbox_share": (0.0, 0.99),
    "spot_share": (0.0, 0.99), "lamp_share": (0.0, 0.99), "window_share": (0.0, 0.99),
}


def _kind(kind) -> tuple:
    if kind not in _REGISTRY:
        raise ValueError(f"unknown scene kind {kind!r}; known: {', '.join(SCENE_KINDS + DEGENERATE_KINDS)}")
    return _REGISTRY[kind]


def default_params(kind: str) -> dict:
    """Every tunable parameter of ``kind`` with its default (a fresh dict of JSON-able scalars)."""
    return {**_kind(kind)[1], **_DIALS}


def source_share_limit(kind: str, total: float, params: dict | None = None) -> float:
    """The ``source_share`` dial at which the sources of ``kind`` (with ``params``) hold ``total`` of the power.

    That is ``total / sum_j <name_j>_share``: any dial below it is a valid
    scene (the scaled shares must add up to less than 1); ``inf`` for a
    scene whose sources' shares are all 0.
    """
    merged = {**default_params(kind), **(params or {})}
    base = sum(merged[f"{name}_share"] for name in _kind(kind)[2])
    return total / base if base > 0 else np.inf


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
    total = sum(_shares(merged, *_kind(kind)[2]).values())
    if total >= 1.0:
        names = " + ".join(f"{n}_share" for n in _kind(kind)[2])
        raise ValueError(f"scene kind {kind!r}: source_share * ({names}) = {total:.4g} must stay below 1 "
                         "(the reference light holds the rest of the power)")
    return merged


def _photo_noise(rgb, level, seed):
    """``L (1 + sigma z)`` clipped at 0, ``z`` standard normal per pixel and channel, ``sigma = level * H / 512``.

    The draws come from their own generator (seeded by ``seed``), so the
    noise-free content of a scene does not depend on the level.
    """
    if level == 0.0:
        return rgb
    z = np.random.default_rng([int(seed), 0x9E3779B9]).standard_normal(rgb.shape)
    return rgb * np.maximum(0.0, 1.0 + level * rgb.shape[0] / 512.0 * z)


def _prepare(kind, width, height, seed, params) -> dict:
    """The merged parameters, after checking the kind, the grid and the seed (``ValueError`` naming the bad one)."""
    _kind(kind)
    for name, value in (("width", width), ("height", height)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value <= 0:
            raise ValueError(f"{name} must be a positive integer, got {value!r}")
    if width != 2 * height:
        raise ValueError(f"width must equal 2 * height for an equirect map, got width={width}, height={height}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    return _merge_params(kind, params)


def _render(kind, width, height, seed, params) -> tuple[np.ndarray, dict, dict]:
    p = _prepare(kind, width, height, seed, params)
    fn, _, names = _kind(kind)
    return fn(int(height), int(width), np.random.default_rng(int(seed)), p), _shares(p, *names), p


def light_layers(kind: str, width: int, height: int, seed: int, params: dict | None = None) -> tuple[np.ndarray, dict]:
    """The light layers of scene ``kind`` at unit gain, ``(height, width, J, 3)``, and the shares of its sources.

    Layer 0 is the kind's reference light, layer ``j >= 1`` its ``j``-th
    source; ``shares`` maps each source's name to its share of the power
    (``<name>_share * source_share``), in layer order.
    :func:`data_synth.render.mix_lights` of the two is :func:`generate`'s map
    before photographic noise.
    """
    layers, shares, _ = _render(kind, width, height, seed, params)
    return layers, shares


def generate(kind: str, width: int, height: int, seed: int, params: dict | None = None) -> np.ndarray:
    """Render scene ``kind`` as a ``(height, width, 3)`` float32 equirect map of linear RGB radiance.

    ``width`` must equal ``2 * height``; ``params`` overrides
    :func:`default_params`; the same ``(kind, width, height, seed, params)``
    gives a bit-identical array. The map is the mix of :func:`light_layers`
    that gives every source its share of the power, with photographic noise
    at the level ``photo_noise``.
    """
    layers, shares, p = _render(kind, width, height, seed, params)
    # a kind without sources is its reference light as it is (which may then be black)
    mixed = mix_lights(layers, shares)[0] if shares else layers[:, :, 0]
    rgb = _photo_noise(mixed, p["photo_noise"], seed)
    if not np.isfinite(rgb).all() or (rgb < 0).any():
        raise RuntimeError(f"scene kind {kind!r} produced non-finite or negative radiance")  # a bug, not user input
    return rgb.astype(np.float32)
