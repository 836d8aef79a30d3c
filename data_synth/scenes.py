"""Procedural HDR environment maps with the character of real light probes.

Every kind returns a ``(height, width, 3)`` float32 equirectangular map of
linear RGB radiance (convention of :mod:`gpcore.sphere`: +z up, row 0 at the
zenith, ``phi`` from +x toward +y), deterministic given ``seed`` and the
resolution. Units are relative: each kind's docstring names its unit (e.g. the
zenith sky luminance) and the physical ratios it reproduces.

This module holds the registry (:data:`SCENE_KINDS`, :func:`default_params`,
:func:`generate` and the parameter validation) and one function per kind; the
rendering helpers they share (spectral colours, anti-aliased fields,
coverage-exact source discs, irradiance, skies, landscape, rooms) live in
:mod:`data_synth.render`.
"""

from __future__ import annotations

import numpy as np

from gpcore.equirect import luminance
from gpcore.sphere import angles_from_directions

from .noise import FractalNoise, ValueNoise
from .render import (
    DEG,
    Landscape,
    Room,
    Sun,
    cap_radius,
    cap_solid_angle,
    clear_sky,
    direction,
    hemisphere_irradiance,
    interior,
    lerp,
    overcast_sky,
    render_field,
    room_with_view,
    spectral_rgb,
    splat_discs,
    tangent_basis,
    tile_pattern,
)

__all__ = ["SCENE_KINDS", "default_params", "generate", "spectral_rgb"]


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
    room = Room([-8.0, -6.0, -eye], [5.0, 6.0, 7.0 - eye],
                 _arch_opening(p["opening_width_m"] / 2, -eye, p["opening_top_m"] - eye), yaw_deg=180.0)
    sun = Sun(p, 1.0)
    land = Landscape(rng, clear_sky(sun.direction, 1.0), p["ground_albedo"], sun, hills_deg=2.0)
    stone, grain = ValueNoise(rng), FractalNoise(rng, frequency=1.5, octaves=5)
    tint = np.array([1.25, 1.0, 0.7])  # sandstone
    width, top = p["opening_width_m"], p["opening_top_m"]
    area = width * (top - width / 2) + np.pi * width**2 / 8

    def albedo(q, face):
        u, v = room.uv(q, face)
        wall = face < 4  # stone courses 0.8 x 0.4 m on walls, 1 m flagstones on floor and vault
        tiles = tile_pattern(u, v, np.where(wall, 0.8, 1.0), np.where(wall, 0.4, 1.0), 0.03, stone)
        return (p["stone_albedo"] * tiles * (0.8 + 0.2 * grain(q)))[:, None] * tint

    return room_with_view(h, w, room, land, sun, albedo, [(0.0, 0.45 * top - eye, area)], 0.15)


def _sun_sky(h, w, rng, p):
    """Sun and clear sky: CIE clear sky, a sun disc, textured ground, low hills.

    Unit: zenith sky luminance. The sun disc (radius ``sun_radius_deg``,
    0.265 deg) is ``sun_to_sky`` (1e5) times the zenith (real: 1e5..3e5);
    the sky is 2..10x brighter toward the horizon and the sun; the ground is
    ``rho (E_sky + E_sun) / pi`` with ``rho`` ~ ``ground_albedo``.
    """
    sun = Sun(p, 1.0)
    land = Landscape(rng, clear_sky(sun.direction, 1.0), p["ground_albedo"], sun, p["hills_deg"])
    return render_field(h, w, land) + sun.splat(h, w)


def _overcast(h, w, rng, p):
    """Overcast: CIE overcast sky ``L_z (1 + 2 cos t) / 3`` over textured ground and hills.

    Unit: zenith luminance. Horizon 1/3 of the zenith, ground
    ``rho * 7/9`` of it (the overcast irradiance is ``7 pi / 9 L_z``): peak/median < 10.
    """
    land = Landscape(rng, overcast_sky(1.0), p["ground_albedo"], None, p["hills_deg"])
    return render_field(h, w, land)


def _studio(h, w, rng, p):
    """Studio: dark cyclorama, ``n_softboxes`` rectangular softboxes and one spot lamp.

    Unit: softbox luminance (5600 K, centre 1.2x the edge, black rim). Walls
    of albedo ``wall_albedo`` (0.06, ~1e-3) and a floor of 1.5x that (~1e-2)
    are lit by the softboxes and by the spot's narrow beam; the spot (tungsten
    3200 K, a Fresnel lens of ``spot_radius_deg``) is ``spot_to_softbox``
    (2000) times brighter than a softbox.
    """
    room = Room([-6.0, -6.0, -1.6], [6.0, 6.0, 4.4])
    # azimuth, elevation (deg), distance, half width, half height (m): key, fill, strip light
    layout = np.array([[145, 15, 2.5, 0.9, 0.65], [235, 5, 3.0, 1.0, 0.7], [20, 25, 3.0, 0.3, 0.9]])
    boxes = layout[: p["n_softboxes"]].copy()
    boxes[:, 0] += rng.uniform(-15, 15, len(boxes))  # azimuth jitter
    boxes[:, 1] += rng.uniform(-5, 5, len(boxes))
    lum = spectral_rgb(5600.0)
    pos = boxes[:, 2:3] * direction(boxes[:, 1], boxes[:, 0])
    nrm = -pos / boxes[:, 2:3]
    u, v = tangent_basis(nrm)
    spot_dir = direction(rng.uniform(25, 40), rng.uniform(280, 310))
    spot_rgb = p["spot_to_softbox"] * spectral_rgb(3200.0)
    spot_r = p["spot_radius_deg"] * DEG
    spot_i = spot_rgb * cap_solid_angle(spot_r) * 16.0  # intensity at 4 m: L Omega d^2
    aim = np.array([2.5, 1.5, -1.6]) - 4.0 * spot_dir  # a pool on the floor in front of the key light
    sources = [(pos, nrm, 4.0 * boxes[:, 3:4] * boxes[:, 4:5] * lum, 1.0, 0.3),
               (4.0 * spot_dir, aim / np.linalg.norm(aim), spot_i, 200.0, 0.0)]

    def albedo(q, face):
        a = np.where(face == 4, 1.5 * p["wall_albedo"], p["wall_albedo"])
        return a[:, None] * np.array([1.0, 1.0, 1.0])

    def field(d):
        out = interior(room, d, albedo, None, sources, 0.02 * lum)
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

    return render_field(h, w, field) + splat_discs(h, w, spot_dir, spot_r, spot_rgb)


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
    room = Room([-3.5, -side, -eye], [2.5, side, 2.7 - eye], _window_opening(centres, half, sill - eye, height),
                 yaw_deg=180.0)
    sun = Sun(p, 1.0)
    land = Landscape(rng, clear_sky(sun.direction, 1.0), p["ground_albedo"], sun, hills_deg=1.5)
    plank, grain = ValueNoise(rng), FractalNoise(rng, frequency=2.0, octaves=4)
    wood, plaster = np.array([0.45, 0.28, 0.14]), np.array([0.72, 0.70, 0.66])

    def albedo(q, face):
        u, v = room.uv(q, face)
        floor = (face == 4)[:, None]
        boards = (tile_pattern(v, u, 2.0, 0.15, 0.008, plank) * (0.85 + 0.15 * grain(q * [0.3, 3.0, 1.0])))[:, None]
        return np.where(floor, wood * boards, plaster * (0.97 + 0.03 * grain(q))[:, None])

    openings = [(c, sill + height / 2 - eye, 2 * half * height) for c in centres]
    return room_with_view(h, w, room, land, sun, albedo, openings, 0.1)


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
    room = Room([xs[0] - dx / 2 - 3, ys[0] - dy / 2, -eye], [xs[-1] + dx / 2 + 3, ys[-1] + dy / 2, top - eye])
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
        a[floor] = (0.2 * tile_pattern(u[floor] + 3.0, v[floor] + 3.0, 6.0, 6.0, 0.05, slab, 0.0)
                    * (0.8 + 0.2 * grain(q[floor])))[:, None] * concrete
        a[ceil] = (0.1 * np.where(np.mod(u[ceil], 6.0) < 0.4, 0.3, 1.0))[:, None] * concrete
        low = wall & (v < 7.0 - eye)
        a[low] = (0.1 * tile_pattern(u[low], v[low] + eye, 2.7, 1.5, 0.12, racks, 0.0))[:, None] * cardboard
        hi = wall & ~low
        a[hi] = (0.3 * (0.8 + 0.2 * np.cos(2 * np.pi * u[hi] / 1.0)))[:, None] * steel
        return a

    def field(d):
        p_, face, _ = room.hit(d)
        ceil = face == 5
        out = np.empty_like(d)
        out[~ceil] = interior(room, d[~ceil], albedo, None, sources, 0.1 * e_mean * col)
        out[ceil] = albedo(p_[ceil], face[ceil]) * 0.2 * e_mean * col / np.pi  # lit by the floor only
        return out

    return render_field(h, w, field) + splat_discs(h, w, pos / dist[:, None], cap_radius(omega), lamp_rgb)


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
        return lerp(c_zen, c_glow, np.exp(-e / 0.25)) * (1.0 + p["skyglow"] * np.exp(-e / 0.12))[:, None]

    widths = rng.uniform(0.6, 4.0, 400)
    edges = np.concatenate([[0.0], np.cumsum(widths)])
    edges = edges[: np.searchsorted(edges, 360.0) + 1] * (360.0 / edges[np.searchsorted(edges, 360.0)]) * DEG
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
        return lerp(sky(flat), base[:, None] * c_glow, np.exp(-t / 2000.0))  # haze, 2 km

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
    star_r = 0.01 * DEG
    flux = 2e-3 * 10 ** (-0.4 * mag) * extinction  # zenith-sky units x sr; m = 0 ~ 50x the sky in a 0.35 deg pixel
    star_rgb = flux[:, None] / cap_solid_angle(star_r) * np.array(
        [spectral_rgb(t) for t in rng.uniform(3500, 10000, p["n_stars"])])

    def above_skyline(x):
        return np.arcsin(np.clip(x[:, 2], -1, 1)) > skyline(x)

    return (render_field(h, w, field)
            + splat_discs(h, w, pos / dist[:, None], np.arctan(0.25 / dist), lamp_rgb)
            + splat_discs(h, w, star_dir, star_r, star_rgb, above_skyline))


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
    sky = clear_sky(direction(40.0, 200.0), 1.0)
    lai = p["leaf_area_index"]
    canopy = FractalNoise(rng, frequency=p["canopy_frequency"], octaves=p["canopy_octaves"], gain=0.6)
    leaf_light = FractalNoise(rng, frequency=12.0, octaves=4)
    litter, bark_tex = FractalNoise(rng, frequency=1.5, octaves=6), FractalNoise(rng, frequency=4.0, octaves=4)
    n = p["n_trunks"]
    t_phi, t_dist = rng.uniform(0, 2 * np.pi, n), rng.uniform(2.0, 25.0, n)
    t_half, t_top = np.arctan(rng.uniform(0.12, 0.35, n) / t_dist), np.arctan(rng.uniform(6, 14, n) / t_dist)
    order = np.argsort(-t_dist)  # paint far to near
    mu = (np.arange(200) + 0.5) / 200
    e_under = hemisphere_irradiance(sky) * 2.0 * np.mean(np.exp(-0.5 * lai / mu) * mu)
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

    return render_field(h, w, field)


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
