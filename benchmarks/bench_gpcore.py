"""Timings of the gpcore hot paths (prints figures; not a test).

1. One profiled-likelihood evaluation (eq 25) at n = 4000 -- building
   ``K + sn'^2 I`` from a chordal-distance matrix precomputed once per point
   set, the guarded Cholesky, the solve and log-determinant -- against a bare
   ``scipy.linalg.cho_factor(lower=True, check_finite=False)`` of a matrix of
   the same size (target: at most 1.3x). Also the path from unit vectors.
2. The same evaluation for 40 dataset columns against one column (target: at
   most 1.2x): one factorisation serves every column.
3. ``gpcore.sh.real_sh`` for L = 50 at n = 5000.

Medians over repetitions of wall-clock and process CPU time; the measured and
the reference calls alternate in each repetition so that load from other
processes hits them alike. The machine may be shared: read ratios, not
absolute times; on a loaded machine two BLAS threads spin against other
processes and wall times become erratic, while ``--threads 1`` CPU times
stay comparable.

Usage: ``python benchmarks/bench_gpcore.py [--quick] [--reps R] [--threads T]``
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np
import scipy.linalg
from threadpoolctl import threadpool_info, threadpool_limits

from gpcore import kernels, sh, sphere
from gpcore.likelihood import profiled_log_likelihood, profiled_log_likelihood_from_factor
from gpcore.regression import covariance_matrix, factorize


def _timed(fn) -> tuple[float, float]:
    """Wall-clock and process CPU seconds of one call."""
    w0, c0 = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - w0, time.process_time() - c0


def _alternate(fns: dict, reps: int) -> dict:
    """Median (wall, cpu) seconds of each callable, run in turn ``reps`` times (after a warm-up).

    On a loaded machine the CPU time of a single-threaded run (``--threads 1``)
    is the figure least disturbed by other processes.
    """
    for fn in fns.values():
        fn()
    times = {name: [] for name in fns}
    for _ in range(reps):
        for name, fn in fns.items():
            times[name].append(_timed(fn))
    return {name: tuple(np.median(np.array(ts), axis=0)) for name, ts in times.items()}


def _ks_lengthscale(n: int) -> float:
    """Eq 36, ``f_g(N) = exp(-0.46 ln N + 0.56)`` (Table 3 setting for ks)."""
    return float(np.exp(-0.46 * np.log(n) + 0.56))


def _print_blas():
    print(f"python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}")
    for lib in threadpool_info():
        print(
            f"  threadpool: {lib.get('internal_api')} {lib.get('version')} "
            f"({lib.get('threading_layer', '-')}), num_threads={lib.get('num_threads')}, "
            f"{lib.get('filepath')}"
        )


def bench_likelihood(n: int, reps: int, columns: int):
    X = sphere.fibonacci_sphere(n) @ sphere.random_rotation(0).T
    R = sphere.chordal_distances(X)  # once per point set (every rotation has the same R)
    rng = np.random.default_rng(1)
    T = np.exp(3.0 * X[:, [0]]) * rng.uniform(0.5, 2.0, columns) + rng.random((n, columns))
    t1 = T[:, 0].copy()
    settings = [(kernels.make("kp0", ls=0.4), 0.1), (kernels.make("ks", ls=_ks_lengthscale(n)), 0.5)]
    print(f"\n(1, 2) profiled likelihood (eq 25), n = {n}, {reps} repetitions; medians, wall [cpu] s")
    head = ("bare C", "bare F", "eq25 dist", "ratio C [F]", "eq25 X", "ratio C", f"{columns} cols", "ratio")
    print(f"  {'kernel':<24}" + "".join(f"{h:>17}" for h in head) + "  jitter")
    for k, sn in settings:
        A = covariance_matrix(k, sn, distances=R)
        AF = np.asfortranarray(A)
        res = _alternate(
            {
                "bare": lambda: scipy.linalg.cho_factor(A, lower=True, check_finite=False),
                "bareF": lambda: scipy.linalg.cho_factor(AF, lower=True, check_finite=False),
                "dist": lambda: profiled_log_likelihood_from_factor(factorize(k, sn, distances=R), t1, "gls"),
                "X": lambda: profiled_log_likelihood(k, sn, X, t1, "gls"),
                "cols": lambda: profiled_log_likelihood_from_factor(factorize(k, sn, distances=R), T, "gls"),
            },
            reps,
        )
        info = factorize(k, sn, distances=R).info
        name = f"{k.name}({k.param}={k.value:.3g}) sn'={sn:g}"

        def cell(key):
            return f"{res[key][0]:.3f} [{res[key][1]:.3f}]"

        def ratio(key, ref):
            return f"{res[key][0] / res[ref][0]:.2f} [{res[key][1] / res[ref][1]:.2f}]"

        cells = (
            cell("bare"), cell("bareF"), cell("dist"),
            f"{res['dist'][0] / res['bare'][0]:.2f} [{res['dist'][0] / res['bareF'][0]:.2f}]",
            cell("X"), ratio("X", "bare"), cell("cols"), ratio("cols", "dist"),
        )
        print(f"  {name:<24}" + "".join(f"{c:>17}" for c in cells) + f"  {info.relative_jitter:g}")
    print(
        "  bare C/F: scipy cho_factor(lower=True, check_finite=False) of a C-/Fortran-ordered Q'\n"
        "  (C pays a transposing copy inside LAPACK's wrapper; factorize builds Q' Fortran-ordered).\n"
        "  ratio C [F]: eq25 wall over bare C [over bare F] (target <= 1.3);\n"
        f"  ratio of {columns} cols: {columns} columns over 1 column, wall [cpu] (target <= 1.2)"
    )


def bench_real_sh(n: int, lmax: int, reps: int):
    X = sphere.fibonacci_sphere(n)
    wall, cpu = _alternate({"real_sh": lambda: sh.real_sh(lmax, X)}, reps)["real_sh"]
    print(f"\n(3) gpcore.sh.real_sh, L = {lmax}, n = {n}: {1e3 * wall:.1f} ms wall, "
          f"{1e3 * cpu:.1f} ms cpu (median of {reps})")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="CI-size run (n = 800, fewer repetitions)")
    p.add_argument("--reps", type=int, default=None, help="repetitions per timing")
    p.add_argument("--threads", type=int, default=None, help="limit BLAS threads (threadpoolctl)")
    args = p.parse_args(argv)
    n, reps = (800, 3) if args.quick else (4000, 5)
    reps = args.reps or reps
    with threadpool_limits(limits=args.threads):
        _print_blas()
        bench_likelihood(n, reps, columns=40)
        bench_real_sh(5000, 50, 3 * reps)


if __name__ == "__main__":
    main()
