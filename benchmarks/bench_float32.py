"""Float32 Cholesky in the eq 25 likelihood: its error in nats and its speed (prints figures; not a test).

Issue 13 asks whether the coarse and middle levels of the hyperparameter search
could factorise ``Q' = K + sn'^2 I`` in single precision. This measures, before
anything relies on it, on the workflow's datasets (every scene x rotation at one
N, as :mod:`bench_learning` loads them):

* the profiled log likelihood (eq 25, GLS mean) from a float32 Cholesky
  (LAPACK ``spotrf``; the triangular solve in float32, ``q``, the mean and
  ``ln|Q'|`` summed in float64) minus the float64 guarded path
  (:func:`gpcore.regression.factorize`), per dataset, in nats (total, not per
  sample), for each kernel over its search box and noise ratios >= 1e-3;
* how many points ``spotrf`` fails on (not positive definite in float32);
* the wall time of ``spotrf`` against ``dpotrf`` of the same matrix (median of
  ``--reps`` alternating calls).

The learned-optimum tolerance of issue 13 is 0.02 nats (MLE); a float32 level
is usable where the error is well below the likelihood differences between the
lattice points that level compares.

    .venv/bin/python benchmarks/bench_float32.py --workdir /tmp/paper_new --n 1000 4000
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np
import scipy.linalg
from bench_learning import datasets
from threadpoolctl import threadpool_info, threadpool_limits

from gpcore import kernels
from gpcore.likelihood import profiled_log_likelihood_from_factor
from gpcore.regression import covariance_matrix, factorize
from gpcore.sphere import chordal_distances

#: points of each kernel's search box (hyperparameter values) and the noise ratios measured
BOX = {"ks": ("ls", [0.03, 0.1, 0.3, 1.0]), "kp0": ("ls", [0.2, 0.5, 1.0, 2.0]),
       "kp1": ("ls", [0.2, 0.5, 1.0, 2.0]), "kgd": ("sg", [1.05, 1.3, 1.6, 1.95])}
NOISE_RATIOS = [1e-3, 1e-2, 0.1, 1.0]
_LN_2PI = float(np.log(2.0 * np.pi))


def float32_log_likelihood(Q: np.ndarray, T: np.ndarray):
    """Eq 25 (GLS mean) per column of ``T`` from a float32 Cholesky of ``Q``; None if ``spotrf`` fails."""
    try:
        L = scipy.linalg.cholesky(Q.astype(np.float32), lower=True, check_finite=False)
    except np.linalg.LinAlgError:
        return None
    n = len(Q)
    scale = np.max(np.abs(T), axis=0)
    rhs = np.column_stack([np.ones(n), T / scale]).astype(np.float32)
    sol = scipy.linalg.solve_triangular(L, rhs, lower=True, check_finite=False).astype(np.float64)
    h, y = sol[:, 0], sol[:, 1:]
    y -= np.outer(h, (h @ y) / (h @ h))
    q_over_n = np.einsum("ij,ij->j", y, y) * scale**2 / n
    logdet = 2.0 * np.sum(np.log(np.diag(L).astype(np.float64)))
    return -0.5 * n - 0.5 * n * np.log(q_over_n) - 0.5 * logdet - 0.5 * n * _LN_2PI


def likelihood_errors(data, kernel_name: str):
    """Rows ``(value, noise_ratio, max |d ll|, median |d ll|)`` over the datasets, or NaN where spotrf fails."""
    param, values = BOX[kernel_name]
    dist = chordal_distances(data.X)
    rows = []
    for v in values:
        k = kernels.make(kernel_name, **{param: v})
        for sn in NOISE_RATIOS:
            ll64 = profiled_log_likelihood_from_factor(factorize(k, sn, distances=dist), data.targets)
            ll32 = float32_log_likelihood(covariance_matrix(k, sn, distances=dist), data.targets)
            err = np.full_like(ll64, np.nan) if ll32 is None else np.abs(ll32 - ll64)
            rows.append((v, sn, float(np.max(err)), float(np.median(err))))
    return param, rows


def cholesky_speed(n: int, reps: int) -> tuple[float, float]:
    """Median wall seconds of ``dpotrf`` and ``spotrf`` on one ks matrix of size ``n`` (alternating calls)."""
    from gpcore.sphere import fibonacci_sphere

    Q = covariance_matrix(kernels.make("ks", ls=0.1), 0.1, fibonacci_sphere(n))
    Q32 = Q.astype(np.float32)
    t64, t32 = [], []
    for _ in range(reps):
        for A, out in ((Q, t64), (Q32, t32)):
            t0 = time.perf_counter()
            scipy.linalg.cholesky(A, lower=True, check_finite=False)
            out.append(time.perf_counter() - t0)
    return float(np.median(t64)), float(np.median(t32))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--workdir", help="a workflow directory with results/samples (else scenes are generated)")
    ap.add_argument("--n", type=int, nargs="+", default=[1000, 4000])
    ap.add_argument("--rotations", type=int, default=5)
    ap.add_argument("--kernels", nargs="+", default=list(BOX))
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()
    blas = [(i["internal_api"], i["num_threads"]) for i in threadpool_info()]
    print(f"machine: {platform.processor() or platform.machine()}, BLAS {blas}, threads used {a.threads}")
    with threadpool_limits(a.threads):
        for n in a.n:
            data = datasets(n, a.workdir, a.rotations)
            t64, t32 = cholesky_speed(n, a.reps)
            print(f"\nN = {n}, {data.targets.shape[1]} datasets; Cholesky dpotrf {t64:.3f} s, spotrf {t32:.3f} s "
                  f"(ratio {t64 / t32:.2f}x)")
            for name in a.kernels:
                param, rows = likelihood_errors(data, name)
                print(f"  {name}: |ll32 - ll64| in nats (max / median over datasets), rows {param}, columns sn'")
                print("    " + f"{param:>6}" + "".join(f"{sn:>18g}" for sn in NOISE_RATIOS))
                for v in BOX[name][1]:
                    cells = [r for r in rows if r[0] == v]
                    text = "".join("            failed" if np.isnan(mx) else f"{mx:>9.3g} / {md:<7.2g}"
                                   for _, _, mx, md in cells)
                    print(f"    {v:>6g}{text}")


if __name__ == "__main__":
    main()
