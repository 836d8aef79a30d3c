"""A paper run's MLE optima against a dense lattice of the likelihood (prints figures; not a test).

The learn jobs find each dataset's eq 25 optimum by pattern searches that start
from the model of a 9 x 9 coarse grid (:mod:`gpstudy.search`): local searches.
Where the likelihood has several maxima closer together than a coarse step (the
compactly supported kp0 and kp1 along their support, kgd across its noise
ratio), a search can end on a lower one. This evaluates, per kernel and N, the
likelihood of every dataset of a run (``--workdir``: its samples, scene maps and
``results/learning/{kernel}/N{n}.json``) on a ``--grid`` x ``--grid`` lattice
spanning the run's search box (log-spaced, bounds included; 33 is the search
lattice after two of its three halvings, so every lattice point is a point the
search could have visited), and prints how many learned optima lie below the
lattice's best point by more than 0.01, 0.1 and 1 nats, the worst ones with
both positions, and the seconds. A gap is a lower bound on what the search
missed (the true maximum can lie between lattice points); 0 means no lattice
point beats the learned optimum by more than rounding.

Without ``--workdir`` the eight scenes are generated at 512 x 256 and sampled on
``--rotations`` rotated Fibonacci sets (as ``bench_learning.py`` does), learned
here by MLE only with ``--search-grid`` and ``--levels``, and their optima checked
the same way (a toy run of the check itself).

One BLAS thread; the lattice's rows of noise ratios share one band form
(:class:`gpstudy.evaluator.SharedEvaluator`).

    .venv/bin/python benchmarks/bench_mle_optima.py --workdir <a paper run> --n 500 1000 2000 4000
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
from bench_learning import datasets as generated_datasets
from bench_learning import paper_datasets
from threadpoolctl import threadpool_limits

from gpstudy.evaluator import SharedEvaluator
from gpstudy.learning import learn

THRESHOLDS = (0.01, 0.1, 1.0)  # nats


def by_dataset(records):
    return {(r["scene"], int(r["r"])): r for r in records if r["criterion"] == "mle"}


def learned_mle(kernel, n, args):
    """``(datasets, MLE records by (scene, r), learning meta)`` at (kernel, N): the run's, or learned here."""
    if args.workdir is None:
        data = generated_datasets(n, None, args.rotations)
        res = learn(SharedEvaluator(kernel, data, mean="gls"), ("mle",), grid=args.search_grid, levels=args.levels)
        return data, by_dataset(res.records), res.meta
    path = Path(args.workdir) / f"results/learning/{kernel}/N{n}.json"
    doc = json.loads(path.read_text())
    return paper_datasets(args.workdir, n), by_dataset(doc["records"]), doc["meta"]


def lattice_likelihood(kernel, data, meta, m):
    """``(values, noise ratios, ll (m, m, D))`` of eq 25 on the ``m x m`` log lattice of the run's box."""
    ev = SharedEvaluator(kernel, data, mean=meta["mean"])
    (lo, hi), (nlo, nhi) = meta["bounds"][meta["param"]], meta["bounds"]["noise_ratio"]
    vs, ns = (np.exp(np.linspace(np.log(a), np.log(b), m)) for a, b in ((lo, hi), (nlo, nhi)))
    out = ev.evaluate([(v, s) for v in vs for s in ns], [False] * (m * m))
    return vs, ns, np.array([o.ll for o in out]).reshape(m, m, -1)


def report(kernel, n, args):
    data, records, meta = learned_mle(kernel, n, args)
    missing = [lab for lab in data.labels if tuple(lab) not in records]
    if missing:
        raise SystemExit(f"{kernel} N={n}: no MLE record for datasets {missing[:3]} in {args.workdir}")
    t0 = time.perf_counter()
    vs, ns, ll = lattice_likelihood(kernel, data, meta, args.grid)
    seconds = time.perf_counter() - t0
    rows = []
    for d, lab in enumerate(data.labels):
        i, j = np.unravel_index(np.argmax(ll[:, :, d]), ll.shape[:2])
        rec = records[tuple(lab)]
        rows.append((ll[i, j, d] - rec["log_likelihood"], lab, (vs[i], ns[j]), (rec["value"], rec["noise_ratio"])))
    rows.sort(key=lambda row: -row[0])
    gaps = np.array([row[0] for row in rows])
    counts = ", ".join(f"> {t:g}: {int(np.sum(gaps > t))}" for t in THRESHOLDS)
    print(f"{kernel} N={n}: {len(gaps)} optima, lattice {args.grid}x{args.grid} in {seconds:.0f} s; below the "
          f"lattice's best by (nats) {counts}; worst {gaps[0]:.3g}", flush=True)
    for gap, lab, at, learned in rows[: args.show]:
        if gap > THRESHOLDS[0]:
            print(f"    {gap:7.3g} nats  {lab[0]} r{lab[1]}: lattice best ({at[0]:.4g}, {at[1]:.4g}), "
                  f"learned ({learned[0]:.4g}, {learned[1]:.4g})")
    return gaps


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--workdir", default=None,
                    help="a paper run's directory (results/samples, results/learning); else generate and learn here")
    ap.add_argument("--rotations", type=int, default=5, help="rotations per scene when generating")
    ap.add_argument("--search-grid", type=int, default=9, help="coarse grid of the search when learning here")
    ap.add_argument("--levels", type=int, default=3, help="MLE step halvings of the search when learning here")
    ap.add_argument("--n", type=int, nargs="+", default=[500, 1000, 2000, 4000])
    ap.add_argument("--kernels", nargs="+", default=["ks", "kp0", "kp1", "kgd"])
    ap.add_argument("--grid", type=int, default=33, help="lattice points per axis")
    ap.add_argument("--show", type=int, default=3, help="worst optima printed per kernel and N")
    args = ap.parse_args()
    if args.grid < 2:
        ap.error("--grid must be at least 2")
    gaps = []
    with threadpool_limits(1):
        for kernel in args.kernels:
            for n in args.n:
                gaps.append(report(kernel, n, args))
    g = np.concatenate(gaps)
    print("all: " + ", ".join(f"> {t:g} nats: {int(np.sum(g > t))}" for t in THRESHOLDS) + f" of {len(g)} optima")


if __name__ == "__main__":
    main()
