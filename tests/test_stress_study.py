"""The numerical stress sweep (gpstudy.stress) at toy scale, and the bar it must meet (issue 12).

The bar: no NaN or Inf output, no exception (every case ``ok``), every
fallback recorded (a jittered factorisation says which relative jitter of
:data:`gpcore.linalg.JITTER_STEPS` it took, after how many attempts), and the
accuracy measured (finite errors against the reference, digits lost beside
the condition estimate's prediction).
"""

import numpy as np
import pandas as pd
import pytest
import scipy.linalg
from threadpoolctl import threadpool_limits

from gpcore import kernels, sphere
from gpcore.linalg import JITTER_STEPS, CholeskyError
from gpcore.regression import covariance_matrix
from gpreport.stress_plots import heatmap_figure
from gpreport.stress_tables import heatmap_grid, stress_markdown, summary
from gpstudy.stress import (
    POINT_SETS,
    StressCase,
    StressGrid,
    bar_failures,
    points,
    run_case,
    run_sweep,
)
from gpstudy.stress_reference import _ldl_logdet, extended_solver, independent_solver


@pytest.fixture(scope="module")
def toy_rows():
    with threadpool_limits(1):
        return run_sweep(StressGrid.toy())


def test_toy_sweep_covers_every_axis(toy_rows):
    df = pd.DataFrame(toy_rows)
    assert set(df["kernel"]) == set(kernels.KERNEL_NAMES)
    assert set(df["point_set"]) == set(POINT_SETS)
    assert {0.0, 3.0} <= set(df["noise_ratio"])
    assert {1e-8, 1e8} <= set(df["value_scale"]) and "float32" in set(df["dtype"])
    assert set(df["reference"]) == {"extended", "independent"}
    # the ill-conditioned ends: ks ls = 2, kgd within 0.01 of 1 and 2
    assert 2.0 in set(df.loc[df.kernel == "ks", "value"])
    assert {1.01, 1.99} <= set(df.loc[df.kernel == "kgd", "value"])


def test_toy_sweep_meets_the_bar(toy_rows):
    assert bar_failures(toy_rows) == []
    df = pd.DataFrame(toy_rows)
    assert (df["status"] == "ok").all()
    for col in ("err_mean", "err_loglik", "err_coefficients", "cond", "digits_lost", "predicted_digits"):
        assert np.isfinite(df[col]).all(), col
    jittered = df[df["relative_jitter"] > 0]
    assert len(jittered) > 0  # the sweep does reach the fallback (duplicates without noise)
    assert (jittered["attempts"] > 1).all() and jittered["relative_jitter"].isin(JITTER_STEPS).all()
    assert (df.loc[df["relative_jitter"] == 0, "attempts"] == 1).all()
    # at small n, whether the posed matrix needed the jitter is recorded too
    small = jittered[jittered["reference"] == "extended"]
    assert small["posed_positive_definite"].isin([0.0, 1.0]).all()


def test_toy_sweep_accuracy_follows_conditioning(toy_rows):
    df = pd.DataFrame(toy_rows)
    good = df[df["cond"] < 1e3]
    assert good["digits_lost"].max() < 3.0  # well conditioned: rounding-level errors
    # no case loses more digits than float64 has, and none more than ~1 beyond the condition's prediction
    assert df["digits_lost"].max() <= 16.0
    assert (df["digits_lost"] <= df["predicted_digits"] + 1.0).all()


def test_exact_duplicates_without_noise_record_jitter():
    row = run_case(StressCase("kp0", 0.5, 0.0, "duplicate", 40), lmax=4, test_points=10)
    assert row["status"] == "ok" and row["relative_jitter"] in JITTER_STEPS and row["attempts"] > 1


def test_invalid_input_is_recorded_not_raised():
    row = run_case(StressCase("ks", 0.5, 0.1, "fibonacci", 30, value_scale=0.0), lmax=4, test_points=10)
    assert row["status"] == "invalid" and "ValueError" in row["message"]
    assert len(bar_failures([row])) == 1


def test_bar_flags_an_unrecorded_fallback():
    row = run_case(StressCase("ks", 0.5, 0.1, "fibonacci", 30), lmax=4, test_points=10)
    assert bar_failures([row]) == []
    row.update(relative_jitter=1e-12, attempts=1)
    assert len(bar_failures([row])) == 1


@pytest.mark.parametrize("kind", POINT_SETS)
def test_point_sets_are_unit_vectors(kind):
    X = points(kind, 51, seed=3)
    assert X.shape == (51, 3) and np.allclose(np.linalg.norm(X, axis=1), 1.0)
    if kind == "duplicate":
        assert np.array_equal(X[:25], X[26:51])
    if kind == "near_duplicate":
        assert np.allclose(np.linalg.norm(X[:25] - X[26:51], axis=1), 1e-9, rtol=1e-3)


def test_reference_solvers_agree_with_numpy():
    X = sphere.fibonacci_sphere(80)
    A = covariance_matrix(kernels.make("kp1", ls=0.7), 0.05, X)
    b = np.sin(np.arange(80.0))
    expected = np.linalg.solve(A, b)
    for solver in (extended_solver(A), independent_solver(A)):
        assert np.allclose(np.asarray(solver.solve(b), dtype=float), expected, rtol=1e-10, atol=1e-12)
        assert float(solver.logdet) == pytest.approx(np.linalg.slogdet(A)[1], rel=1e-12)


def test_reference_solvers_reject_indefinite():
    A = np.array([[1.0, 2.0], [2.0, 1.0]])
    with pytest.raises(CholeskyError):
        extended_solver(A)
    with pytest.raises(CholeskyError):
        independent_solver(A)


def test_ldl_logdet_two_by_two_pivot_of_an_indefinite_matrix_raises():
    # Bunch-Kaufman takes a 2x2 pivot here; its block has det -1 (eigenvalues of both signs)
    A = np.array([[1e-6, 1.0], [1.0, 1e-6]])
    ldu, ipiv, _ = scipy.linalg.lapack.dsytrf(A, lower=1)
    assert (ipiv < 0).all()
    with pytest.raises(CholeskyError, match="determinant"):
        _ldl_logdet(ldu, ipiv)


def test_report_of_toy_sweep(toy_rows, tmp_path):
    df = pd.DataFrame(toy_rows)
    s = summary(df)
    assert list(s["kernel"]) == list(kernels.KERNEL_NAMES) and (s["failures"] == 0).all()
    md = stress_markdown(df)
    assert f"{len(df)} cases; 0 fail the bar" in md
    grid = heatmap_grid(df)
    assert len(grid) == sum(len(v) for v in StressGrid.toy().hyper.values()) * 3
    heatmap_figure(grid).savefig(tmp_path / "h.png")
