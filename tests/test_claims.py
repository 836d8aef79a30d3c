"""The claims manifest (gpreport.claims): one row builder, the comparison kinds, reading and rendering."""
import math

import pandas as pd
import pytest

from gpreport.claims import (
    CLAIM_COLUMNS,
    COMPARISONS,
    claim_row,
    claims_frame,
    claims_markdown,
    read_claims,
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
    row = {"claim": "x", "source": "s", "paper": 1.0, "reproduced": 1.1, "tolerance": 0.2,
           "comparison": "absolute", "verdict": "reproduced", "note": ""}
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
    assert "3 claims: 2 reproduced, 1 differs, 0 not evaluated" in md
    assert "| y | Fig 6 | 2 | 3.123 | ± 10 % | differs | see \\|text\\| |" in md  # 4 digits; pipes escaped
    assert "| x | s | 1 | 1.1 | ± 0.2 | reproduced |" in md and "| > paper | reproduced |" in md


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
    with pytest.raises(ValueError, match=r"old.csv.*lacks column\(s\) \['comparison'\]"):
        read_claims([old])
