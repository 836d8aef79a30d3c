"""The paper's conclusions answered (gpreport.findings) from hand-made claims, and the claims added for them:
the eq 36 curve, the MLE / RMSE agreement, the paper's Table 3 as a setting (gpreport.learning_conclusions,
gpreport.paper_setting) and the fixed-n comparisons of the SH study (gpreport.fixed_n_claims)."""

import math

import numpy as np
import pandas as pd
import pytest

from gpreport import paper_values
from gpreport.claims import claim_row, claims_frame, ordering_claim_row
from gpreport.findings import (
    FINDINGS,
    FINDINGS_LINK,
    NOT_EVALUATED,
    Finding,
    combine,
    eq36_remark,
    findings_figure,
    findings_markdown,
    findings_table,
    judge,
    with_findings_link,
)
from gpreport.fixed_n_claims import fixed_n_claims
from gpreport.learning_conclusions import PAPER_SETTING_RANKING, eq36_curve_claims, mle_rmse_claims
from gpreport.learning_tables import fit_power_law, power_law_covariance, power_law_standard_errors
from gpreport.paper_setting import paper_setting

CONCLUSIONS = paper_values.conclusions()


def _claims(verdicts: dict) -> pd.DataFrame:
    """A claims table ``claim -> verdict`` (any of the five classes) with plain numbers behind each row."""
    return pd.DataFrame([{"claim": c, "verdict": v, "paper": 1.0, "reproduced": 0.5, "tolerance": 0.1,
                          "comparison": "absolute", "n_cases": 3, "note": ""} for c, v in verdicts.items()],
                        columns=["claim", "verdict", "paper", "reproduced", "tolerance", "comparison", "n_cases", "note"])


# ----------------------------------------------------------------------------- the rule
@pytest.mark.parametrize("verdicts, expected", [
    (["reproduced", "reproduced"], "holds"),
    (["reproduced", "not evaluated"], "holds"),  # a claim without a value does not decide
    (["reproduced", "differs", "undecided"], "fails"),  # one decided difference fails it
    (["reproduced", "undecided"], "undecided"),  # the interval straddles a bound: not settled
    (["reproduced", "tie"], "undecided"),  # no detectable difference does not support an ordering
    (["tie", "tie"], "undecided"),
    (["not evaluated", "absent"], NOT_EVALUATED),
    ([], NOT_EVALUATED),
])
def test_the_rule_from_claim_verdicts_to_a_finding(verdicts, expected):
    assert combine(verdicts) == expected


PER_SCENE = Finding("ranking", r"^rank\.(?P<scene>.+)$")


@pytest.mark.parametrize("verdicts, expected, scenes", [
    ({"a": "reproduced", "b": "reproduced"}, "holds", {"a": "holds", "b": "holds"}),
    ({"a": "reproduced", "b": "differs", "c": "undecided"}, "holds on 1 of 3 scenes", None),
    ({"a": "differs", "b": "undecided"}, "fails", None),
    ({"a": "undecided", "b": "tie"}, "undecided", None),
    ({"a": "not evaluated", "b": "not evaluated"}, NOT_EVALUATED, {}),
    ({"a": "reproduced", "b": "not evaluated"}, "holds", {"a": "holds"}),  # b is not judged: not in m
])
def test_a_per_scene_finding_counts_the_scenes_it_holds_on(verdicts, expected, scenes):
    claims = _claims({f"rank.{s}": v for s, v in verdicts.items()} | {"rank": "differs", "other.a": "differs"})
    verdict, per = judge(claims, PER_SCENE)
    assert verdict == expected
    if scenes is not None:
        assert per == scenes


def test_a_degree_group_keeps_the_largest_degree_only():
    f = Finding("fewer_samples", r"^cmp\.L(?P<degree>\d+)$")
    claims = _claims({"cmp.L10": "differs", "cmp.L50": "reproduced", "cmp.L9": "differs", "cmp.L50.x": "differs"})
    assert judge(claims, f)[0] == "holds"
    assert judge(claims.assign(verdict=["reproduced", "undecided", "reproduced", "differs"]), f)[0] == "undecided"


def test_every_finding_has_a_quoted_conclusion_and_a_title():
    assert {f.conclusion for f in FINDINGS} == set(CONCLUSIONS.index)
    table = findings_table(_claims({}), CONCLUSIONS)
    assert len(table) == len(FINDINGS) and (table["verdict"] == NOT_EVALUATED).all()
    with pytest.raises(ValueError, match=r"lacks conclusion\(s\) \['eq36'\]"):
        findings_table(_claims({}), CONCLUSIONS.drop(index="eq36"))


# ----------------------------------------------------------------------------- findings rows from hand-made claims
def _manifest() -> pd.DataFrame:
    """A manifest with rows behind several findings: slopes hold, the ranking holds on 1 of 2 scenes ..."""
    rows = [claim_row("asymptotic slope of kp0(0.4) over l in [100, 400]", "4.1", 3.0, 3.02, 0.15, "absolute"),
            claim_row("asymptotic slope of kp1(0.4) over l in [100, 400]", "4.1", 5.0, 5.4, 0.15, "absolute"),
            claim_row("eq36.curve.N500", "eq 36", 0.1, 0.2, 0.25, "relative", spread=0.01),
            claim_row("eq36.curve.N4000", "eq 36", 0.0386, 0.0390, 0.25, "relative", spread=0.001),
            ordering_claim_row("figure5.ranking.rmse.arch", "5.2", ["holds", "holds"]),
            ordering_claim_row("figure5.ranking.rmse.studio", "5.2", ["reversed", "reversed"]),
            ordering_claim_row("figure5.ranking.rmse", "5.2", ["holds", "holds", "holds", "reversed"]),
            ordering_claim_row("figure5.ranking.rmse_clamped.studio", "5.2", ["reversed"]),
            ordering_claim_row("figure5.ranking_paper_setting.rmse.arch", "5.2", ["holds"]),
            ordering_claim_row("figure5.ranking_paper_setting.rmse.studio", "5.2", ["holds"]),
            ordering_claim_row("figure6.fixed_n.gp_better_than_ipi.arch", "5.3", ["tie", "tie"]),
            ordering_claim_row("figure6.fixed_n.gp_better_than_ipi.L10", "5.3", ["holds", "holds", "reversed"]),
            ordering_claim_row("figure6.fixed_n.gp_better_than_ipi.L50", "5.3", ["holds", "holds"]),
            ordering_claim_row("samples.gp_fewer_than_ipi.L50.Er0.7%", "5.3", [])]
    return claims_frame(rows)


def _rows(claims, matrix=None, remarks=None):
    table = findings_table(claims, CONCLUSIONS, matrix, remarks)
    return {(r.conclusion, r.measure): r for r in table.itertuples()}, table


def test_findings_rows_from_hand_made_claims():
    rows, table = _rows(_manifest(), remarks={"eq36": "A remark."})
    slopes = rows["spectral_slopes", "the paper's measure"]
    assert slopes.verdict == "fails" and slopes.n_claims == 2
    assert "1 reproduced, 1 differs (2 claims)" in slopes.reason and "kp1(0.4)" in slopes.reason
    assert "ours 5.4, paper 5 ± 0.15" in slopes.reason and "kp0(0.4) over" not in slopes.reason
    curve = next(r for (c, m), r in rows.items() if c == "eq36" and "curve" in m)
    assert curve.verdict == "fails" and curve.reason.endswith(". A remark.")  # the remark: first eq36 row only
    coefficients = next(r for (c, m), r in rows.items() if c == "eq36" and "coefficients" in m)
    assert coefficients.verdict == NOT_EVALUATED and "A remark" not in coefficients.reason
    ours, theirs = (next(r for (c, m), r in rows.items() if c == "ranking" and key in m)
                    for key in ("our learned", "paper's Table 3"))
    assert ours.verdict == "holds on 1 of 2 scenes" and ours.scenes == "1 of 2 hold"
    assert ours.n_claims == 2  # per scene, the paper's literal RMSE only: not the aggregate nor the variant metrics
    assert "holds on arch" in ours.reason and "fails on 1: figure5.ranking.rmse.studio (holds 0, reversed 2" \
        in ours.reason
    assert theirs.verdict == "holds" and theirs.scenes == "2 of 2 hold"
    fixed = [r for (c, m), r in rows.items() if c == "gp_better" and "fixed-n" in m][0]
    assert fixed.verdict == "undecided" and fixed.claims == "figure6.fixed_n.gp_better_than_ipi.arch"  # not the L rows
    fewer = [r for (c, m), r in rows.items() if c == "fewer_samples"]
    assert [r.verdict for r in fewer] == [NOT_EVALUATED, "holds"]  # the paper's measure has no case: our variant
    assert fewer[1].claims == "figure6.fixed_n.gp_better_than_ipi.L50" and fewer[1].scenes == "2 scenes"
    assert "no case" in fewer[0].reason or "not evaluated" in fewer[0].reason
    assert (table["conditions"] == "").all()


def test_an_interval_is_shown_when_the_manifest_has_one():
    claims = _manifest().assign(low=np.nan, high=np.nan)
    claims.loc[claims["claim"] == "eq36.curve.N500", ["low", "high"]] = [0.18, 0.22]
    rows, _ = _rows(claims)
    curve = next(r for (c, m), r in rows.items() if c == "eq36" and "curve" in m)
    assert "eq36.curve.N500: ours 0.2 [0.18, 0.22], paper 0.1 ± 25 %" in curve.reason


def test_findings_under_named_data_conditions():
    claims = _manifest()
    matrix = pd.DataFrame({"paper": claims.set_index("claim")["verdict"]})
    matrix["bright"] = matrix["paper"]
    matrix.loc["figure5.ranking.rmse.studio", "bright"] = "reproduced"
    matrix.loc["asymptotic slope of kp1(0.4) over l in [100, 400]", "bright"] = "absent"
    matrix.loc["figure5.ranking.rmse.arch", "paper"] = "undecided"
    rows, table = _rows(claims, matrix)
    ours = next(r for (c, m), r in rows.items() if c == "ranking" and "our learned" in m)
    assert ours.conditions == "fails: paper; holds: bright"
    assert ours.condition_verdicts == {"paper": "fails", "bright": "holds"}
    slopes = rows["spectral_slopes", "the paper's measure"]
    assert slopes.conditions == "fails: paper; holds: bright"  # the absent claim does not decide
    md = findings_markdown(table, True)
    assert "| under data conditions |" in md and "fails: paper; holds: bright" in md
    plain = findings_markdown(findings_table(claims, CONCLUSIONS), False)
    assert "under data conditions" not in plain.split("\n| #")[1] and "make conditions" in plain
    assert plain.count("\n| ") == len(FINDINGS) + 1  # header and one row per finding
    assert findings_figure(table, matrix).axes  # draws, with one column of squares per condition


def test_the_markdown_states_the_rule_counts_and_quotes():
    _, table = _rows(_manifest())
    md = findings_markdown(table, False)
    assert md.startswith("# The paper's conclusions, answered")
    assert "**holds** when every evaluated claim behind it is reproduced" in md
    counts = table["verdict"].map(lambda v: "holds on k of m scenes" if v.startswith("holds on") else v)
    assert f"{len(FINDINGS)} findings on {len(CONCLUSIONS)} conclusions: " in md
    assert f"{(counts == 'holds on k of m scenes').sum()} holds on k of m scenes" in md
    assert "*for kgd, the smoothness parameter remains roughly around s_g ≈ 1.5 ± 0.1" in md
    assert "| (the same) |" in md  # a conclusion's second finding does not repeat the quote
    assert "2 claims matching" not in md and "`eq36.curve.N500`, `eq36.curve.N4000`" in md


def test_claims_md_links_to_the_findings_in_its_first_lines():
    md = with_findings_link("# Claims\n\n3 claims: ...\n")
    assert md.splitlines()[:3] == ["# Claims", "", FINDINGS_LINK] and md.endswith("3 claims: ...\n")
    assert "[findings.md](findings.md)" in FINDINGS_LINK


# ----------------------------------------------------------------------------- eq 36: the curve and its remark
def _ks_table2(values: dict) -> pd.DataFrame:
    """Table 2 ks rows ``{(n, criterion): mean}`` with the columns the claims read."""
    return pd.DataFrame([{"kernel": "ks", "n": n, "criterion": c, "param": "ls", "value_mean": v, "value_se": 0.01,
                          "datasets": 10, "flagged_value": 0, "flagged_noise_ratio": 0}
                         for (n, c), v in values.items()])


def test_the_covariance_of_the_power_law_fit_is_ordinary_least_squares():
    rng = np.random.default_rng(3)
    n = np.array([500, 1000, 2000, 4000] * 2)
    ls = np.exp(-0.5 * np.log(n) + 1.5 + 0.1 * rng.standard_normal(n.size))
    x, y = np.log(n), np.log(ls)
    X = np.column_stack([x, np.ones_like(x)])
    beta, res, *_ = np.linalg.lstsq(X, y, rcond=None)
    expected = res[0] / (x.size - 2) * np.linalg.inv(X.T @ X)
    np.testing.assert_allclose(power_law_covariance(n, ls), expected, rtol=1e-10)
    np.testing.assert_allclose(power_law_standard_errors(n, ls), np.sqrt(np.diag(expected)), rtol=1e-10)
    assert np.isnan(power_law_covariance([500, 1000], [0.2, 0.1])).all()


def test_eq36_curve_claims_judge_the_fitted_curve_with_its_delta_method_spread():
    ns = (500, 1000, 2000, 4000)
    rng = np.random.default_rng(0)
    means = {(n, c): math.exp(-0.46 * math.log(n) + 0.56 + 0.05 * rng.standard_normal()) * (1.0 if c == "mle" else 1.1)
             for n in ns for c in ("mle", "rmse")}
    t2 = _ks_table2(means)
    fit = fit_power_law(t2["n"], t2["value_mean"])
    rows = {r["claim"]: r for r in eq36_curve_claims(t2, fit, (-0.46, 0.56))}
    assert list(rows) == [f"eq36.curve.N{n}" for n in ns]
    cov = power_law_covariance(t2["n"], t2["value_mean"])
    for n in ns:
        r, x = rows[f"eq36.curve.N{n}"], math.log(n)
        assert r["paper"] == pytest.approx(math.exp(-0.46 * x + 0.56))
        assert r["reproduced"] == pytest.approx(math.exp(fit[0] * x + fit[1]))
        assert r["spread"] == pytest.approx(r["reproduced"] * math.sqrt(x * x * cov[0, 0] + 2 * x * cov[0, 1] + cov[1, 1]))
        assert r["comparison"] == "relative" and r["tolerance"] == 0.25 and r["n_cases"] == 8
        assert r["verdict"] == "reproduced"  # 5 % above the paper's curve, well within 25 %
    far = {r["claim"]: r for r in eq36_curve_claims(t2, (fit[0], fit[1] + 0.7), (-0.46, 0.56))}
    assert all(r["verdict"] == "differs" for r in far.values())  # exp(0.7) = 2 x the curve


def test_eq36_remark_says_the_published_curve_does_not_fit_the_papers_table2():
    paper_t2, published = paper_values.table2(), paper_values.eq36()
    ns = (500, 1000, 2000, 4000)
    text = eq36_remark(paper_t2, published, (-0.561, 1.73), ns)
    a, b = fit_power_law(paper_t2.loc[paper_t2["kernel"] == "ks", "n"], paper_t2.loc[paper_t2["kernel"] == "ks", "value"])
    x = np.log(ns)
    off = 100 * (np.exp(a * x + b) / np.exp(published[0] * x + published[1]) - 1)
    assert text.startswith("The published curve does not fit the paper's own Table 2")
    assert f"exp({a:.3f} ln N + {b:.3f})" in text and f"{off.min():+.0f} to {off.max():+.0f} %" in text
    assert text.endswith("our fit lies +0 to +0 % from that fit")  # ours: that fit, to its printed digits
    consistent = paper_t2.assign(value=np.exp(published[0] * np.log(paper_t2["n"]) + published[1]))
    assert eq36_remark(consistent, published, published, ns).startswith("The published curve fits")


# ----------------------------------------------------------------------------- MLE against RMSE
def _table2_pairs(kernel, param, cells):
    """Table 2 rows of ``kernel``: ``{n: (mle mean, rmse mean)}``, standard errors 0.03 and 0.04, 10 and 8
    datasets used, the near-optimal intervals their means -/+ 0.01 (MLE) and 0.02 (RMSE)."""
    return pd.DataFrame([{"kernel": kernel, "n": n, "criterion": c, "param": param, "value_mean": v, "value_se": se,
                          "datasets": 10, "value_used": used, "value_near_lo": v - near, "value_near_hi": v + near}
                         for n, pair in cells.items()
                         for c, v, se, used, near in zip(("mle", "rmse"), pair, (0.03, 0.04), (10, 8),
                                                         (0.01, 0.02))])


def test_mle_rmse_claims_agree_for_kgd_and_differ_for_ks():
    t2 = pd.concat([_table2_pairs("kgd", "sg", {500: (1.4, 1.5), 1000: (1.4, 1.9), 2000: (1.4, np.nan)}),
                    _table2_pairs("ks", "ls", {500: (0.26, 0.06), 1000: (0.20, 0.19)}),
                    _table2_pairs("kp0", "ls", {500: (1.4, 1.0)})], ignore_index=True)
    rows = {r["claim"]: r for r in mle_rmse_claims(t2, paper_values.mle_rmse())}
    assert set(rows) == {"mle_rmse_agree.kgd.N500.sg", "mle_rmse_agree.kgd.N1000.sg", "mle_rmse_agree.kgd.N2000.sg",
                         "mle_rmse_differ.ks.N500.ls", "mle_rmse_differ.ks.N1000.ls"}  # kp0: the paper says nothing
    close, far, missing = (rows[f"mle_rmse_agree.kgd.N{n}.sg"] for n in (500, 1000, 2000))
    assert close["reproduced"] == pytest.approx(0.1) and close["tolerance"] == pytest.approx(0.35)
    assert close["spread"] == pytest.approx(0.05) and close["n_cases"] == 8 and close["verdict"] == "reproduced"
    # around [1.48 - 1.41, 1.52 - 1.39]: the RMSE cell's interval less the MLE cell's
    assert (close["low"], close["high"]) == pytest.approx((0.07 - 1.645 * 0.05, 0.13 + 1.645 * 0.05))
    assert far["verdict"] == "differs" and missing["verdict"] == "not evaluated"
    apart, alike = rows["mle_rmse_differ.ks.N500.ls"], rows["mle_rmse_differ.ks.N1000.ls"]
    # RMSE - MLE = -0.20, its interval -0.23 - 1.645 x 0.05 .. -0.17 + 1.645 x 0.05: |.| wholly above 0.065
    assert apart["comparison"] == "greater" and apart["reproduced"] == pytest.approx(0.2)
    assert apart["tolerance"] == pytest.approx(0.065) and apart["verdict"] == "reproduced"
    assert apart["low"] == pytest.approx(0.17 - 1.645 * 0.05)
    # -0.01 with an interval holding 0: its absolute value may or may not exceed the floored 25 % (0.05)
    assert alike["tolerance"] == pytest.approx(0.05) and alike["verdict"] == "undecided"
    assert "the paper: they differ substantially" in apart["note"]


# ----------------------------------------------------------------------------- the paper's Table 3 as a setting
def test_the_paper_setting_takes_table3_and_eq36_for_ks():
    s = paper_setting(paper_values.table3(), paper_values.eq36(), [500, 4000])
    assert set(s) == {"ks", "kp0", "kp1", "kgd"}
    assert s["kgd"] == {"param": "sg", "noise_ratio": 0.1, "value_by_n": {"500": 1.5, "4000": 1.5}}
    assert s["kp0"]["value_by_n"] == {"500": 0.4, "4000": 0.4} and s["kp1"]["noise_ratio"] == 0.3
    assert s["ks"]["param"] == "ls" and s["ks"]["noise_ratio"] == 0.5
    assert s["ks"]["value_by_n"]["4000"] == pytest.approx(math.exp(-0.46 * math.log(4000) + 0.56))  # 0.0386


def test_the_ranking_claims_with_the_paper_setting_carry_their_own_names():
    from gpreport.figure5_ranking import ranking_claims

    rows = pd.DataFrame([{"kernel": k, "n": 200, "scene": "arch", "r": r, "rmse": e + 0.01 * r, "rmse_sa": e}
                         for k, e in {"kp0": 1.0, "kgd": 1.1, "kp1": 2.0, "ks": 3.0}.items() for r in range(4)])
    claims = ranking_claims(rows, paper_values.figure5(), "arch", 200, name=PAPER_SETTING_RANKING, setting="theirs")
    assert [c["claim"] for c in claims] == ["figure5.ranking_paper_setting.rmse.arch", "figure5.ranking_paper_setting.rmse"]
    assert all("theirs" in c["note"] and c["verdict"] == "reproduced" for c in claims)


# ----------------------------------------------------------------------------- fixed n
LADDER = np.array([9, 16, 36, 100])  # IPI's domain n >= (L+1)^2: L <= 2, 3, 5, 9


def _study(ratio, S=2, R=6, lmax=5, band_limit=None):
    """Arrays of a study with a fixed-n ladder: Er_GP per rotation, Er_IPI = ratio(n, s, L) x Er_GP."""
    rng = np.random.default_rng(1)
    gp = 0.01 * (1 + 0.3 * rng.uniform(size=(len(LADDER), S, R, lmax)))
    L = np.arange(1, lmax + 1)
    ipi = gp * np.broadcast_to(ratio(LADDER[:, None, None, None], np.arange(S)[None, :, None, None], L), gp.shape)
    res = {"L": L, "ladder_n": LADDER, "er_ladder_rotations": np.stack([gp, ipi], axis=1),
           "status": np.zeros((3, S, lmax, 1), int)}
    if band_limit is not None:
        res["band_limit"] = np.asarray(band_limit)
    return res


def _fixed(res, scenes=("a", "b"), degrees=(2, 5)):
    return fixed_n_claims(res, list(scenes), degrees).set_index("claim")


def test_fixed_n_gp_better_per_scene_and_per_degree():
    # scene a: IPI 50 % worse everywhere; scene b: IPI better at n = 100 for L = 5 only
    res = _study(lambda n, s, L: np.where((s == 1) & (n == 100) & (L == 5), 0.5, 1.5))
    c = _fixed(res)
    a, b = c.loc["figure6.fixed_n.gp_better_than_ipi.a"], c.loc["figure6.fixed_n.gp_better_than_ipi.b"]
    assert a["verdict"] == "reproduced" and a["n_cases"] == 5  # a case per L = 1..5, each in IPI's domain at some n
    # 4 of 5 cases hold: 0.8 -/+ 1.645 x its binomial spread straddles the paper's 1 (every case)
    assert b["verdict"] == "undecided" and b["reproduced"] == pytest.approx(4 / 5) and "reversed at L = 5" in b["note"]
    L2, L5 = c.loc["figure6.fixed_n.gp_better_than_ipi.L2"], c.loc["figure6.fixed_n.gp_better_than_ipi.L5"]
    assert L2["verdict"] == "reproduced" and L2["n_cases"] == 2  # a case per scene: the scenes are counted
    assert "(3 n: 9, 16, 36, 100)" not in L2["note"] and "(4 n: 9, 16, 36, 100)" in L2["note"]
    assert L5["verdict"] == "undecided" and "b reversed (holds 1, reversed 1, tie 0)" in L5["note"]  # n = 36, 100


def test_fixed_n_cells_outside_ipis_domain_or_above_the_band_limit_do_not_count():
    # IPI far better wherever n < (L+1)^2 (aliasing would make it far worse: the cells must not count either way)
    res = _study(lambda n, s, L: np.where(n < (L + 1) ** 2, 0.01, 1.5), band_limit=[5, 2])
    c = _fixed(res)
    assert c.loc["figure6.fixed_n.gp_better_than_ipi.a", "verdict"] == "reproduced"
    assert c.loc["figure6.fixed_n.gp_better_than_ipi.b", "n_cases"] == 2  # L = 1, 2 only: band limit 2
    assert c.loc["figure6.fixed_n.gp_better_than_ipi.L5", "n_cases"] == 1  # scene b has no L = 5


def test_fixed_n_trends_of_E_with_L_and_with_n():
    # E = 100 (ratio - 1): on scene a it grows with L and falls with n (as the paper says), on b the reverse
    res = _study(lambda n, s, L: 1 + np.where(s == 0, 0.1 * L * 100 / n, 0.2 * n / (100 * L)))
    c = _fixed(res)
    with_L = c.loc["figure6.fixed_n.E_increases_with_L"]  # n = 9 has 2 L in IPI's domain: too few
    assert with_L["n_cases"] == 2 and with_L["reproduced"] == 0.5 and with_L["verdict"] == "undecided"
    assert "a holds (n: holds 3, reversed 0, tie 0)" in with_L["note"] and "b reversed" in with_L["note"]
    with_n = c.loc["figure6.fixed_n.E_decreases_with_n.L2"]
    assert with_n["n_cases"] == 2 and "a holds (4 n), b reversed (4 n)" in with_n["note"]
    assert c.loc["figure6.fixed_n.E_decreases_with_n.L5", "n_cases"] == 0  # 2 ladder n (36, 100): too few
    as_paper = _fixed(_study(lambda n, s, L: 1 + 0.1 * L * 100 / n))
    assert as_paper.loc["figure6.fixed_n.E_increases_with_L", "verdict"] == "reproduced"
    assert as_paper.loc["figure6.fixed_n.E_decreases_with_n.L2", "verdict"] == "reproduced"


def test_a_study_without_the_ladder_gives_rows_not_evaluated():
    res = {"L": np.arange(1, 6), "status": np.zeros((3, 2, 5, 1), int)}
    c = _fixed(res, degrees=(2, 5, 8))
    assert len(c) == 2 + 2 + 1 + 2 and (c["verdict"] == "not evaluated").all()  # degree 8 > lmax: left out
    assert c["note"].str.contains("no fixed-n ladder").all()
