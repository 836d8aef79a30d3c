"""The evaluator's band-form threshold under the workflow's concurrency (prints figures; not a test).

A ``learn`` job shares one band reduction (:class:`gpcore.shifted_band.ShiftedBand`)
among the noise ratios asked at one hyperparameter value once there are at
least ``band_min_points`` of them, else it factors each by a Cholesky. What
a reduction costs against a Cholesky depends on what else runs: the workflow
runs two learning jobs at once on two cores, and the reduction, more
memory-bound than the Cholesky, slows down more. So this runs, for each
threshold, one MLE learning per kernel **at the same time** (one process per
kernel, one BLAS thread each) on the same datasets, and prints per kernel:
wall seconds, factorisation seconds, Choleskys, band forms and the shifts they
served, and the largest change of the learned log likelihood against the first
threshold (nats; the search is the same, only rounding differs).

    .venv/bin/python benchmarks/bench_band_threshold.py --workdir <a paper run> --n 4000 --kernels kgd kp1 --thresholds 2 6
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from bench_learning import datasets
from threadpoolctl import threadpool_limits

from gpstudy.evaluator import SharedEvaluator
from gpstudy.learning import learn


def learn_once(kernel, n, workdir, rotations, threshold, grid, levels):
    """``(figures, log likelihoods)`` of one MLE learning of ``kernel`` at ``threshold``, one BLAS thread."""
    data = datasets(n, workdir, rotations)
    with threadpool_limits(1):
        ev = SharedEvaluator(kernel, data, mean="gls", band_min_points=threshold)
        res = learn(ev, criteria=("mle",), grid=grid, levels=levels)
    m = res.meta
    figures = {"wall": m["seconds"], "factor": m["seconds_by_step"]["factor"], "chol": m["factorizations"],
               "forms": m["band_forms"], "shifts": m["shift_factors"]}
    return figures, np.array([r["log_likelihood"] for r in res.records])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workdir", default=None, help="workflow directory with results/samples (else generate)")
    ap.add_argument("--n", type=int, default=4000)
    ap.add_argument("--kernels", nargs="+", default=["kgd", "kp1"], help="learned at the same time, one process each")
    ap.add_argument("--thresholds", type=int, nargs="+", default=[2, 6])
    ap.add_argument("--rotations", type=int, default=5)
    ap.add_argument("--grid", type=int, default=9)
    ap.add_argument("--levels", type=int, default=3)
    args = ap.parse_args(argv)
    print(f"N = {args.n}; kernels {args.kernels} at once, one BLAS thread each; MLE, grid {args.grid}, "
          f"levels {args.levels}")
    first = {}
    with ProcessPoolExecutor(max_workers=len(args.kernels)) as pool:
        for thr in args.thresholds:
            jobs = {k: pool.submit(learn_once, k, args.n, args.workdir, args.rotations, thr, args.grid, args.levels)
                    for k in args.kernels}
            for k, job in jobs.items():
                f, ll = job.result()
                first.setdefault(k, ll)
                print(f"band_min_points {thr}, {k}: wall {f['wall']:.1f} s, factorisation {f['factor']:.1f} s, "
                      f"{f['chol']} Choleskys, {f['forms']} band forms serving {f['shifts']} shifts, "
                      f"largest |d ln p| against band_min_points {args.thresholds[0]}: "
                      f"{np.max(np.abs(ll - first[k])):.1e} nats")


if __name__ == "__main__":
    main()
