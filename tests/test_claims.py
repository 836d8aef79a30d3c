"""The claims manifest (gpreport.claims): one row builder, the comparison kinds, reading and rendering."""
import math

import numpy as np
import pandas as pd
import pytest

from gpreport.claims import (
    CLAIM_COLUMNS,
    COMPARISONS,
    TIE_MARGIN,
    claim_row,
    claims_frame,
    claims_markdown,
    near_bound,
    ordering_claim_row,
    paired_order,
    read_claims,
    standard_error,
    tolerance_text,
    verdict,
)


def test_absolute_comparison():
    assert verdict(0.3, 0.39, 0.1, "absolute") == "reproduced"
    assert verdict(0.3, 0.21, 0.1, "absolute") == "reproduced"
    assert verdict(0.3, 0.41, 0.1, "absolute") == "differs"
    assert verdict(1.0, 1.0, 0.0, "absolute") == "reproduced"  # an indicator that must equal 1
    assert verdict(1.0, 0.0, 0.0, "absolute") == "differs"
    assert verdict(3.0, math.inf, 0.15, "absolute") == "differs"  # a value, but infinitely far
    assert verdict(3.0, -math.inf, 0.15, "relative") == "differs"


def test_a_value_exactly_one_tolerance_away_is_within_it_whatever_the_rounding():
    # 0.4 - 0.3 rounds to 0.10000000000000003 and 0.5 - 0.4 to 0.09999999999999998: both are the bound
    assert 0.4 - 0.3 > 0.1 and 0.5 - 0.4 < 0.1
    for paper, ours in ((0.3, 0.4), (0.4, 0.5), (0.4, 0.3), (0.5, 0.4), (0.6, 0.7)):
        assert verdict(paper, ours, 0.1, "absolute") == "reproduced"
    assert verdict(0.4, 0.4 * 1.25, 0.25, "relative") == "reproduced"
    # the slack is rounding only: a millionth beyond the bound still differs
    assert verdict(0.3, 0.400001, 0.1, "absolute") == "differs"
    assert verdict(1000.0, 1250.001, 0.25, "relative") == "differs"


def test_relative_comparison_scales_with_the_paper_value():
    assert verdict(1000.0, 1240.0, 0.25, "relative") == "reproduced"
    assert verdict(1000.0, 760.0, 0.25, "relative") == "reproduced"
    assert verdict(1000.0, 1260.0, 0.25, "relative") == "differs"
    assert verdict(-2.0, -2.9, 0.5, "relative") == "reproduced"  # |paper|, so a negative value works
    assert verdict(-2.0, -3.1, 0.5, "relative") == "differs"
    # the same numbers judged absolutely differ: the kind matters
    assert verdict(1000.0, 1240.0, 0.25, "absolute") == "differs"


def test_greater_comparison_is_one_sided():
    assert verdict(1.0, 1.5, 0.0, "greater") == "reproduced"
    assert verdict(1.0, 1.0, 0.0, "greater") == "differs"  # strictly greater
    assert verdict(1.0, 0.5, 0.0, "greater") == "differs"
    assert verdict(1.0, 100.0, 0.0, "greater") == "reproduced"  # no upper bound, unlike absolute
    assert verdict(1.0, 1.5, 0.6, "greater") == "differs"  # a margin above the paper's bound


@pytest.mark.parametrize("comparison", COMPARISONS)
@pytest.mark.parametrize("missing", [math.nan, None, float("nan")])
def test_no_value_of_ours_is_not_evaluated(comparison, missing):
    assert verdict(1.0, missing, 0.1, comparison) == "not evaluated"
    row = claim_row("c", "s", 1.0, missing, 0.1, comparison)
    assert row["verdict"] == "not evaluated" and math.isnan(row["reproduced"])


@pytest.mark.parametrize("args, match", [
    ((1.0, 1.0, 0.1, "relative "), "comparison must be one of"),
    ((1.0, 1.0, 0.1, "0.1 relative"), "comparison must be one of"),
    ((1.0, 1.0, -0.1, "absolute"), "tolerance must be a finite number >= 0"),
    ((1.0, 1.0, math.nan, "absolute"), "tolerance must be a finite number >= 0"),
    ((math.nan, 1.0, 0.1, "absolute"), "paper must be a finite number"),
    ((math.inf, 1.0, 0.1, "absolute"), "paper must be a finite number"),
])
def test_bad_arguments_are_named(args, match):
    with pytest.raises(ValueError, match=match):
        verdict(*args)


def test_claim_row_keeps_full_precision_and_every_column():
    row = claim_row("x", "Table 2", 2.0, 2.123456789, 0.2, "absolute", "a note")
    assert list(row) == CLAIM_COLUMNS + ["note"]
    assert row["reproduced"] == 2.123456789 and row["tolerance"] == 0.2 and row["verdict"] == "reproduced"
    assert list(claims_frame([]).columns) == CLAIM_COLUMNS + ["note"]


def _fragment(path, **kw):
    row = {"claim": "x", "source": "s", "paper": 1.0, "reproduced": 1.1, "spread": 0.05, "n_cases": 40,
           "tolerance": 0.2, "comparison": "absolute", "verdict": "reproduced", "note": ""}
    row.update(kw)
    pd.DataFrame([row]).to_csv(path, index=False)
    return path


def test_read_and_render(tmp_path):
    a = _fragment(tmp_path / "a.csv")
    b = tmp_path / "b.csv"
    claims_frame([claim_row("y", "Fig 6", 2.0, 3.123456, 0.1, "relative", "see |text|"),
                  claim_row("z", "Sec 5.3", 1.0, 9.0, 0.0, "greater")]).to_csv(b, index=False)
    claims = read_claims([a, b])
    assert list(claims["claim"]) == ["x", "y", "z"]
    md = claims_markdown(claims)
    assert "3 claims: 2 reproduced, 1 differs, 0 tie, 0 not evaluated" in md
    assert "| y | Fig 6 | 2 | 3.123 |  |  | ± 10 % | differs | see \\|text\\| |" in md  # 4 digits; pipes escaped
    assert "| x | s | 1 | 1.1 | 0.05 | 40 | ± 0.2 | reproduced |" in md and "| > paper | reproduced |" in md


def test_tolerance_text():
    assert tolerance_text(0.15, "absolute") == "± 0.15"
    assert tolerance_text(0.25, "relative") == "± 25 %"
    assert tolerance_text(0.0, "greater") == "> paper"
    assert tolerance_text(0.5, "greater") == "> paper + 0.5"
    with pytest.raises(ValueError, match="comparison must be one of"):
        tolerance_text(0.1, "close")


@pytest.mark.parametrize("change, match", [
    ({"verdict": "great"}, "bad.csv: unknown verdict"),
    ({"comparison": "roughly"}, "bad.csv: unknown comparison"),
    ({"tolerance": "0.5 relative"}, "bad.csv: tolerance must be a number >= 0"),
    ({"tolerance": -1.0}, "bad.csv: tolerance must be a number >= 0"),
    ({"tolerance": None}, "bad.csv: tolerance must be a number >= 0"),
    ({"spread": -0.1}, "bad.csv: spread must be a number >= 0 or empty"),
    ({"spread": "wide"}, "bad.csv: spread must be a number >= 0 or empty"),
])
def test_bad_fragments_named(tmp_path, change, match):
    with pytest.raises(ValueError, match=match):
        read_claims([_fragment(tmp_path / "bad.csv", **change)])


def test_fragment_without_a_column_is_named(tmp_path):
    p = tmp_path / "short.csv"
    pd.DataFrame([{"claim": "x", "paper": 1}]).to_csv(p, index=False)
    with pytest.raises(ValueError, match="short.csv.*lacks column"):
        read_claims([p])
    old = tmp_path / "old.csv"  # the former layout: no comparison column
    pd.DataFrame([{"claim": "x", "source": "s", "paper": 1, "reproduced": 1, "tolerance": "0 absolute",
                   "verdict": "reproduced"}]).to_csv(old, index=False)
    with pytest.raises(ValueError, match=r"old.csv.*lacks column\(s\) \['spread', 'n_cases', 'comparison'\]"):
        read_claims([old])


def test_claim_row_carries_spread_and_cases():
    row = claim_row("x", "Table 2", 2.0, 2.1, 0.2, "absolute", spread=0.03, n_cases=40)
    assert row["spread"] == 0.03 and row["n_cases"] == 40
    assert math.isnan(claim_row("x", "s", 2.0, 2.1, 0.2, "absolute")["spread"])
    with pytest.raises(ValueError, match="spread must be >= 0"):
        claim_row("x", "s", 2.0, 2.1, 0.2, "absolute", spread=-1.0)


def test_standard_error():
    assert standard_error([1.0, 2.0, 3.0, 4.0]) == pytest.approx(np.std([1, 2, 3, 4], ddof=1) / 2)
    assert standard_error([1.0, np.nan, 3.0]) == pytest.approx(1.0)  # NaN cases are not cases
    assert math.isnan(standard_error([5.0]))


RNG = np.random.default_rng(7)


def test_paired_order_holds_reversed_and_tie():
    a = 1.0 + 0.01 * RNG.standard_normal(30)
    assert paired_order(a, a + 0.2).outcome == "holds"
    assert paired_order(a + 0.2, a).outcome == "reversed"
    # b - a is noise around zero: not significant
    assert paired_order(a, a + 0.05 * RNG.standard_normal(30)).outcome == "tie"
    c = paired_order(a, a + 0.2)
    assert c.mean_difference == pytest.approx(0.2) and c.n == 30 and c.standard_error < 1e-12


def test_paired_order_consistent_but_negligible_difference_is_a_tie():
    # the unhit-sun case: every rotation's errors agree to 4 digits, b always slightly larger
    a = 121.6 + RNG.standard_normal(5)
    b = a + 1e-3 * (1.0 + 0.1 * RNG.random(5))
    assert paired_order(a, b).outcome == "tie"  # significant, but far below the margin
    assert paired_order(a, b, margin=0.0).outcome == "holds"  # without the margin it would be an ordering
    # just above the margin is decided
    assert paired_order([1.0, 1.0], [1.0 + 1.5 * TIE_MARGIN, 1.0 + 1.6 * TIE_MARGIN]).outcome == "holds"


def test_paired_order_small_samples():
    # a single pair: no t test, the margin decides
    assert paired_order([1.0], [1.5]).outcome == "holds"
    assert paired_order([1.0], [1.0 + 0.5 * TIE_MARGIN]).outcome == "tie"
    # two pairs of opposite sign: not significant
    assert paired_order([1.0, 1.0], [1.5, 0.6]).outcome == "tie"
    assert paired_order([2.0, 2.0], [2.0, 2.0]).outcome == "tie"


@pytest.mark.parametrize("a, b, match", [
    ([1.0, 2.0], [1.0], "paired"), ([], [], "non-empty"), ([1.0, np.nan], [1.0, 2.0], "finite"),
])
def test_paired_order_bad_input(a, b, match):
    with pytest.raises(ValueError, match=match):
        paired_order(a, b)


def test_ordering_claim_row_verdicts():
    held = ordering_claim_row("c", "s", ["holds", "holds", "tie"])
    assert held["verdict"] == "reproduced" and held["reproduced"] == 1.0 and held["n_cases"] == 3
    assert held["note"].startswith("holds 2, reversed 0, tie 1")
    mixed = ordering_claim_row("c", "s", ["holds", "reversed", "tie", "tie"], note="per scene")
    assert mixed["verdict"] == "differs" and mixed["reproduced"] == 0.5 and mixed["spread"] == pytest.approx(0.5 / 2 ** 0.5)
    assert mixed["note"].endswith("; per scene")
    ties = ordering_claim_row("c", "s", ["tie"] * 4)
    assert ties["verdict"] == "tie" and math.isnan(ties["reproduced"])
    assert ordering_claim_row("c", "s", [])["verdict"] == "not evaluated"
    with pytest.raises(ValueError, match="unknown outcome"):
        ordering_claim_row("c", "s", ["holds", "maybe"])


def test_verdicts_within_one_standard_error_of_their_bound_are_marked_and_counted():
    rows = [
        claim_row("close_in", "s", 0.4, 0.48, 0.1, "absolute", spread=0.05),    # |0.08 - 0.1| < 0.05
        claim_row("close_out", "s", 0.4, 0.53, 0.1, "absolute", spread=0.05),   # |0.13 - 0.1| < 0.05
        claim_row("settled", "s", 0.4, 0.41, 0.1, "absolute", spread=0.05),     # |0.01 - 0.1| > 0.05
        claim_row("rel", "s", 2.0, 2.45, 0.25, "relative", spread=0.1),         # bound 0.5: |0.45 - 0.5| < 0.1
        claim_row("no_spread", "s", 0.4, 0.5, 0.1, "absolute"),                 # NaN spread: not marked
        claim_row("greater", "s", 1.0, 1.01, 0.0, "greater", spread=1.0),       # one-sided: not marked
        ordering_claim_row("all_ties", "s", ["tie", "tie"]),                    # a tie is no decided verdict
    ]
    claims = claims_frame(rows)
    assert near_bound(claims).tolist() == [True, True, False, True, False, False, False]
    md = claims_markdown(claims)
    assert "3 of the decided verdicts (2 reproduced, 1 differs) lie within one standard error" in md
    assert md.count("(within 1 SE of the bound)") == 3
    assert "| settled | s | 0.4 | 0.41 | 0.05 |  | ± 0.1 | reproduced |  |" in md
    assert "| close_out | s | 0.4 | 0.53 | 0.05 |  | ± 0.1 | differs (within 1 SE of the bound) |  |" in md
    assert near_bound(claims_frame([])).tolist() == []


def test_tie_counts_in_the_summary_line(tmp_path):
    p = tmp_path / "t.csv"
    claims_frame([ordering_claim_row("c", "s", ["tie"]), claim_row("d", "s", 1.0, 1.0, 0.1, "absolute")]).to_csv(
        p, index=False)
    md = claims_markdown(read_claims([p]))
    assert "2 claims: 1 reproduced, 0 differs, 1 tie, 0 not evaluated" in md
