"""One table of every job: the ``benchmark:`` files of a run (``results/benchmarks/<rule>/<wildcards>.tsv``).

Snakemake writes one tab-separated file per job (columns ``s`` = wall seconds,
``max_rss`` in MB, and more); the rule is the file's directory, the
wildcards its name (``ks_N500`` for ``{kernel}_N{n}``; the rule's name for a
rule without wildcards). :func:`job_table` reads every file under a
directory, :func:`run_totals` sums a run, :func:`job_markdown` writes both.
"""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd

__all__ = ["job_markdown", "job_table", "run_totals"]


def job_table(root) -> pd.DataFrame:
    """``rule, wildcards, wall_s, max_rss_mb`` per job (one row per line of each file), sorted by rule and wildcards.

    ``max_rss`` that Snakemake could not sample (a job shorter than its first
    sample writes ``NA`` or ``-``) is NaN. A file without an ``s`` column fails
    naming the file.
    """
    rows = []
    for path in sorted(Path(root).glob("*/*.tsv")):
        df = pd.read_csv(path, sep="\t")
        if "s" not in df.columns:
            raise ValueError(f"{path}: not a Snakemake benchmark file (no 's' column)")
        for _, r in df.iterrows():
            rows.append({"rule": path.parent.name, "wildcards": path.stem, "wall_s": float(r["s"]),
                         "max_rss_mb": pd.to_numeric(r.get("max_rss"), errors="coerce")})
    return pd.DataFrame(rows, columns=["rule", "wildcards", "wall_s", "max_rss_mb"])


def run_totals(table: pd.DataFrame) -> dict:
    """The run's sum of wall seconds, peak RSS (MB, the largest job's) and number of jobs."""
    peak = table["max_rss_mb"].max() if len(table) else math.nan
    return {"jobs": len(table), "wall_s": float(table["wall_s"].sum()),
            "peak_rss_mb": None if pd.isna(peak) else float(peak)}


def job_markdown(table: pd.DataFrame, totals: dict, own_rule: str) -> str:
    """reports/job_benchmarks.md: the totals, then the table; notes that ``own_rule``'s row is absent."""
    peak = "n/a" if totals["peak_rss_mb"] is None else f"{totals['peak_rss_mb']:.0f} MB"
    lines = ["# Every job of the run", "",
             f"{totals['jobs']} jobs, {totals['wall_s']:.1f} s of job wall time in total (the sum over jobs, "
             f"not the run's elapsed time: jobs run in parallel), peak RSS {peak} (the largest job's).", "",
             "From every benchmark file present in results/benchmarks when this table was written (jobs of "
             "other targets run earlier in the same directory, e.g. `make timing`, included); the wildcards are "
             f"the file's name. This table's own job ({own_rule}) is absent: its benchmark file is written after it.",
             "", table.to_markdown(index=False, floatfmt=".2f") if len(table) else "(no benchmark files)", ""]
    return "\n".join(lines)
