"""How many evaluations each adaptive search took against the exhaustive grid it stands in for.

Two searches stop once they have their answer:

* the learning's lattice searches (:mod:`gpstudy.search`), one learn job per (kernel, N):
  ``unique_points`` hyperparameter points evaluated (each one factorisation shared by every
  dataset) against the finest lattice, ``prod_k ((grid_k - 1) 2^levels + 1)`` points with
  ``levels`` the largest of the criteria's;
* the SH study's search of the sample count (:func:`gpstudy.sh_study.adaptive_search`): the
  GP-and-IPI and the least-squares evaluations against the ``lattice_points`` of the geometric
  lattice of n, which an exhaustive scan (:func:`gpstudy.sh_study.first_crossing`) would evaluate.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

__all__ = ["learning_rows", "sh_rows", "search_table", "search_markdown"]

COLUMNS = ["search", "kernel", "n", "evaluations", "exhaustive", "fraction", "note"]


def exhaustive_lattice(grid, levels: int) -> int:
    """Points of the finest nested lattice: ``prod_k ((grid_k - 1) 2^levels + 1)``."""
    return int(np.prod([(int(g) - 1) * 2 ** int(levels) + 1 for g in grid]))


def learning_rows(metas) -> list[dict]:
    """One row per learn job's ``meta`` (its JSON's ``meta``)."""
    rows = []
    for m in metas:
        top = max(int(v) for v in m["levels"].values())
        rows.append({"search": "learning lattice", "kernel": m["kernel"], "n": int(m["n"]),
                     "evaluations": int(m["unique_points"]), "exhaustive": exhaustive_lattice(m["grid"], top),
                     "note": f"{int(m['factorizations'])} factorisations, {int(m['datasets'])} datasets x "
                             f"{len(m['criteria'])} criteria"})
    return rows


def sh_rows(summary: dict, kernel: str) -> list[dict]:
    """The SH study's two searches from its ``study.json`` summary (:func:`gpreport.sh_tables.study_summary`)."""
    scenes = len(summary["scenes"])
    return [{"search": f"SH sample count ({what})", "kernel": kernel, "n": np.nan,
             "evaluations": int(summary[key]), "exhaustive": int(summary["lattice_points"]),
             "note": f"{scenes} scenes, every L and target share each evaluation"}
            for what, key in (("GP and IPI", "evaluations_gp_ipi"), ("least squares", "evaluations_lsq"))]


def search_table(rows) -> pd.DataFrame:
    """The table: ``fraction`` = evaluations / exhaustive."""
    df = pd.DataFrame(rows, columns=[c for c in COLUMNS if c != "fraction"])
    df["fraction"] = df["evaluations"] / df["exhaustive"]
    return df[COLUMNS]


def search_markdown(table: pd.DataFrame) -> str:
    """The table in Markdown, with what the columns mean."""
    head = ["# Evaluations of the adaptive searches against an exhaustive grid", "",
            "`evaluations`: points the search evaluated; `exhaustive`: points of the grid it searches on "
            "(the learning: the finest nested lattice of (hyperparameter, noise ratio); the SH study: the "
            "geometric lattice of n); `fraction` = evaluations / exhaustive.", ""]
    out = table.assign(n=table["n"].map(lambda v: "" if pd.isna(v) else f"{int(v)}"))
    return "\n".join(head + [out.to_markdown(index=False, floatfmt=".3g"), ""])
