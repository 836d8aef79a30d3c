"""What the per-dataset learning cache costs and saves, and what isolated searches change.

The scenes (the paper's eight kinds, generated here at ``--width`` x ``--width/2``)
are sampled like the workflow's sample rule (``--rotations`` rotated Fibonacci
sets per N) and learned by :func:`gpstudy.learning.learn` with the paper
config's search (``--grid``, ``--levels``, ``--rmse-levels``, all three criteria,
``--eval`` x ``--eval/2`` evaluation grid). Per kernel and N it prints:

1. **each isolation of** ``--isolate`` (``none`` = the current shared search, where a
   search may jump to, and model with, points other searches paid for;
   ``scene``; ``dataset``) in a full run of the eight scenes: unique points and
   seconds, and against the shared search the worst MLE likelihood loss (nats;
   the bar is -0.02) and the worst RMSE gain (relative, of the ``rmse`` and
   ``rmse_clamped`` optima; the bar is +0.2 %);
2. **one scene changed** (the first scene drawn with another seed), rerun on
   a cache filled by the full run, per isolation: datasets reused and
   searched, unique points and seconds, whether every other dataset's records
   are bit-for-bit those of the first run, and the changed scene's records
   against a fresh full run on the changed data (largest likelihood difference
   in nats, largest relative RMSE difference, optima that moved by more than
   1e-9 relative);
3. **a ninth scene added** (a second ``arch`` with another seed) on the cache
   of the eight, with the default search: the incremental job's unique points
   and seconds against a full learning of the nine (the issue's bar: at most 1/4),
   and the ninth learned alone (a learn of its datasets only, no cache): its
   seconds against the full nine, and whether its records are those of the
   incremental job (they are, bit for bit: the increment is the scene's own
   learning, so the alone ratio is the floor of the incremental one).

Single BLAS thread (``--threads``); seconds are the process's CPU seconds
(evaluator set-up and learning), which a loaded machine inflates less than wall time. The paper-scale cost (items 2 and 3 of the
shared search only) and the isolation comparison::

    .venv/bin/python benchmarks/bench_learning_cache.py --width 1024 --n 500 1000 2000 4000 \
        --kernels ks kp0 kp1 kgd --isolate none
    .venv/bin/python benchmarks/bench_learning_cache.py --width 1024 --n 500 1000 --kernels ks kp0 kp1 kgd
"""

from __future__ import annotations

import argparse
import tempfile
import time

import numpy as np
from threadpoolctl import threadpool_limits

from data_synth.scenes import generate
from gpcore import sphere
from gpcore.equirect import EquirectLookup, luminance
from gpcore.metrics import scene_scales
from gpstudy.datasets import Datasets, eval_grid
from gpstudy.evaluator import SharedEvaluator
from gpstudy.learning import learn
from gpstudy.learning_cache import LearningCache

SCENES = ["arch", "sun_sky", "overcast", "studio", "window_room", "warehouse_lamps", "night_city", "forest_canopy"]
SEED = 2022
NINTH = "arch_b"  # the scene added in item 3


def scene_map(kind, width, seed):
    return luminance(generate(kind, width, width // 2, seed))


def datasets(maps, n, rotations, eval_width, clamp_quantile=0.999, log_floor=0.01) -> Datasets:
    """Every scene of ``maps`` ({name: map}) x rotation at ``n``, with the RMSE data."""
    P, w = eval_grid({"width": eval_width, "height": eval_width // 2})
    T, R, labels, ref, clamp, floor = [], [], [], [], [], []
    for name, m in maps.items():
        look, scales = EquirectLookup(m), scene_scales(m, clamp_quantile, log_floor)
        for r in range(rotations):
            dirs, rot = sphere.rotated_fibonacci_set(n, SEED, r)
            T.append(look(dirs))
            R.append(rot)
            labels.append((name, r))
            ref.append(look(P))
            clamp.append(scales.clamp)
            floor.append(scales.log_floor)
    return Datasets(sphere.fibonacci_sphere(n), np.column_stack(T), np.stack(R), labels, P,
                    np.column_stack(ref), w, np.array(clamp), np.array(floor))


def run(kernel, data, args, cache=None, isolated=None):
    """``(result, CPU seconds)`` of one learn job's work: the evaluator's set-up and the learning."""
    t0 = time.process_time()
    ev = SharedEvaluator(kernel, data, mean="gls")
    res = learn(ev, ("mle", "rmse", "rmse_clamped"), grid=args.grid, isolate=isolated, cache=cache,
                levels={"mle": args.levels, "rmse": args.rmse_levels, "rmse_clamped": args.rmse_levels})
    return res, time.process_time() - t0


def untimed(records):
    """The records without their wall seconds."""
    return [{k: v for k, v in r.items() if k != "seconds"} for r in records]


def by_key(records):
    return {(r["scene"], r["r"], r["criterion"]): r for r in records}


def optimum_gaps(new, ref):
    """Worst MLE likelihood loss (nats, new - ref) and worst relative RMSE gain over matching records."""
    a, b = by_key(new), by_key(ref)
    ll = [a[k]["objective"] - b[k]["objective"] for k in b if k[2] == "mle"]
    rm = [a[k]["objective"] / b[k]["objective"] - 1 for k in b if k[2] != "mle"]
    return min(ll), max(rm)


def differences(new, ref, scenes):
    """Largest |d ll| (nats, MLE), largest relative |d RMSE| and optima that differ (by more than
    1e-9 relative), over ``scenes``."""
    a, b = by_key(new), by_key(ref)
    keys = [k for k in b if k[0] in scenes]
    ll = max(abs(a[k]["objective"] - b[k]["objective"]) for k in keys if k[2] == "mle")
    rm = max(abs(a[k]["objective"] / b[k]["objective"] - 1) for k in keys if k[2] != "mle")
    moved = sum(not np.allclose([a[k]["value"], a[k]["noise_ratio"]], [b[k]["value"], b[k]["noise_ratio"]],
                                rtol=1e-9, atol=0) for k in keys)
    return ll, rm, moved, len(keys)


def change_one_scene(kernel, maps, changed, n, args, isolated):
    """Full run, then rerun with the first scene changed on its cache; returns the printed row's figures."""
    with tempfile.TemporaryDirectory() as tmp:
        cache = LearningCache(tmp)
        full, t_full = run(kernel, datasets(maps, n, args.rotations, args.eval), args, cache, isolated)
        data2 = datasets(changed, n, args.rotations, args.eval)
        inc, t_inc = run(kernel, data2, args, cache, isolated)
    fresh, _ = run(kernel, data2, args, None, isolated)
    first = SCENES[0]
    others = [r for r in inc.records if r["scene"] != first]
    same = others == [r for r in full.records if r["scene"] != first]
    return full, t_full, inc, t_inc, same, differences(inc.records, fresh.records, {first})


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, nargs="+", default=[500, 1000])
    ap.add_argument("--kernels", nargs="+", default=["ks", "kp0"])
    ap.add_argument("--width", type=int, default=512, help="scene map width (height = width / 2)")
    ap.add_argument("--rotations", type=int, default=5)
    ap.add_argument("--eval", type=int, default=128, help="evaluation grid width (learning.eval_resolution)")
    ap.add_argument("--grid", type=int, default=9)
    ap.add_argument("--levels", type=int, default=3)
    ap.add_argument("--rmse-levels", type=int, default=1)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--isolate", nargs="+", default=["none", "scene", "dataset"],
                    help="search isolations compared (none = the current search; must include none)")
    args = ap.parse_args()
    maps = {s: scene_map(s, args.width, SEED + i) for i, s in enumerate(SCENES)}
    changed = {**maps, SCENES[0]: scene_map(SCENES[0], args.width, SEED + 100)}
    ninth = {**maps, NINTH: scene_map("arch", args.width, SEED + 200)}
    print(f"scenes {args.width}x{args.width // 2}, {args.rotations} rotations, eval {args.eval}x{args.eval // 2}, "
          f"grid {args.grid}, levels {args.levels}/{args.rmse_levels}, {args.threads} BLAS thread(s)")
    with threadpool_limits(args.threads):
        for kernel in args.kernels:
            for n in args.n:
                report(kernel, n, maps, changed, ninth, args)


def report(kernel, n, maps, changed, ninth, args):
    tag = f"{kernel} N={n}"
    rows = {}
    for isolated in args.isolate:
        rows[isolated] = change_one_scene(kernel, maps, changed, n, args, None if isolated == "none" else isolated)
    cur = rows["none"][0]
    print(f"{tag}: full 8 scenes -- current search (isolate none) {cur.meta['unique_points']} points "
          f"{rows['none'][1]:.1f} s")
    for isolated, row in rows.items():
        ll, rm = optimum_gaps(row[0].records, cur.records)
        print(f"{tag}: full 8 scenes -- isolate {isolated}: {row[0].meta['unique_points']} points {row[1]:.1f} s; "
              f"minus current: worst MLE {ll:+.4f} nats (bar -0.02), worst RMSE {100 * rm:+.3f} % (bar +0.2 %)")
    for isolated, (full, _, inc, t_inc, same, (dll, drm, moved, k)) in rows.items():
        print(f"{tag}: one scene changed, isolate {isolated} -- reused "
              f"{inc.meta['cache']['reused']}, searched {inc.meta['cache']['searched']}, "
              f"{inc.meta['unique_points']} points {t_inc:.1f} s; others bit-for-bit: {same}; changed scene vs "
              f"fresh full run: max |d ll| {dll:.3g} nats, max |d RMSE|/RMSE {drm:.3g}, {moved}/{k} optima moved")
    with tempfile.TemporaryDirectory() as tmp:
        cache = LearningCache(tmp)
        run(kernel, datasets(maps, n, args.rotations, args.eval), args, cache)
        inc, t_inc = run(kernel, datasets(ninth, n, args.rotations, args.eval), args, cache)
    full9, t9 = run(kernel, datasets(ninth, n, args.rotations, args.eval), args)
    alone, t1 = run(kernel, datasets({NINTH: ninth[NINTH]}, n, args.rotations, args.eval), args)
    same = untimed(r for r in inc.records if r["scene"] == NINTH) == untimed(alone.records)
    print(f"{tag}: ninth scene added -- incremental {inc.meta['unique_points']} points {t_inc:.1f} s "
          f"(reused {inc.meta['cache']['reused']}), full 9 scenes {full9.meta['unique_points']} points {t9:.1f} s: "
          f"ratio {inc.meta['unique_points'] / full9.meta['unique_points']:.2f} points, {t_inc / t9:.2f} time "
          f"(bar 0.25); the ninth learned alone {alone.meta['unique_points']} points {t1:.1f} s, "
          f"{t1 / t9:.2f} of the full 9, its records those of the incremental job: {same}", flush=True)


if __name__ == "__main__":
    main()
