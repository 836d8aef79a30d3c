"""The default scene set against the statistics of real light, and the time to generate each scene (prints; not a test).

For each of the eight procedural kinds, seeded as the workflow seeds them
(``sha256("<master seed>:<scene>")``, master seed 2022 of ``config.yaml``),
at 1024x512 by default:

* generation time, wall clock and process CPU (target: under 5 s a scene on
  the 2-core reference machine; read CPU time when the machine is shared);
* the luminance statistics of :mod:`gpcore.scene_statistics`: spectrum slope
  (l = 4..48), high-frequency fraction (l >= 16), peak/median, the power
  share of the brightest 0.1 % of the sphere, and the source-dominated flag.

Then the set against the real-probe targets of issue 11 (nine CC0 probes,
``reports/reference_values/real_probes.csv``): slopes from about -3 to
about -0.1, at most two source-dominated scenes, a median high-frequency
fraction of at most 0.15, a median peak/median between 1e2 and 1e4. Peak/median
depends on the resolution (a sub-pixel source's peak is its power over the
pixel's solid angle), which is why the unit test checks 256x128 and this
script the full 1024x512.

Usage: ``python benchmarks/bench_scenes.py [--height H] [--masters 2022 1 7] [--kinds arch ...]``
"""

from __future__ import annotations

import argparse
import hashlib
import time

import numpy as np

from data_synth import scenes
from gpcore.equirect import luminance
from gpcore.scene_statistics import map_statistics

#: real-probe statistics (issue 11): sorted values over nine probes
REAL = {"slope": (-2.91, -2.30, -2.29, -1.63, -0.89, -0.84, -0.81, -0.81, -0.07),
        "high_frequency_fraction": (0.003, 0.037, 0.051, 0.059, 0.059, 0.354, 0.356, 0.491, 0.659),
        "peak_to_median": (95, 109, 461, 1.7e3, 2.3e3, 4.0e3, 7.2e3, 2.9e5, 5.7e5)}


def scene_seed(master: int, scene: str) -> int:
    """The workflow's per-scene seed (workflow/rules/common.smk, ``scene_seed``)."""
    return int(hashlib.sha256(f"{master}:{scene}".encode()).hexdigest()[:8], 16)


def measure(kind: str, height: int, seed: int) -> dict:
    """Generation wall and CPU seconds and the statistics of one scene."""
    w0, c0 = time.perf_counter(), time.process_time()
    rgb = scenes.generate(kind, 2 * height, height, seed)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    return {"kind": kind, "wall": wall, "cpu": cpu, **map_statistics(luminance(rgb))}


def verdicts(rows: list[dict]) -> list[tuple[str, str, bool]]:
    """(target, measured, met) for each property the set must have."""
    slopes = [r["slope"] for r in rows]
    hf = float(np.median([r["high_frequency_fraction"] for r in rows]))
    pm = float(np.median([r["peak_to_median"] for r in rows]))
    n_src = sum(r["source_dominated"] for r in rows)
    worst = max(r["wall"] for r in rows)
    return [
        ("lowest slope about -3 (-3.3 .. -2.7)", f"{min(slopes):.2f}", -3.3 <= min(slopes) <= -2.7),
        ("highest slope about -0.1 (-0.3 .. 0)", f"{max(slopes):.2f}", -0.3 <= max(slopes) <= 0.0),
        ("at most two source-dominated", f"{n_src}", n_src <= 2),
        ("median high-frequency fraction <= 0.15", f"{hf:.3f}", hf <= 0.15),
        ("median peak/median in [1e2, 1e4]", f"{pm:.3g}", 1e2 <= pm <= 1e4),
        ("generation < 5 s a scene (wall)", f"{worst:.2f} s", worst < 5.0),
    ]


def print_table(rows: list[dict], master: int, height: int) -> None:
    print(f"\nmaster seed {master}, {2 * height}x{height}")
    print(f"{'scene':16s} {'slope':>6s} {'hf frac':>8s} {'peak/med':>9s} {'top 0.1%':>9s} {'source':>7s}"
          f" {'wall s':>7s} {'cpu s':>6s}")
    for r in rows:
        print(f"{r['kind']:16s} {r['slope']:6.2f} {r['high_frequency_fraction']:8.3f} {r['peak_to_median']:9.3g}"
              f" {r['brightest_share']:9.3f} {'yes' if r['source_dominated'] else 'no':>7s}"
              f" {r['wall']:7.2f} {r['cpu']:6.2f}")
    for key, label in (("slope", "slope"), ("high_frequency_fraction", "hf frac"), ("peak_to_median", "peak/med")):
        ours = np.array([r[key] for r in rows])
        real = np.array(REAL[key])
        print(f"  {label:9s} set: {ours.min():.3g} .. {ours.max():.3g}, median {np.median(ours):.3g}"
              f"   real probes: {real.min():.3g} .. {real.max():.3g}, median {np.median(real):.3g}")
    for target, value, met in verdicts(rows):
        print(f"  {target}: {value} -> {'met' if met else 'NOT met'}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--height", type=int, default=512)
    ap.add_argument("--masters", type=int, nargs="+", default=[2022])
    ap.add_argument("--kinds", nargs="+", default=list(scenes.SCENE_KINDS), choices=scenes.SCENE_KINDS)
    args = ap.parse_args()
    for master in args.masters:
        rows = [measure(kind, args.height, scene_seed(master, kind)) for kind in args.kinds]
        print_table(rows, master, args.height)


if __name__ == "__main__":
    main()
