"""Shifted factorisations ``K + s I`` of one kernel matrix: band reduction against tridiagonal and Cholesky.

The learners and Figure 4 factor one kernel matrix ``K`` at many noise ratios.
This prints, per n and one BLAS thread (median of ``--reps`` runs, all in this
one run, and as a ratio to the float64 Cholesky of the same matrix):

* ``dpotrf``: one guarded Cholesky of ``K + s I`` (what each point costs without a shared form);
* ``dsytrd``: the Householder tridiagonalisation (the shared form used before the band reduction);
* ``sy2sb kd=..``: :class:`gpcore.shifted_band.ShiftedBand` at each half-bandwidth (reduction,
  the blocks of ``Q``), and ``per shift``: one band factor plus the half solve of 40 columns
  (the 8 scenes x 5 rotations of a learning job) through ``Q^T``, for the first shift of a row
  and for the next ones (``next``: the form keeps ``Q^T Y`` of the same targets);
* the break-even: the number of shifts from which one form beats one Cholesky per shift;
* accuracy: the largest difference of ``ln|K + s I|`` and of ``|S^{-1} y|^2`` against the
  guarded Cholesky over the shifts, relative to the Cholesky's value.

    .venv/bin/python benchmarks/bench_shifted_band.py --n 1000 2000 4000 --reps 3
"""

from __future__ import annotations

import argparse

import numpy as np
import scipy.linalg.lapack
from bench_sh_study import median_time
from threadpoolctl import threadpool_info, threadpool_limits

from gpcore import kernels, linalg
from gpcore.shifted_band import ShiftedBand, band_reduction_routine

SHIFTS = (1e-6, 1e-4, 1e-2, 1.0, 9.0)  # sn'^2 for noise ratios 1e-3 .. 3, the learners' box


def accuracy(form, K, Y):
    """Largest relative differences of the log determinant and the quadratic forms, over :data:`SHIFTS`."""
    worst_ld = worst_q = 0.0
    for s in SHIFTS:
        ch, bf = linalg.guarded_cholesky(K, shift=s), form.factor(s)
        worst_ld = max(worst_ld, abs(bf.logdet() - ch.logdet()) / abs(ch.logdet()))
        qc, qb = (ch.solve_lower(Y) ** 2).sum(0), (bf.solve_lower(Y) ** 2).sum(0)
        worst_q = max(worst_q, float(np.max(np.abs(qb - qc) / qc)))
    return worst_ld, worst_q


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, nargs="+", default=[1000, 2000, 4000])
    ap.add_argument("--bandwidths", type=int, nargs="+", default=[64, 128, 256])
    ap.add_argument("--kernel", default="ks")
    ap.add_argument("--value", type=float, default=0.3, help="the kernel's hyperparameter (a dense matrix)")
    ap.add_argument("--reps", type=int, default=3)
    args = ap.parse_args(argv)
    blas = [(i["internal_api"], i.get("version"), i.get("architecture")) for i in threadpool_info()]
    print(f"band reduction routine: {band_reduction_routine()}; BLAS {blas}; 1 thread; "
          f"kernel {args.kernel} {kernels.HYPER_NAMES[args.kernel]}={args.value}, random directions")
    rng = np.random.default_rng(0)
    kern = kernels.make(args.kernel, **{kernels.HYPER_NAMES[args.kernel]: args.value})
    with threadpool_limits(1):
        for n in args.n:
            X = rng.normal(size=(n, 3))
            K = kern.gram(X / np.linalg.norm(X, axis=1, keepdims=True))
            Y = rng.normal(size=(n, 40))
            chol = median_time(lambda: linalg.guarded_cholesky(K, shift=1e-2), args.reps)
            lwork = int(scipy.linalg.lapack.dsytrd_lwork(n, lower=1)[0])
            sytrd = median_time(lambda: scipy.linalg.lapack.dsytrd(K, lower=1, lwork=lwork), args.reps)
            print(f"n={n}: dpotrf {chol:.3f} s (1.00); dsytrd {sytrd:.3f} s ({sytrd / chol:.2f})")
            for kd in args.bandwidths:
                form = ShiftedBand(K, bandwidth=kd)
                red = median_time(lambda: ShiftedBand(K, bandwidth=kd), args.reps)
                other = iter([Y, Y[::-1]] * args.reps)  # alternating targets: Q^T Y is applied every time
                shift = median_time(lambda: form.factor(1e-2).solve_lower(next(other)), args.reps)
                form.factor(1e-2).solve_lower(Y)
                again = median_time(lambda: form.factor(1e-2).solve_lower(Y), args.reps)
                even = f"from {int(np.ceil(red / (chol - shift)))} shifts" if shift < chol else "never"
                ld, q = accuracy(form, K, Y)
                print(f"  sy2sb kd={form.kd}: form {red:.3f} s ({red / chol:.2f}), per shift {shift:.4f} s "
                      f"({shift / chol:.3f}; next {again:.4f} s, {again / chol:.3f}); beats one Cholesky per shift {even}; "
                      f"rel. error ln|K+sI| {ld:.1e}, quadratic forms {q:.1e}")


if __name__ == "__main__":
    main()
