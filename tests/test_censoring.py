"""The censoring rule of the learning tables (gpreport.censoring) on hand-computed censored data."""
import math

import numpy as np
import pytest

from gpreport.censoring import STATUSES, censored_summary, check_status

I, LO, HI, U = STATUSES


def test_censored_values_enter_at_the_bound_and_unidentified_ones_are_left_out():
    # noise ratios of a box [0.001, 10]: 0.001 twice at the lower bound, 0.1, 0.2, 0.4; 7.0 unidentified
    s = censored_summary([0.001, 0.1, 7.0, 0.2, 0.001, 0.4], [LO, I, U, I, LO, I])
    assert s.used == 5 and (s.censored_lower, s.censored_upper, s.unidentified) == (2, 0, 1)
    assert s.mean == pytest.approx(0.702 / 5)  # (0.001 + 0.001 + 0.1 + 0.2 + 0.4) / 5
    assert s.median == pytest.approx(0.1) and s.median_bound == ""  # 2 of 5 censored: the middle one is not
    assert s.std == pytest.approx(np.std([0.001, 0.001, 0.1, 0.2, 0.4], ddof=1))
    assert s.se == pytest.approx(s.std / math.sqrt(5))
    # dropping the censored values instead would move both the mean and the median upward
    assert s.mean < np.mean([0.1, 0.2, 0.4]) and s.median < np.median([0.1, 0.2, 0.4])


def test_the_median_is_a_bound_once_half_the_values_are_censored_on_one_side():
    odd = censored_summary([0.001] * 3 + [0.1, 0.2], [LO] * 3 + [I, I])  # 3 of 5: the middle value censored
    assert odd.median == pytest.approx(0.001) and odd.median_bound == "at most"
    even = censored_summary([0.001] * 2 + [0.1, 0.3], [LO] * 2 + [I, I])  # 2 of 4: one middle value censored
    assert even.median == pytest.approx(0.0505) and even.median_bound == "at most"
    below = censored_summary([0.001] * 2 + [0.1, 0.2, 0.3], [LO] * 2 + [I] * 3)  # 2 of 5: not
    assert below.median == pytest.approx(0.1) and below.median_bound == ""
    top = censored_summary([0.5, 4.0, 4.0], [I, HI, HI])  # the upper bound 4.0: at least
    assert top.median == 4.0 and top.median_bound == "at least" and top.mean == pytest.approx(8.5 / 3)
    both = censored_summary([0.05, 0.05, 4.0, 4.0], [LO, LO, HI, HI])  # the middle pair on opposite bounds
    assert both.median == pytest.approx(2.025) and both.median_bound == "undetermined"
    # unidentified values do not count towards the half
    assert censored_summary([0.001, 0.1, 0.2, 9.0, 9.0], [LO, I, I, U, U]).median_bound == ""


def test_nothing_used():
    s = censored_summary([1.0, 2.0], [U, U])
    assert s.used == 0 and s.unidentified == 2 and s.median_bound == ""
    assert all(math.isnan(x) for x in (s.mean, s.std, s.se, s.median))
    one = censored_summary([0.3], [I])
    assert one.mean == 0.3 and one.median == 0.3 and math.isnan(one.std) and math.isnan(one.se)
    assert censored_summary([], []).used == 0


def test_columns_are_prefixed():
    cols = censored_summary([0.1, 0.3], [I, I]).columns("noise_ratio")
    assert cols["noise_ratio_mean"] == pytest.approx(0.2) and cols["noise_ratio_used"] == 2
    assert set(cols) == {f"noise_ratio_{k}" for k in ("mean", "std", "se", "median", "median_bound", "used",
                                                       "censored_lower", "censored_upper", "unidentified")}


def test_bad_input():
    with pytest.raises(ValueError, match="unknown status"):
        censored_summary([0.1], ["at_lower"])
    with pytest.raises(ValueError, match="2 values but 1 statuses"):
        censored_summary([0.1, 0.2], [I])
    with pytest.raises(ValueError, match="must be finite"):
        censored_summary([math.nan], [I])
    assert censored_summary([math.nan, 0.1], [U, I]).mean == pytest.approx(0.1)  # an unidentified NaN is fine


def _record(**kw):
    rec = {"param": "ls", "value": 0.2, "noise_ratio": 0.5, "status": {"ls": I, "noise_ratio": LO},
           "near_optimal": {"ls": [0.1, 0.2], "noise_ratio": [0.5, 0.9]}, "near_optimal_points": 3}
    rec.update(kw)
    return rec


def test_check_status():
    check_status(_record(), "f.json: record 0")
    with pytest.raises(ValueError, match="f: field 'near_optimal' must map"):
        check_status(_record(near_optimal=None), "f")
    with pytest.raises(ValueError, match="lo <= 0.5 <= hi"):
        check_status(_record(near_optimal={"ls": [0.1, 0.2], "noise_ratio": [0.6, 0.9]}), "f")
    with pytest.raises(ValueError, match="unknown status"):
        check_status(_record(status={"ls": I, "noise_ratio": "flat"}), "f")
    with pytest.raises(ValueError, match="must map 'ls' and 'noise_ratio'"):
        check_status(_record(status={"sg": I, "noise_ratio": I}), "f")
