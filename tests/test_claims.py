"""The claims manifest (gpreport.claims)."""
import math

import pandas as pd
import pytest

from gpreport.claims import claims_markdown, read_claims, verdict


def test_verdict_relative_and_absolute():
    assert verdict(1.5, 1.56, 0.05) == "reproduced"
    assert verdict(1.5, 1.70, 0.05) == "differs"
    assert verdict(0.3, 0.35, 0.1, relative=False) == "reproduced"
    assert verdict(1.0, math.nan, 0.1) == "not evaluated"


def test_read_and_render(tmp_path):
    a = tmp_path / "a.csv"
    pd.DataFrame([{"claim": "x", "source": "Table 2", "paper": 1, "reproduced": 1.1, "tolerance": 0.2,
                   "verdict": "reproduced"}]).to_csv(a, index=False)
    b = tmp_path / "b.csv"
    pd.DataFrame([{"claim": "y", "source": "Fig 6", "paper": 2, "reproduced": 3, "tolerance": 0.1,
                   "verdict": "differs", "note": "see text"}]).to_csv(b, index=False)
    claims = read_claims([a, b])
    assert list(claims["claim"]) == ["x", "y"]
    md = claims_markdown(claims)
    assert "2 claims: 1 reproduced, 1 differs, 0 not evaluated" in md and "see text" in md


def test_bad_fragments_named(tmp_path):
    p = tmp_path / "bad.csv"
    pd.DataFrame([{"claim": "x", "paper": 1}]).to_csv(p, index=False)
    with pytest.raises(ValueError, match="bad.csv.*lacks column"):
        read_claims([p])
    q = tmp_path / "bad2.csv"
    pd.DataFrame([{"claim": "x", "source": "s", "paper": 1, "reproduced": 1, "tolerance": 0,
                   "verdict": "great"}]).to_csv(q, index=False)
    with pytest.raises(ValueError, match="bad2.csv.*unknown verdict"):
        read_claims([q])
