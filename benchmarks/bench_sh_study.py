"""Timings of the SH study's hot paths (prints figures; not a test).

1. Reference coefficients: QMC IPI with ``--reference`` points (paper 1.5e6) up
   to L = 50 for one map, and the exact per-cell quadrature used to check it.
2. Per sample count n (paper scale: 8 scenes x 30 rotations = 240 columns,
   L = 50): the GP path (covariance matrix, guarded Cholesky, solves, c* for
   all columns), IPI for all columns, and the nested least-squares errors;
   and the total of one :meth:`gpstudy.sh_study.SHStudy.evaluate`.
3. Rotation of the GP coefficients at L = 10, 30, 50: eq 35 (rotate the
   samples, n = 2000) versus the Ivanic-Ruedenberg Wigner-D and the exact
   quadrature re-projection; and the closed-form z rotation of 30 angles.
4. The Fibonacci set's half turn, per n (240 columns, L = 50), old against
   new in one run: the GP solve by the guarded Cholesky of ``Q'`` (old) or
   its two half-turn blocks refined once (:class:`gpcore.half_turn.HalfTurnSolver`),
   and the nested least squares with one normal matrix (old) or its two
   parity blocks in the axis frame, over every point ("classes") and with each
   half-turn pair's points entering once (``half_turn=True``, the study's path);
   median seconds, the ratio to old, and the largest relative difference of the
   squared errors behind ``Er`` (eq 39) from old.

The machine may be shared with other jobs: medians of a few repetitions.
Usage: ``python benchmarks/bench_sh_study.py [--quick] [--reps R] [--reference N] [--only-half-turn]``
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from threadpoolctl import threadpool_info

from gpcore import kernels, metrics, sh, sh_rotation
from gpcore.equirect import EquirectLookup, pixel_directions
from gpcore.half_turn import axis_azimuth, parity
from gpcore.regression import GaussianProcess
from gpcore.sh_gp import coefficients_from_fit
from gpcore.sh_lsq import nested_lsq_errors
from gpcore.sphere import fibonacci_sphere, random_rotation, rotation_about_z
from gpstudy import sh_study


def median_time(fn, reps: int) -> float:
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def synthetic_map(height: int, seed: int) -> np.ndarray:
    """A sky-like map with a bright, small sun (values only matter for realism of the lookups)."""
    d = pixel_directions(height, 2 * height)
    sun = np.array([0.3, 0.5, 0.81])
    sun /= np.linalg.norm(sun)
    rng = np.random.default_rng(seed)
    return 1 + d[..., 2].clip(0) + 500 * (d @ sun > 0.9995) + 0.1 * rng.random(d.shape[:2])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small sizes (seconds)")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--reference", type=int, default=1_500_000)
    ap.add_argument("--only-half-turn", action="store_true", help="section 4 only")
    args = ap.parse_args()
    lmax, height = (20, 128) if args.quick else (50, 512)
    ns = [500, 1000] if args.quick else [1000, 2000, 4000, 8000]
    ref_n = min(args.reference, 100_000) if args.quick else args.reference
    scenes, rotations = 8, 30
    blas = [(d.get("internal_api"), d.get("num_threads")) for d in threadpool_info()]
    print(f"SH study benchmark: lmax={lmax}, {scenes} scenes x {rotations} rotations, BLAS {blas}")

    img = synthetic_map(height, 0)
    lookup = EquirectLookup(img)
    maps = [synthetic_map(height, s) for s in range(scenes)]
    lookups = [EquirectLookup(m) for m in maps]
    kernel = kernels.make("kgd", sg=1.5)
    half_turn_ns = [200, 500] if args.quick else [500, 1000, 2000, 4000, 8000]
    if args.only_half_turn:
        refs = sh.reference_coefficients(lambda d: np.column_stack([f(d) for f in lookups]), lmax, ref_n)
        study = sh_study.SHStudy(kernel, 0.1, lmax, sh_study.rotation_angles(0, rotations), lookups, refs, 1e-4)
        half_turn_section(study, half_turn_ns, args.reps)
        return
    t_ref = median_time(lambda: sh.reference_coefficients(lookup, lmax, ref_n), 1)
    t_all = median_time(lambda: sh.reference_coefficients(lambda d: np.column_stack([f(d) for f in lookups]), lmax, ref_n), 1)
    t_exact = median_time(lambda: sh.equirect_quadrature_coefficients(img, lmax), 1)
    print(f"\n1. reference, {2 * height}x{height} maps, L={lmax}, {ref_n:,} QMC points")
    print(f"   one map:                           {t_ref:8.2f} s")
    print(f"   {scenes} maps in one pass (shared basis): {t_all:8.2f} s   (what rule sh_reference does)")
    print(f"   exact per-cell quadrature, one map: {t_exact:7.2f} s")

    a = None
    print(f"\n2. per sample count n ({scenes * rotations} columns, L={lmax}); seconds")
    print(f"   {'n':>6} {'GP (K, chol, c*)':>17} {'IPI':>7} {'LSQ nested':>11} {'evaluate()':>11}")
    refs = np.random.default_rng(1).normal(size=((lmax + 1) ** 2, scenes))
    study = sh_study.SHStudy(kernel, 0.1, lmax, sh_study.rotation_angles(0, rotations), lookups, refs, 1e-4)
    for n in ns:
        X = fibonacci_sphere(n)
        t = np.random.default_rng(n).random((n, scenes * rotations))
        reps = 1 if n >= 4000 else args.reps

        def gp_path():
            gp = GaussianProcess(kernel, 0.1, mean="sample").fit(X, t)
            return coefficients_from_fit(gp, lmax, coefficients=a)

        t_gp = median_time(gp_path, reps)
        t_ipi = median_time(lambda: sh.ipi_coefficients(X, t, lmax), reps)
        ref_cols = np.zeros(((lmax + 1) ** 2, t.shape[1]))
        t_lsq = median_time(lambda: nested_lsq_errors(X, t, lmax, 1e-4, ref_cols), reps)
        t_eval = median_time(lambda: study.evaluate(n), 1)
        print(f"   {n:6d} {t_gp:17.2f} {t_ipi:7.2f} {t_lsq:11.2f} {t_eval:11.2f}")

    print("\n3. rotation of GP coefficients (ms per rotation, median)")
    X = fibonacci_sphere(500 if args.quick else 2000)
    gp = GaussianProcess(kernel, 0.1, mean="sample").fit(X, lookup(X))
    Ls = [5, 10, 20] if args.quick else [10, 30, 50]
    rows, _ = sh_rotation.fast_rotation_check(gp, [random_rotation(i) for i in range(5)], Ls)
    print(f"   {'L':>4} {'eq 35':>8} {'IR Wigner':>10} {'quadrature':>11} {'max rel diff':>13}")
    for r in rows:
        diff = max(r["rel_diff_eq35_vs_recursion"], r["rel_diff_eq35_vs_quadrature"])
        print(f"   {r['L']:4d} {r['ms_per_rotation_eq35']:8.2f} {r['ms_per_rotation_recursion']:10.2f} "
              f"{r['ms_per_rotation_quadrature']:11.2f} {diff:13.1e}")
    c = np.random.default_rng(2).normal(size=((lmax + 1) ** 2, scenes))
    angles = sh_study.rotation_angles(0, rotations)
    t_z = median_time(lambda: sh_rotation.rotate_z(c, angles), args.reps)
    print(f"   closed-form z rotation of {scenes} coefficient sets by {rotations} angles, L={lmax}: {1e3 * t_z:.2f} ms")
    refs = sh.reference_coefficients(lambda d: np.column_stack([f(d) for f in lookups]), lmax, ref_n)
    study = sh_study.SHStudy(kernel, 0.1, lmax, angles, lookups, refs, 1e-4)
    half_turn_section(study, half_turn_ns, args.reps)


def half_turn_section(study, ns, reps):
    """Section 4: old and new GP and least-squares paths of :class:`gpstudy.sh_study.SHStudy` at each n."""
    lmax = study.lmax
    print(f"\n4. half-turn blocks, old vs new ({study._refs.shape[1]} columns, L={lmax}); median seconds of {reps}")
    print(f"   {'n':>6} {'GP old':>7} {'GP new':>7} {'ratio':>6} {'max rel':>8}   "
          f"{'LSQ old':>7} {'classes':>7} {'ratio':>6} {'max rel':>8} {'paired':>7} {'ratio':>6} {'max rel':>8}")

    def gp_old(X, t):
        gp = GaussianProcess(study.kernel, study.noise_ratio, mean="sample").fit(X, t)
        return metrics.prefix_sums((coefficients_from_fit(gp, lmax) - study._refs) ** 2, lmax)

    def gp_new(n, X, t):
        return metrics.prefix_sums((study._gp_coefficients(n, X, t) - study._refs) ** 2, lmax)

    def lsq_classes(X, t):  # the parity blocks over every point: the study's path before the pairs
        beta = axis_azimuth(len(X))
        return nested_lsq_errors(X @ rotation_about_z(-beta).T, t, lmax, study.lsq_regularization,
                                 sh_rotation.rotate_z(study._refs, -beta), classes=parity(lmax))

    for n in ns:
        X, t = study.samples(n)
        row = []
        for old, *new in ((lambda: gp_old(X, t), lambda: gp_new(n, X, t)),
                          (lambda: nested_lsq_errors(X, t, lmax, study.lsq_regularization, study._refs),
                           lambda: lsq_classes(X, t), lambda: study._lsq_errors(X, t))):
            a, t_old = old(), median_time(old, reps)
            cells = [f"{t_old:7.2f}"]
            for fn in new:
                b, t_new = fn(), median_time(fn, reps)
                cells.append(f"{t_new:7.2f} {t_old / t_new:5.2f}x {np.max(np.abs(b / a - 1)):8.1e}")
            row.append(" ".join(cells))
        print(f"   {n:6d} {row[0]}   {row[1]}")


if __name__ == "__main__":
    main()
