"""A paper run's learned optima against a dense lattice of their objective (prints figures; not a test).

The learn jobs find each dataset's optimum by pattern searches that start from
the model of a 9 x 9 coarse grid (:mod:`gpstudy.search`): local searches.
Where eq 25 has several maxima closer together than a coarse step (the
compactly supported kp0 and kp1 along their support, kgd across its noise
ratio), a search can end on a lower one. This evaluates, per kernel and N, the
objectives of every dataset of a run (``--workdir``: its samples, scene maps and
``results/learning/{kernel}/N{n}.json``) on a lattice spanning the run's search
box (log-spaced, bounds included) and prints, per criterion, how many learned
optima are worse than the lattice's best point, the worst ones with both
positions, and the seconds:

- ``mle`` on a ``--grid`` x ``--grid`` lattice (default 33: the search lattice
  after two of its three halvings), gaps in nats of eq 25, counted above 0.01,
  0.1 and 1;
- ``rmse`` and ``rmse_clamped`` (``--criteria``) on a ``--rmse-grid`` lattice
  (default 17: the RMSE searches' own final lattice, so a gap there is a point
  their search could have reached), gaps as relative RMSE, counted above
  0.1 %, 1 % and 10 %.

A gap is a lower bound on what a search missed (the best point can lie between
lattice points); 0 or less means no lattice point beats the learned optimum.

Without ``--workdir`` the eight scenes are generated at 512 x 256 and sampled on
``--rotations`` rotated Fibonacci sets (as ``bench_learning.py`` does), learned
here by MLE only with ``--search-grid`` and ``--levels``, and their optima checked
the same way (a toy run of the check itself; MLE only, the generated sets carry
no RMSE data).

One BLAS thread; the lattice's rows of noise ratios share one band form
(:class:`gpstudy.evaluator.SharedEvaluator`).

    .venv/bin/python benchmarks/bench_learned_optima.py --workdir <a paper run> --n 500 1000 2000 4000 \
        --criteria mle rmse rmse_clamped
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

from gpstudy.evaluator import RMSE_FIELDS, SharedEvaluator
from gpstudy.learning import learn

#: what a gap is counted above, per criterion: nats of eq 25, relative RMSE
THRESHOLDS = {"mle": (0.01, 0.1, 1.0), "rmse": (1e-3, 1e-2, 0.1), "rmse_clamped": (1e-3, 1e-2, 0.1)}


def by_dataset(records, criterion):
    return {(r["scene"], int(r["r"])): r for r in records if r["criterion"] == criterion}


def learned_records(kernel, n, args):
    """``(datasets, records, learning meta)`` at (kernel, N): the run's, or learned here (MLE only)."""
    if args.workdir is None:
        data = generated_datasets(n, None, args.rotations)
        res = learn(SharedEvaluator(kernel, data, mean="gls"), ("mle",), grid=args.search_grid, levels=args.levels)
        return data, res.records, res.meta
    path = Path(args.workdir) / f"results/learning/{kernel}/N{n}.json"
    doc = json.loads(path.read_text())
    return paper_datasets(args.workdir, n), doc["records"], doc["meta"]


def lattice_points(kernel, data, meta, m, with_rmse):
    """``(values, noise ratios, PointValues in row order, seconds)`` on the ``m x m`` log lattice of the run's
    box, with the RMSEs when ``with_rmse``."""
    ev = SharedEvaluator(kernel, data, mean=meta["mean"])
    (lo, hi), (nlo, nhi) = meta["bounds"][meta["param"]], meta["bounds"]["noise_ratio"]
    vs, ns = (np.exp(np.linspace(np.log(a), np.log(b), m)) for a, b in ((lo, hi), (nlo, nhi)))
    t0 = time.perf_counter()
    out = ev.evaluate([(v, s) for v in vs for s in ns], [with_rmse] * (m * m))
    return vs, ns, out, time.perf_counter() - t0


def save_lattice(path, data, lattice):
    """The lattice's axes, dataset labels and every objective evaluated there, ``(m, m, D)`` each."""
    vs, ns, out, _ = lattice
    fields = ["ll"] + [f for f in RMSE_FIELDS if getattr(out[0], f) is not None]
    arrays = {f: np.array([getattr(o, f) for o in out]).reshape(len(vs), len(ns), -1) for f in fields}
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez(path, v=vs, noise_ratio=ns, scenes=np.array([s for s, _ in data.labels]),
             rs=np.array([r for _, r in data.labels]), **arrays)


def gap(criterion, lattice_best, record):
    """How much better the lattice's best point is than the learned optimum: nats, or relative RMSE."""
    if criterion == "mle":
        return lattice_best - record["log_likelihood"]
    return record["objective"] / lattice_best - 1.0


def report(kernel, n, criterion, data, records, lattice, args):
    """Print one criterion's line (and its worst optima) from ``lattice`` (:func:`lattice_points`); return its gaps."""
    by = by_dataset(records, criterion)
    missing = [lab for lab in data.labels if tuple(lab) not in by]
    if missing:
        raise SystemExit(f"{kernel} N={n}: no {criterion} record for datasets {missing[:3]} in {args.workdir}")
    vs, ns, out, seconds = lattice
    m = len(vs)
    f = np.array([getattr(o, "ll" if criterion == "mle" else criterion) for o in out]).reshape(m, m, -1)
    best = np.argmax if criterion == "mle" else np.argmin
    rows = []
    for d, lab in enumerate(data.labels):
        i, j = np.unravel_index(best(f[:, :, d]), f.shape[:2])
        rec = by[tuple(lab)]
        rows.append((gap(criterion, f[i, j, d], rec), lab, (vs[i], ns[j]), (rec["value"], rec["noise_ratio"])))
    rows.sort(key=lambda row: -row[0])
    gaps = np.array([row[0] for row in rows])
    unit = "nats" if criterion == "mle" else "relative"
    counts = ", ".join(f"> {t:g}: {int(np.sum(gaps > t))}" for t in THRESHOLDS[criterion])
    print(f"{kernel} N={n} {criterion}: {len(gaps)} optima, lattice {m}x{m} in {seconds:.0f} s; worse than the "
          f"lattice's best by ({unit}) {counts}; worst {gaps[0]:.3g}", flush=True)
    for g, lab, at, learned in rows[: args.show]:
        if g > THRESHOLDS[criterion][0]:
            print(f"    {g:9.3g}  {lab[0]} r{lab[1]}: lattice best ({at[0]:.4g}, {at[1]:.4g}), "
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
    ap.add_argument("--criteria", nargs="+", default=["mle"], choices=list(THRESHOLDS))
    ap.add_argument("--grid", type=int, default=33, help="MLE lattice points per axis")
    ap.add_argument("--rmse-grid", type=int, default=17, help="RMSE lattice points per axis")
    ap.add_argument("--show", type=int, default=3, help="worst optima printed per kernel, N and criterion")
    ap.add_argument("--save", default=None, help="directory for each lattice's values ({kernel}_N{n}_{m}.npz)")
    args = ap.parse_args()
    if min(args.grid, args.rmse_grid) < 2:
        ap.error("--grid and --rmse-grid must be at least 2")
    if args.workdir is None and args.criteria != ["mle"]:
        ap.error("without --workdir only --criteria mle (the generated sets carry no RMSE data)")
    gaps = {c: [] for c in args.criteria}
    with threadpool_limits(1):
        for kernel in args.kernels:
            for n in args.n:
                data, records, meta = learned_records(kernel, n, args)
                lattices = {}  # (points per axis, with RMSEs) -> lattice_points: the RMSE criteria share one
                for c in args.criteria:
                    key = (args.grid, False) if c == "mle" else (args.rmse_grid, True)
                    if key not in lattices:
                        lattices[key] = lattice_points(kernel, data, meta, *key)
                        if args.save:
                            save_lattice(Path(args.save) / f"{kernel}_N{n}_{key[0]}.npz", data, lattices[key])
                    gaps[c].append(report(kernel, n, c, data, records, lattices[key], args))
    for c, gs in gaps.items():
        g = np.concatenate(gs)
        print(f"all {c}: " + ", ".join(f"> {t:g}: {int(np.sum(g > t))}" for t in THRESHOLDS[c]) + f" of {len(g)} optima")


if __name__ == "__main__":
    main()
