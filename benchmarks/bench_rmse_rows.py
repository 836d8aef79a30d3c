"""The learner's RMSE rows: the same learning with and without them (prints figures; not a test).

Where a round asks one ``v`` at enough noise ratios for a band form and wants
RMSEs there, ``learn(rmse_rows=True)`` (the default) also evaluates the
RMSE-lattice neighbours of those RMSE points in the same cross-kernel pass and
keeps them hidden until the searches ask (:class:`gpstudy.learning.LatticeObjectives`), instead of a
second pass at that ``v`` in a later round. This runs both on a paper run's
samples and scenes (all three criteria, the workflow's settings), one after the
other in one process, one BLAS thread, and prints per kernel and N: wall
seconds, RMSE-pass seconds and count, points fetched and served, and the
largest change of any learned optimum (value and noise ratio, relative), of
the MLE likelihood (nats) and of the RMSE objectives (%).

    .venv/bin/python benchmarks/bench_rmse_rows.py --workdir <a paper run> --n 1000 2000 --kernels ks kp0 kp1 kgd
"""

from __future__ import annotations

import argparse

from bench_learning import PAPER_SETTINGS, compare_records, paper_datasets
from threadpoolctl import threadpool_limits

from gpstudy.evaluator import SharedEvaluator
from gpstudy.learning import learn


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workdir", required=True, help="a paper run's directory (results/samples, resources/scenes)")
    ap.add_argument("--n", type=int, nargs="+", default=[1000])
    ap.add_argument("--kernels", nargs="+", default=["ks", "kp0", "kp1", "kgd"])
    ap.add_argument("--rotations", type=int, default=5)
    args = ap.parse_args(argv)
    with threadpool_limits(1):
        for n in args.n:
            data = paper_datasets(args.workdir, n, args.rotations)
            for kernel in args.kernels:
                runs = {rows: learn(SharedEvaluator(kernel, data, mean="gls"), rmse_rows=rows, **PAPER_SETTINGS)
                        for rows in (False, True)}
                (off, on), d = (runs[False].meta, runs[True].meta), compare_records(runs[False].records, runs[True].records)
                print(f"{kernel} N={n}: {off['seconds']:.1f} -> {on['seconds']:.1f} s ({on['seconds'] / off['seconds']:.2f}x), "
                      f"RMSE passes {off['rmse_passes']} -> {on['rmse_passes']} "
                      f"({off['seconds_by_step']['rmse']:.1f} -> {on['seconds_by_step']['rmse']:.1f} s), "
                      f"fetched {on['rmse_prefetched_points']}, served {on['rmse_prefetch_served']}; largest change: "
                      f"optimum {d['optimum']:.1e}, {d['nats']:.1e} nats, {d['rmse_pct']:.1e} % RMSE, {d['flags']} flags",
                      flush=True)


if __name__ == "__main__":
    main()
