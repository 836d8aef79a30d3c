"""What the per-dataset learning cache costs and saves (prints figures; not a test).

The scenes (the paper's eight kinds, generated here at ``--width`` x ``--width/2``)
are sampled like the workflow's sample rule (``--rotations`` rotated Fibonacci
sets per N) and learned by :func:`gpstudy.learning.learn` with the paper
config's settings (all three criteria, the default scan of
:class:`gpstudy.learning.LearningSettings`, which is ``config.yaml``'s, or a
``--points`` toy scan, and an ``--eval`` x ``--eval/2`` evaluation grid). Per kernel and N it prints:

1. **one scene changed** (the first scene drawn with another seed), rerun on
   a cache filled by a full run: datasets reused and learned, seconds, whether
   every other dataset's records are bit-for-bit those of the first run, and
   the changed scene's records against a fresh full run on the changed data
   (largest likelihood difference in nats, largest relative RMSE difference,
   optima that moved by more than 1e-9 relative);
2. **a ninth scene added** (a second ``arch`` with another seed) on the cache
   of the eight: the incremental job's seconds against the ninth scene learned
   alone (the bar: at most 1.1 times) and against a full learning of the nine,
   and whether its records are those of the lone learning (``--ninth-only``: this item alone,
   without the full learning of the nine).

Single BLAS thread (``--threads``); seconds are the process's CPU seconds
(evaluator set-up and learning), which a loaded machine inflates less than wall time::

    .venv/bin/python benchmarks/bench_learning_cache.py --width 1024 --n 500 1000 2000 4000 \
        --kernels ks kp0 kp1 kgd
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
from gpstudy.learning import LearningSettings, learn
from gpstudy.learning_cache import LearningCache

SCENES = ["arch", "sun_sky", "overcast", "studio", "window_room", "warehouse_lamps", "night_city", "forest_canopy"]
SEED = 2022
NINTH = "arch_b"  # the scene added in item 2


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


def run(kernel, data, args, cache=None):
    """``(result, CPU seconds)`` of one learn job's work: the evaluator's set-up and the learning."""
    t0 = time.process_time()
    res = learn(SharedEvaluator(kernel, data, mean="gls"), settings(args), cache=cache)
    return res, time.process_time() - t0


def settings(args) -> LearningSettings:
    """The learning settings: the defaults (``config.yaml``'s scan), or a ``--points`` x ``--points`` toy scan."""
    p = args.points
    return LearningSettings() if p is None else LearningSettings(points=p, noise_ratios=p, rmse_points=(p + 1) // 2)


def untimed(records):
    """The records without their wall seconds."""
    return [{k: v for k, v in r.items() if k != "seconds"} for r in records]


def by_key(records):
    return {(r["scene"], r["r"], r["criterion"]): r for r in records}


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


def change_one_scene(kernel, maps, changed, n, args):
    """Full run, then a rerun with the first scene changed on its cache, and a fresh run on the changed data."""
    with tempfile.TemporaryDirectory() as tmp:
        cache = LearningCache(tmp)
        full, _ = run(kernel, datasets(maps, n, args.rotations, args.eval), args, cache)
        data2 = datasets(changed, n, args.rotations, args.eval)
        inc, t_inc = run(kernel, data2, args, cache)
    fresh, _ = run(kernel, data2, args)
    first = SCENES[0]
    same = [r for r in inc.records if r["scene"] != first] == [r for r in full.records if r["scene"] != first]
    return inc, t_inc, same, differences(inc.records, fresh.records, {first})


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, nargs="+", default=[500, 1000])
    ap.add_argument("--kernels", nargs="+", default=["ks", "kp0"])
    ap.add_argument("--width", type=int, default=512, help="scene map width (height = width / 2)")
    ap.add_argument("--rotations", type=int, default=5)
    ap.add_argument("--eval", type=int, default=128, help="evaluation grid width (learning.eval_resolution)")
    ap.add_argument("--points", type=int, default=None,
                    help="a toy scan of this many points per axis (odd); default: the config's 33 x 49")
    ap.add_argument("--ninth-only", action="store_true", help="item 2 only, without the full learning of the nine")
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    if args.points is not None and (args.points < 5 or args.points % 2 == 0):
        ap.error("--points must be odd and at least 5")
    maps = {s: scene_map(s, args.width, SEED + i) for i, s in enumerate(SCENES)}
    changed = {**maps, SCENES[0]: scene_map(SCENES[0], args.width, SEED + 100)}
    ninth = {**maps, NINTH: scene_map("arch", args.width, SEED + 200)}
    print(f"scenes {args.width}x{args.width // 2}, {args.rotations} rotations, eval {args.eval}x{args.eval // 2}, "
          f"scan {settings(args).points} x {settings(args).noise_ratios}, {args.threads} BLAS thread(s)")
    with threadpool_limits(args.threads):
        for kernel in args.kernels:
            for n in args.n:
                report(kernel, n, maps, changed, ninth, args)


def report(kernel, n, maps, changed, ninth, args):
    tag = f"{kernel} N={n}"
    if not args.ninth_only:
        inc, t_inc, same, (dll, drm, moved, k) = change_one_scene(kernel, maps, changed, n, args)
        print(f"{tag}: one scene changed -- reused {inc.meta['cache']['reused']}, learned "
              f"{inc.meta['cache']['searched']}, {t_inc:.1f} s; others bit-for-bit: {same}; changed scene vs fresh "
              f"full run: max |d ll| {dll:.3g} nats, max |d RMSE|/RMSE {drm:.3g}, {moved}/{k} optima moved")
    with tempfile.TemporaryDirectory() as tmp:
        cache = LearningCache(tmp)
        run(kernel, datasets(maps, n, args.rotations, args.eval), args, cache)
        inc, t_inc = run(kernel, datasets(ninth, n, args.rotations, args.eval), args, cache)
    alone, t1 = run(kernel, datasets({NINTH: ninth[NINTH]}, n, args.rotations, args.eval), args)
    same = untimed(r for r in inc.records if r["scene"] == NINTH) == untimed(alone.records)
    full = "" if args.ninth_only else "; full 9 scenes {0:.1f} s ({1:.2f})".format(
        t9 := run(kernel, datasets(ninth, n, args.rotations, args.eval), args)[1], t_inc / t9)
    print(f"{tag}: ninth scene added -- incremental {t_inc:.1f} s (reused {inc.meta['cache']['reused']}), the ninth "
          f"alone {t1:.1f} s: ratio {t_inc / t1:.2f} (bar 1.1){full}; its records those of the lone learning: {same}",
          flush=True)


if __name__ == "__main__":
    main()
