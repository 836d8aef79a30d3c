"""Tables of the learning study (gpreport.learning_tables): Table 2, eq 36, Table 3 rule, claims."""

import json

import numpy as np
import pandas as pd
import pytest

from gpreport import paper_values
from gpreport.claims import CLAIM_COLUMNS
from gpreport.learning_claims import learning_claims
from gpreport.learning_records import read_learning_results
from gpreport.learning_tables import (
    TABLE2_NOTE,
    eq36_fits,
    fit_power_law,
    power_law_standard_errors,
    ranking,
    recommend,
    reconstruction_summary,
    summarise,
    support_penalties,
    table2,
    table2_latex,
    table2_markdown,
)


def _rec(kernel="ks", n=500, scene="a", r=0, crit="mle", value=0.2, sn=0.5, statuses=("interior", "interior"),
         near=None, **kw):
    """A learning record of the learner's schema; its near-optimal range defaults to its optimum."""
    param = "sg" if kernel == "kgd" else "ls"
    if near is None:
        near = ((value, value), (sn, sn))
    rec = {"kernel": kernel, "n": n, "scene": scene, "r": r, "criterion": crit, "param": param, "value": value,
           "noise_ratio": sn, "objective": -100.0 if crit == "mle" else 0.5, "log_likelihood": -100.0,
           "white_noise_gain": 10.0, "white_noise": False,
           "status": {param: statuses[0], "noise_ratio": statuses[1]},
           "near_optimal": {param: list(near[0]), "noise_ratio": list(near[1])}, "near_optimal_points": 1,
           "rmse": 0.5, "rmse_sa": 0.4, "rmse_clamped": 0.45}
    rec.update(kw)
    return rec


def _write(tmp_path, name, records):
    p = tmp_path / name
    p.write_text(json.dumps({"meta": {}, "records": records}))
    return p


PAPER = pd.DataFrame([{"kernel": "ks", "n": 500, "criterion": "mle", "param": "ls", "value": 0.26,
                       "noise_ratio": 0.69}])
INTERIOR, LOW, HIGH, UNID = "interior", "lower", "upper", "unidentified"


def _censored_frame(tmp_path, statuses, values, crit="mle", near=None):
    """ks N = 500 records, one per (value, status of the length scale); noise ratios all 0.5, interior."""
    recs = [_rec(r=i, value=v, crit=crit, statuses=(st, INTERIOR), near=None if near is None else (near[i], (0.5, 0.5)))
            for i, (v, st) in enumerate(zip(values, statuses))]
    return read_learning_results([_write(tmp_path, f"{crit}.json", recs)])


def test_a_cell_enters_censored_values_at_their_bound_and_leaves_unidentified_ones_out(tmp_path):
    # box [0.05, 4]: 0.2, 0.3, 0.5 identified; 0.05 twice at the lower bound; 4.0 at the upper; 1.7 unidentified
    values = [0.2, 0.05, 0.3, 4.0, 0.05, 0.5, 1.7]
    statuses = [INTERIOR, LOW, INTERIOR, HIGH, LOW, INTERIOR, UNID]
    s = summarise(_censored_frame(tmp_path, statuses, values)).iloc[0]
    # used: 0.05, 0.05, 0.2, 0.3, 0.5, 4.0 -> mean 5.1 / 6, median (0.2 + 0.3) / 2, censoring below half of 6
    assert s["value_mean"] == pytest.approx(0.85) and s["value_median"] == pytest.approx(0.25)
    assert s["value_median_bound"] == "" and s["value_used"] == 6 and s["datasets"] == 7
    assert (s["value_censored_lower"], s["value_censored_upper"], s["value_unidentified"]) == (2, 1, 1)
    assert s["value_se"] == pytest.approx(np.std([0.05, 0.05, 0.2, 0.3, 0.5, 4.0], ddof=1) / np.sqrt(6))
    assert s["noise_ratio_used"] == 7 and s["noise_ratio_mean"] == pytest.approx(0.5)
    assert s["value_near_lo"] == s["value_near_hi"] == pytest.approx(0.85)  # each range its optimum here
    t = table2(_censored_frame(tmp_path, statuses, values), PAPER)
    md = table2_markdown(t)
    assert "l_s = 0.85 ± 1.55 [0.63], median 0.25, near 0.85-0.85 (0.26)" in md and "| 2/1/1, 0/0/0 of 7 |" in md
    assert TABLE2_NOTE in md and "enters every statistic at the bound" in md
    assert r"$\pm$" in table2_latex(t)


def test_a_median_with_half_its_values_censored_is_only_a_bound(tmp_path):
    # 3 of 6 at the lower bound 0.05: the middle pair 0.05, 0.2 -> median 0.125, at most that
    values = [0.05, 0.05, 0.05, 0.2, 0.3, 0.5]
    s = summarise(_censored_frame(tmp_path, [LOW] * 3 + [INTERIOR] * 3, values)).iloc[0]
    assert s["value_median"] == pytest.approx(0.125) and s["value_median_bound"] == "at most"
    assert s["value_mean"] == pytest.approx(1.15 / 6)
    md = table2_markdown(table2(_censored_frame(tmp_path, [LOW] * 3 + [INTERIOR] * 3, values), PAPER))
    assert "median ≤0.12" in md
    # every value unidentified: no mean, said so
    none = summarise(_censored_frame(tmp_path, [UNID] * 2, [1.0, 2.0])).iloc[0]
    assert none["value_used"] == 0 and np.isnan(none["value_mean"]) and none["value_unidentified"] == 2
    assert "unidentified (0.26)" in table2_markdown(table2(_censored_frame(tmp_path, [UNID] * 2, [1.0, 2.0]), PAPER))


def test_an_rmse_cell_carries_the_mean_near_optimal_interval_of_its_used_datasets(tmp_path):
    values = [0.2, 0.05, 0.4, 1.0]
    near = [(0.1, 0.3), (0.05, 0.15), (0.3, 0.9), (0.02, 3.0)]  # the last one is left out with its value
    df = _censored_frame(tmp_path, [INTERIOR, LOW, INTERIOR, UNID], values, crit="rmse", near=near)
    s = summarise(df).iloc[0]
    assert s["value_mean"] == pytest.approx(0.65 / 3)
    assert (s["value_near_lo"], s["value_near_hi"]) == pytest.approx((0.45 / 3, 1.35 / 3))
    assert (s["noise_ratio_near_lo"], s["noise_ratio_near_hi"]) == pytest.approx((0.5, 0.5))
    assert "near 0.15-0.45" in table2_markdown(table2(df, PAPER.assign(criterion="rmse")))
    assert {"value_near_lo", "value_near_hi", "noise_ratio_near_lo", "noise_ratio_near_hi"} <= set(table2(df, PAPER))


@pytest.mark.parametrize(
    "change, match",
    [
        ({"value": float("nan")}, "field 'value' must be a finite number"),
        ({"noise_ratio": None}, r"lacks field\(s\) \['noise_ratio'\]"),
        ({"white_noise": "no"}, "field 'white_noise' must be true or false"),
        ({"status": {"ls": "interior"}}, "field 'status' must map 'ls' and 'noise_ratio'"),
        ({"status": {"ls": "bound", "noise_ratio": "interior"}}, r"field 'status' has unknown status\(es\) \['bound'\]"),
        ({"status": None}, r"lacks field\(s\) \['status'\]"),
        ({"criterion": "rmse", "rmse": None}, "needs a finite 'rmse'"),
        ({"criterion": "rmse", "near_optimal": None}, "field 'near_optimal' must map"),
        ({"criterion": "rmse", "near_optimal": {"ls": [0.3, 0.5], "noise_ratio": [0.5, 0.5]}},
         "'near_optimal' of 'ls' must be finite .lo, hi. with lo <= 0.2 <= hi"),
        ({"criterion": "rmse", "near_optimal": {"ls": [0.1, 0.3], "noise_ratio": [0.5, None]}}, "of 'noise_ratio'"),
        ({"criterion": "rmse", "near_optimal": {"ls": [0.1, 0.3], "noise_ratio": [0.5, 0.5]},
          "near_optimal_points": 0}, "'near_optimal_points' must be a count >= 1"),
    ],
)
def test_bad_result_files_are_rejected_naming_the_file(tmp_path, change, match):
    p = _write(tmp_path, "bad.json", [_rec(), _rec(r=1, **change)])
    with pytest.raises(ValueError, match="bad.json: record 1.*" + match):
        read_learning_results([p])


def test_unreadable_or_duplicated_results_are_rejected(tmp_path):
    p = tmp_path / "x.json"
    p.write_text("{not json")
    with pytest.raises(ValueError, match="x.json: not a readable learning result"):
        read_learning_results([p])
    q = _write(tmp_path, "dup.json", [_rec(), _rec()])
    with pytest.raises(ValueError, match="dup.json: record .* appears more than once"):
        read_learning_results([q])
    (tmp_path / "norec.json").write_text("{}")
    with pytest.raises(ValueError, match="no 'records'"):
        read_learning_results([tmp_path / "norec.json"])


def test_power_law_fit_against_the_closed_form():
    rng = np.random.default_rng(0)
    n = np.repeat([500, 1000, 2000, 4000], 3).astype(float)
    ls = np.exp(-0.46 * np.log(n) + 0.56 + 0.05 * rng.standard_normal(n.size))
    x, y = np.log(n), np.log(ls)
    slope = np.sum((x - x.mean()) * (y - y.mean())) / np.sum((x - x.mean()) ** 2)
    a, b = fit_power_law(n, ls)
    assert a == pytest.approx(slope, rel=1e-12) and b == pytest.approx(y.mean() - slope * x.mean(), rel=1e-12)
    exact = fit_power_law([500, 4000], np.exp(-0.46 * np.log([500, 4000]) + 0.56))
    assert exact == pytest.approx((-0.46, 0.56), abs=1e-12)
    with pytest.raises(ValueError, match="two or more distinct N"):
        fit_power_law([500, 500], [0.1, 0.2])


def test_eq36_fits_of_the_paper_table2_do_not_give_its_eq36():
    paper = paper_values.table2()
    empty = pd.DataFrame(columns=["kernel", "criterion", "n", "value_mean"])
    fits = eq36_fits(empty, paper, paper_values.eq36()).set_index(["source", "fit_to"])
    assert fits.loc[("paper Table 2", "mle"), "a"] == pytest.approx(-0.5106, abs=1e-3)
    assert fits.loc[("paper Table 2", "both"), "a"] == pytest.approx(-0.5607, abs=1e-3)
    assert np.isnan(fits.loc[("ours", "both"), "a"])  # no ks values of ours: no fit, no crash
    assert tuple(fits.loc[("paper eq 36", "published"), ["a", "b"]]) == paper_values.eq36()


def _learned(kernel, n, values):
    """Learned records of one kernel: per dataset d an mle and an rmse record."""
    recs = []
    for d, (v, sn, ll, e) in enumerate(values):
        recs.append(_rec(kernel, n, "s", d, "mle", v, sn, objective=ll, log_likelihood=ll))
        recs.append(_rec(kernel, n, "s", d, "rmse", v, sn, objective=e, rmse=e))
    return recs


def test_table3_rule_picks_the_smallest_support_within_tolerance(tmp_path):
    n = 1000
    recs = _learned("kp0", n, [(1.2, 0.3, -100.0, 1.0), (1.0, 0.2, -200.0, 2.0)])
    recs += _learned("kgd", n, [(1.4, 0.1, 0, 1), (1.6, 0.3, 0, 1)]) + _learned("ks", n, [(0.1, 0.5, 0, 1)])
    df = read_learning_results([_write(tmp_path, "all.json", recs)])
    # profile at supports 0.2 .. 0.8: penalties shrink with the support
    supports = np.array([0.2, 0.4, 0.6, 0.8])
    ll_loss = np.array([0.1, 0.015, 0.005, 0.0]) * n  # nats in total
    rmse_gain = np.array([0.2, 0.04, 0.01, 0.0])
    prof = {"n": n, "v": supports, "scenes": np.array(["s", "s"]), "rs": np.array([0, 1]),
            "mle_best": np.array([[-100.0, -200.0]]).repeat(4, 0) - ll_loss[:, None],
            "rmse_best": np.array([[1.0, 2.0]]) * (1 + rmse_gain[:, None]),
            "mle_noise_ratio": np.full((4, 2), 0.2), "rmse_noise_ratio": np.full((4, 2), 0.1)}
    pen = support_penalties(prof, df, "kp0")
    assert pen.loc[pen["support"] == 0.2, "ll_penalty"].to_numpy() == pytest.approx([0.1, 0.1])
    assert pen.loc[pen["support"] == 0.4, "rmse_penalty"].to_numpy() == pytest.approx([0.04, 0.04])
    t2 = summarise(df)
    table, rec, med = recommend(df, t2, (-0.5, 1.0), {"kp0": pen}, 0.05, 0.02, [n])
    t = table.set_index("kernel")
    assert t.loc["kp0", "value"] == 0.4  # 0.2 fails both tolerances, 0.4 meets both
    assert (t.loc["kp0", "value_low"], t.loc["kp0", "value_high"]) == (0.2, 0.4)  # a continuum's choice lies there
    assert t.loc["kp0", "noise_ratio"] == pytest.approx(0.15)  # mean of the MLE 0.2 and RMSE 0.1 best ratios
    assert t.loc["kgd", "value"] == pytest.approx(1.5) and t.loc["kgd", "noise_ratio"] == pytest.approx(0.2)
    assert rec["ks"]["value_by_n"][n] == pytest.approx(np.exp(-0.5 * np.log(n) + 1.0))
    # a tolerance nobody meets: the largest candidate, with a note
    table, _, _ = recommend(df, t2, (-0.5, 1.0), {"kp0": pen}, 0.0, -1.0, [n])
    row = table.set_index("kernel").loc["kp0"]
    assert row["value"] == 0.8 and "not met" in row["note"] and row["value_low"] == 0.8  # no bracket below it
    # the smallest candidate chosen: nothing below it was tried, the bracket is the point
    table, _, _ = recommend(df, t2, (-0.5, 1.0), {"kp0": pen}, 1.0, 1.0, [n])
    row = table.set_index("kernel").loc["kp0"]
    assert (row["value"], row["value_low"], row["value_high"]) == (0.2, 0.2, 0.2)


def test_a_chosen_support_is_judged_on_its_candidate_bracket():
    """Table 3's kp0 support is a rule's choice among lattice candidates: its claim's interval runs from the
    candidate below the choice to the choice, so a bracket across the tolerance's edge is undecided."""
    from gpreport.learning_claims import _table3_claims

    paper = pd.DataFrame([{"kernel": "kp0", "param": "ls", "value": 0.4, "noise_ratio": 0.1}])
    ours = {"kernel": "kp0", "value": 0.5485, "noise_ratio": 0.1, "rule": "smallest support", "value_se": np.nan,
            "value_cases": np.nan, "noise_ratio_se": 0.01, "noise_ratio_cases": 40,
            **{f"{c}_{k}": 0 for c in ("value", "noise_ratio")
               for k in ("censored_lower", "censored_upper", "unidentified")}}
    for low, expected in ((0.3939, "undecided"), (0.52, "differs")):
        claims = {c["claim"]: c for c in _table3_claims(pd.DataFrame([{**ours, "value_low": low,
                                                                        "value_high": 0.5485}]), paper)}
        c = claims["table3.kp0.ls"]
        assert (c["low"], c["high"], c["verdict"]) == (low, 0.5485, expected)


def _t2_cell(kernel="kgd", n=4000, criterion="mle", value=1.45, paper=np.nan, se=0.01, near=None, **kw):
    """A hand-made Table 2 row (the columns of ``table2``): 40 datasets, 2 noise ratios unidentified."""
    cell = {"kernel": kernel, "n": n, "criterion": criterion, "param": "sg" if kernel == "kgd" else "ls",
            "datasets": 40, "white_noise": 0, "paper_value": paper,
            "paper_noise_ratio": 0.08 if np.isfinite(paper) else np.nan}
    for col, mean, unid in (("value", value, 0), ("noise_ratio", 0.1, 2)):
        lo, hi = near if near is not None and col == "value" else (np.nan, np.nan)
        cell.update({f"{col}_mean": mean, f"{col}_std": 0.05, f"{col}_se": se, f"{col}_median": mean,
                     f"{col}_median_bound": "", f"{col}_used": 40 - unid, f"{col}_censored_lower": 0,
                     f"{col}_censored_upper": 0, f"{col}_unidentified": unid, f"{col}_scene_std": 0.02,
                     f"{col}_scene_min": mean - 0.03, f"{col}_scene_max": mean + 0.03, f"{col}_scenes": 4,
                     f"{col}_near_lo": lo, f"{col}_near_hi": hi})
    cell.update(kw)
    return cell


def _t3_row(kernel, param, value, noise_ratio=0.2, value_cases=np.nan):
    """A hand-made Table 3 row (the columns of ``recommend``)."""
    counts = {f"{c}_{k}": 0 for c in ("value", "noise_ratio") for k in ("censored_lower", "censored_upper",
                                                                          "unidentified")}
    return {"kernel": kernel, "param": param, "value": value, "noise_ratio": noise_ratio, "rule": "r", "note": "",
            "value_se": 0.01 if np.isfinite(value_cases) else np.nan, "value_cases": value_cases,
            "noise_ratio_se": 0.02, "noise_ratio_cases": 80, **counts}


def test_reconstruction_ranking_and_claims():
    rows = pd.DataFrame([{"kernel": k, "n": 4000, "scene": "arch", "r": r, "rmse": e + 0.01 * r, "rmse_sa": e}
                         for k, e in (("ks", 3.0), ("kp0", 1.0), ("kp1", 2.0), ("kgd", 1.1)) for r in range(2)])
    summary = reconstruction_summary(rows)
    assert ranking(summary, 4000, "arch") == ["kp0", "kgd", "kp1", "ks"]
    assert "rmse_clamped" not in summary.columns  # only the metrics the rows carry
    t2 = pd.DataFrame([_t2_cell(criterion=c, value=v, paper=p) for c, v, p in (("mle", 1.45, 1.38),
                                                                                 ("rmse", 1.7, 1.51))])
    t3 = pd.DataFrame([_t3_row("kgd", "sg", 1.55, 0.1, value_cases=160)])
    paper3 = pd.DataFrame([{"kernel": "kgd", "param": "sg", "value": 1.5, "noise_ratio": 0.1}])
    c = learning_claims(t2, t3, (-0.5, 1.0), rows, "arch", 4000, paper_table3=paper3,
                        paper_eq36=paper_values.eq36(), paper_stability=paper_values.sg_stability(),
                        paper_ranking=paper_values.figure5())
    assert list(c.columns) == CLAIM_COLUMNS + ["note"] and set(c["comparison"]) == {"absolute"}
    c = c.set_index("claim")
    assert c.loc["table2.kgd.N4000.mle.sg", "verdict"] == "reproduced"  # |1.45 - 1.38| <= 0.345
    assert c.loc["table3.kgd.sg", "verdict"] == "reproduced"
    assert c.loc["sg_near_1.5", "reproduced"] == pytest.approx(1.7) and c.loc["sg_near_1.5", "verdict"] == "differs"
    assert c.loc["eq36.a", "verdict"] == "reproduced" and c.loc["eq36.b", "verdict"] == "reproduced"
    assert c.loc["figure5.ranking.rmse", "verdict"] == "reproduced"  # both rotations hold every pair
    assert c.loc["figure5.ranking.rmse.arch", "verdict"] == "reproduced"
    assert c.loc["table2.kgd.N4000.mle.sg", "reproduced"] == 1.45  # full precision, not rounded
    assert c.loc["table2.kgd.N4000.mle.sg", "spread"] == 0.01 and c.loc["table2.kgd.N4000.mle.sg", "n_cases"] == 40
    assert c.loc["table2.kgd.N4000.mle.noise_ratio", "n_cases"] == 38  # 2 of 40 noise ratios unidentified
    assert c.loc["sg_near_1.5", "spread"] == 0.01 and c.loc["sg_near_1.5", "n_cases"] == 40
    assert c.loc["table3.kgd.sg", "spread"] == 0.01 and c.loc["table3.kgd.sg", "n_cases"] == 160
    assert np.isnan(c.loc["eq36.a", "spread"])  # no ks cells: no fit to take a standard error of
    bad = rows.copy()
    bad.loc[0, "rmse"] = np.inf
    with pytest.raises(ValueError, match="non-finite reconstruction RMSE"):
        reconstruction_summary(bad)


def test_figure4_contours_the_excess_over_the_grid_optimum():
    from gpreport.learning_plots import contour_levels, excess_over_optimum

    ll = np.array([[-10.0, -3.0], [np.nan, -2.5]])
    ex = excess_over_optimum("ll", ll)
    assert np.allclose(ex[np.isfinite(ex)], [7.5, 0.5, 0.0]) and np.isnan(ex[1, 0])
    rm = np.array([[0.2, 0.4], [0.25, np.inf]])
    ex = excess_over_optimum("rmse", rm)
    assert np.allclose(ex[0], [0.0, 1.0]) and np.isclose(ex[1, 0], 0.25) and np.isnan(ex[1, 1])
    lv = contour_levels(np.array([0.0, 3.0, 1e3]), floor=0.1, num=5)
    assert np.isclose(lv[0], 0.1) and np.isclose(lv[-1], 1e3) and np.allclose(np.diff(np.log(lv)), np.log(10))
    with pytest.raises(ValueError, match="no finite ll"):
        excess_over_optimum("ll", np.full((2, 2), np.nan))
    with pytest.raises(ValueError, match="smallest RMSE"):
        excess_over_optimum("rmse", np.zeros((2, 2)))


# ----------------------------------------------------------------------------- the paper's values come from the CSVs
def _paper_copy(tmp_path, name, old, new):
    """A copy of ``reports/paper_values/<name>`` with the one text ``old`` replaced by ``new``."""
    text = (paper_values.PAPER_DIR / name).read_text()
    assert text.count(old) == 1, (name, old)
    path = tmp_path / name
    path.write_text(text.replace(old, new))
    return path


def _claims_with(tmp_path, **changed):
    """Learning claims of a small case, with paper values read from the repository or the ``changed`` copies."""
    rows = pd.DataFrame([{"kernel": k, "n": 1000, "scene": "arch", "r": 0, "rmse": e, "rmse_sa": e}
                         for k, e in (("ks", 3.0), ("kp0", 1.0), ("kp1", 2.0), ("kgd", 1.1))])
    t2 = pd.DataFrame([_t2_cell(n=1000)])
    t3 = pd.DataFrame([_t3_row(k, p, v) for k, p, v in (("ks", "ls", np.nan), ("kp0", "ls", 0.5),
                                                         ("kp1", "ls", 0.5), ("kgd", "sg", 1.5))])
    readers = {"table3": paper_values.table3, "eq36": paper_values.eq36, "sg_stability": paper_values.sg_stability,
               "figure5": paper_values.figure5}
    paper = {name: read(changed[name]) if name in changed else read() for name, read in readers.items()}
    claims = learning_claims(t2, t3, (-0.5, 1.0), rows, "arch", 1000,
                             paper_table3=paper["table3"], paper_eq36=paper["eq36"],
                             paper_stability=paper["sg_stability"], paper_ranking=paper["figure5"])
    return claims.set_index("claim")


def test_learning_claims_follow_the_paper_value_files(tmp_path):
    base = _claims_with(tmp_path)
    assert base.loc["eq36.a", "paper"] == -0.46 and base.loc["table3.kp0.ls", "paper"] == 0.4
    assert base.loc["figure5.ranking.rmse", "verdict"] == "reproduced"  # kp0 < kgd < kp1 < ks
    assert base.loc["sg_near_1.5", "verdict"] == "reproduced"  # |1.45 - 1.5| <= 0.1
    changed = _claims_with(
        tmp_path,
        eq36=_paper_copy(tmp_path, "eq36.csv", "a,-0.46", "a,-0.52"),
        table3=_paper_copy(tmp_path, "table3.csv", "kp0,ls,0.4", "kp0,ls,0.55"),
        sg_stability=_paper_copy(tmp_path, "sg_stability.csv", "1.5,0.1", "1.7,0.1"),
        figure5=_paper_copy(tmp_path, "figure5.csv", "kp0,best", "kp1,best"),
    )
    assert changed.loc["eq36.a", "paper"] == -0.52 and changed.loc["eq36.b", "paper"] == base.loc["eq36.b", "paper"]
    assert changed.loc["table3.kp0.ls", "paper"] == 0.55
    assert "sg_near_1.5" not in changed.index
    assert changed.loc["sg_near_1.7", "paper"] == 1.7 and changed.loc["sg_near_1.7", "verdict"] == "differs"
    assert changed.loc["figure5.ranking.rmse", "verdict"] == "differs"  # kp1 (best) < kp0 is reversed


def test_eq36_fits_show_the_published_values_of_the_file(tmp_path):
    published = paper_values.eq36(_paper_copy(tmp_path, "eq36.csv", "b,0.56", "b,0.61"))
    fits = eq36_fits(pd.DataFrame(columns=["kernel", "criterion", "n", "value_mean"]), paper_values.table2(),
                     published).set_index(["source", "fit_to"])
    assert tuple(fits.loc[("paper eq 36", "published"), ["a", "b"]]) == (-0.46, 0.61)


# ----------------------------------------------------------------------------- spreads and the variant criterion
def _two_scene_frame(tmp_path):
    """ks at N = 500: scene a rotations 0.2, 0.4; scene b 0.3, 0.5 and an unidentified 4.0; mle and rmse alike."""
    recs = []
    for crit in ("mle", "rmse"):
        recs += [_rec(scene="a", r=0, crit=crit, value=0.2, sn=0.4), _rec(scene="a", r=1, crit=crit, value=0.4),
                 _rec(scene="b", r=0, crit=crit, value=0.3, sn=0.6), _rec(scene="b", r=1, crit=crit, value=0.5),
                 _rec(scene="b", r=2, crit=crit, value=4.0, statuses=(UNID, INTERIOR))]
    return read_learning_results([_write(tmp_path, "ks.json", recs)])


def _with_clamped(df, shift):
    """``df`` plus a copy of its rmse records as the variant criterion ``rmse_clamped``, values + ``shift``."""
    clamped = df[df["criterion"] == "rmse"].assign(criterion="rmse_clamped", value=lambda d: d["value"] + shift,
                                                   value_near_lo=lambda d: d["value_near_lo"] + shift,
                                                   value_near_hi=lambda d: d["value_near_hi"] + shift)
    return pd.concat([df, clamped], ignore_index=True)


def test_table2_cells_carry_the_standard_error_and_the_spread_over_scenes(tmp_path):
    t = table2(_two_scene_frame(tmp_path), PAPER).set_index("criterion")
    used = np.array([0.2, 0.4, 0.3, 0.5])
    cell = t.loc["mle"]
    assert cell["value_mean"] == pytest.approx(0.35)
    assert cell["value_se"] == pytest.approx(np.std(used, ddof=1) / 2)
    assert (cell["value_scene_min"], cell["value_scene_max"]) == pytest.approx((0.3, 0.4))
    assert cell["value_scene_std"] == pytest.approx(np.std([0.3, 0.4], ddof=1)) and cell["value_scenes"] == 2
    assert cell["noise_ratio_scenes"] == 2 and cell["noise_ratio_se"] == pytest.approx(np.std([0.4, 0.5, 0.6, 0.5, 0.5],
                                                                                             ddof=1) / np.sqrt(5))
    c = learning_claims(t.reset_index(), pd.DataFrame(columns=["kernel"]), (-0.5, 1.0), pd.DataFrame(), "a", 500,
                        paper_table3=paper_values.table3(), paper_eq36=paper_values.eq36(),
                        paper_stability=paper_values.sg_stability(), paper_ranking=PAPER_RANKING).set_index("claim")
    row = c.loc["table2.ks.N500.mle.ls"]
    assert row["paper"] == 0.26 and row["reproduced"] == pytest.approx(0.35)
    assert row["spread"] == pytest.approx(np.std(used, ddof=1) / 2) and row["n_cases"] == 4
    assert "mean of 4 of 5 datasets" in row["note"] and "1 unidentified, left out" in row["note"]
    assert "per-scene means 0.3-0.4" in row["note"] and "median 0.35" in row["note"]
    assert c.loc["table2.ks.N500.mle.noise_ratio", "n_cases"] == 5  # every noise ratio used


PAPER_RANKING = paper_values.figure5()


def test_the_variant_criterion_has_its_own_rows_judged_against_the_paper_rmse(tmp_path):
    df = _with_clamped(_two_scene_frame(tmp_path), shift=0.5)
    paper = pd.concat([PAPER, PAPER.assign(criterion="rmse", value=0.3, noise_ratio=0.7)], ignore_index=True)
    t = table2(df, paper)
    assert list(t["criterion"]) == ["mle", "rmse", "rmse_clamped"]
    assert np.isnan(t.loc[2, "paper_value"])  # the paper has no such criterion
    md = table2_markdown(t)
    assert md.index("RMSE_CLAMPED hyperparameter") > md.index("RMSE hyperparameter")
    assert "l_s = 0.85 ± 0.13 [0.06], median 0.85, near 0.85-0.85 |" in md
    assert r"\multicolumn{3}{c}{RMSE\_CLAMPED}" in table2_latex(t)  # the underscore escaped for LaTeX
    c = learning_claims(t, pd.DataFrame(columns=["kernel"]), (-0.5, 1.0), pd.DataFrame(), "a", 500,
                        paper_table3=paper_values.table3(), paper_eq36=paper_values.eq36(),
                        paper_stability=paper_values.sg_stability(), paper_ranking=PAPER_RANKING).set_index("claim")
    row = c.loc["table2.ks.N500.rmse_clamped.ls"]
    assert row["paper"] == 0.3 and row["reproduced"] == pytest.approx(0.85) and row["verdict"] == "differs"
    assert "our variant criterion" in row["note"] and "paper's RMSE-criterion value" in row["note"]
    assert c.loc["table2.ks.N500.rmse_clamped.noise_ratio", "paper"] == 0.7
    assert "our variant" not in c.loc["table2.ks.N500.rmse.ls", "note"]
    # without the variant, no such rows (and the markdown has no such column group)
    plain = learning_claims(table2(_two_scene_frame(tmp_path), paper), pd.DataFrame(columns=["kernel"]), (-0.5, 1.0),
                            pd.DataFrame(), "a", 500, paper_table3=paper_values.table3(),
                            paper_eq36=paper_values.eq36(), paper_stability=paper_values.sg_stability(),
                            paper_ranking=PAPER_RANKING)
    assert not plain["claim"].str.contains("rmse_clamped").any()


def test_table3_eq36_and_stability_stay_on_the_paper_criteria(tmp_path):
    n = 1000
    recs = _learned("kgd", n, [(1.4, 0.1, 0, 1), (1.6, 0.3, 0, 1)]) + _learned("ks", n, [(0.1, 0.5, 0, 1)])
    df = read_learning_results([_write(tmp_path, "all.json", recs)])
    table, _, _ = recommend(df, summarise(df), (-0.5, 1.0), {}, 0.05, 0.02, [n])
    kgd = table.set_index("kernel").loc["kgd"]
    assert kgd["value"] == pytest.approx(1.5) and kgd["value_cases"] == 4
    assert kgd["value_se"] == pytest.approx(np.std([1.4, 1.4, 1.6, 1.6], ddof=1) / 2)
    assert kgd["noise_ratio_se"] == pytest.approx(np.std([0.1, 0.1, 0.3, 0.3], ddof=1) / 2)
    ks = table.set_index("kernel").loc["ks"]
    assert np.isnan(ks["value_se"]) and np.isnan(ks["value_cases"]) and ks["noise_ratio_cases"] == 2
    variant, _, _ = recommend(_with_clamped(df, shift=5.0), summarise(df), (-0.5, 1.0), {}, 0.05, 0.02, [n])
    pd.testing.assert_frame_equal(variant, table)  # rmse_clamped records do not enter Table 3
    t2 = pd.DataFrame([_t2_cell(criterion=c, value=v) for c, v in (("mle", 1.45), ("rmse", 1.58),
                                                                    ("rmse_clamped", 2.5))])
    c = learning_claims(t2, pd.DataFrame(columns=["kernel"]), (-0.5, 1.0), pd.DataFrame(), "a", 500,
                        paper_table3=paper_values.table3(), paper_eq36=paper_values.eq36(),
                        paper_stability=paper_values.sg_stability(), paper_ranking=PAPER_RANKING).set_index("claim")
    assert c.loc["sg_near_1.5", "reproduced"] == pytest.approx(1.58)  # not the variant's 2.5


def test_eq36_claims_carry_the_least_squares_standard_errors():
    from scipy import stats

    ns = [500, 1000, 2000, 4000]
    ls = {"mle": [0.26, 0.21, 0.13, 0.09], "rmse": [0.3, 0.18, 0.15, 0.08], "rmse_clamped": [9.0, 9.0, 9.0, 9.0]}
    t2 = pd.DataFrame([_t2_cell("ks", n, c, v[i]) for c, v in ls.items() for i, n in enumerate(ns)])
    x, y = np.log(ns * 2), np.log(ls["mle"] + ls["rmse"])
    fit = stats.linregress(x, y)
    se_a, se_b = power_law_standard_errors(ns * 2, ls["mle"] + ls["rmse"])
    assert (se_a, se_b) == pytest.approx((fit.stderr, fit.intercept_stderr), rel=1e-10)
    assert np.isnan(power_law_standard_errors([500, 1000], [0.2, 0.1])).all()  # two points: no residual
    c = learning_claims(t2, pd.DataFrame(columns=["kernel"]), (fit.slope, fit.intercept), pd.DataFrame(), "a", 500,
                        paper_table3=paper_values.table3(), paper_eq36=paper_values.eq36(),
                        paper_stability=paper_values.sg_stability(), paper_ranking=PAPER_RANKING).set_index("claim")
    assert c.loc["eq36.a", "spread"] == pytest.approx(fit.stderr) and c.loc["eq36.a", "n_cases"] == 8
    assert c.loc["eq36.b", "spread"] == pytest.approx(fit.intercept_stderr)  # the variant's 9.0 left out


def _claims_of(t2):
    return learning_claims(t2, pd.DataFrame(columns=["kernel"]), (-0.5, 1.0), pd.DataFrame(), "a", 500,
                           paper_table3=paper_values.table3(), paper_eq36=paper_values.eq36(),
                           paper_stability=paper_values.sg_stability(), paper_ranking=PAPER_RANKING).set_index("claim")


def test_table2_rmse_claims_are_judged_on_their_near_optimal_interval():
    from gpreport.claims import INTERVAL_Z

    # paper 1.51 +- 0.3775 (25 %): T = [1.1325, 1.8875]; the mean 1.45 lies well inside it
    flat = _t2_cell(criterion="rmse", value=1.45, paper=1.51, near=(1.2, 1.9))
    sharp = _t2_cell(criterion="rmse", value=1.45, paper=1.51, near=(1.4, 1.5), n=2000)
    c = _claims_of(pd.DataFrame([flat, sharp]))
    row = c.loc["table2.kgd.N4000.rmse.sg"]
    assert (row["low"], row["high"]) == pytest.approx((1.2 - INTERVAL_Z * 0.01, 1.9 + INTERVAL_Z * 0.01))
    assert row["verdict"] == "undecided"  # the near-optimal set reaches past 1.8875
    assert "near-optimal interval 1.2-1.9" in row["note"]
    assert c.loc["table2.kgd.N2000.rmse.sg", "verdict"] == "reproduced"  # [1.384, 1.516] inside T
    # the noise ratio has no near-optimal range in these cells: its interval is mean -/+ Z se
    nr = c.loc["table2.kgd.N4000.rmse.noise_ratio"]
    assert (nr["low"], nr["high"]) == pytest.approx((0.1 - INTERVAL_Z * 0.01, 0.1 + INTERVAL_Z * 0.01))
    # the stability claim takes the farthest cell's interval with it
    assert c.loc["sg_near_1.5", "high"] == pytest.approx(1.9 + INTERVAL_Z * 0.01)


def test_table3_means_follow_the_censoring_rule(tmp_path):
    n = 1000
    # kgd sg 1.4, 1.6 (mle) and 1.5, 1.7 (rmse); noise ratios 0.001 on the lower bound twice, 0.3, and one
    # unidentified 2.0 (white-noise limit) that is left out
    recs = [_rec("kgd", n, "s", 0, "mle", 1.4, 0.001, statuses=(INTERIOR, LOW)),
            _rec("kgd", n, "s", 1, "mle", 1.6, 2.0, statuses=(INTERIOR, UNID)),
            _rec("kgd", n, "s", 0, "rmse", 1.5, 0.001, statuses=(INTERIOR, LOW)),
            _rec("kgd", n, "s", 1, "rmse", 1.7, 0.3, statuses=(UNID, INTERIOR))]
    df = read_learning_results([_write(tmp_path, "kgd.json", recs)])
    table, rec, _ = recommend(df, summarise(df), (-0.5, 1.0), {}, 0.05, 0.02, [n])
    kgd = table.set_index("kernel").loc["kgd"]
    assert kgd["value"] == pytest.approx(1.5) and kgd["value_cases"] == 3 and kgd["value_unidentified"] == 1
    assert kgd["noise_ratio"] == pytest.approx(0.302 / 3) and kgd["noise_ratio_cases"] == 3
    assert (kgd["noise_ratio_censored_lower"], kgd["noise_ratio_unidentified"]) == (2, 1)
    assert rec["kgd"]["noise_ratio"] == pytest.approx(0.302 / 3)
    t3 = table.assign(paper_value=np.nan)
    c = learning_claims(pd.DataFrame([_t2_cell()]), t3, (-0.5, 1.0), pd.DataFrame(), "a", 500,
                        paper_table3=paper_values.table3(), paper_eq36=paper_values.eq36(),
                        paper_stability=paper_values.sg_stability(), paper_ranking=PAPER_RANKING).set_index("claim")
    note = c.loc["table3.kgd.noise_ratio", "note"]
    assert "mean of 3 noise ratios (2 censored at the lower bound, entered at it; 1 unidentified, left out)" in note
    with pytest.raises(ValueError, match="every learned kgd s_g is unidentified"):
        recommend(df.assign(value_status=UNID), summarise(df), (-0.5, 1.0), {}, 0.05, 0.02, [n])
