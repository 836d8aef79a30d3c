"""One table of every job: the ``benchmark:`` files of a run (``results/benchmarks/<rule>/<wildcards>.tsv``).

Snakemake writes one tab-separated file per job (columns ``s`` = wall seconds,
``max_rss`` in MB, and more); the rule is the file's directory, the
wildcards its name (``ks_N500`` for ``{kernel}_N{n}``; the rule's name for a
rule without wildcards). :func:`job_table` reads every file under a
directory, :func:`run_totals` sums a run, :func:`rule_totals` sums it per
rule, :func:`job_markdown` writes them.

Timings that travel: with the run's reference operations
(:func:`gpstudy.timing.machine_reference`: a float64 Cholesky of n = 4000 and
a pure-Python loop, timed by the ``machine_reference`` job of the same run,
one BLAS thread) the totals are also given in those units, so that two runs on
machines of different speed can be compared: seconds of job time per
reference Cholesky, and per reference loop.
"""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd

__all__ = ["job_markdown", "job_table", "reference_text", "rule_totals", "run_totals"]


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


def rule_totals(table: pd.DataFrame) -> pd.DataFrame:
    """``rule, jobs, wall_s, max_rss_mb`` per rule (job time summed, memory the largest job's), longest first."""
    g = table.groupby("rule", sort=False).agg(jobs=("wall_s", "size"), wall_s=("wall_s", "sum"),
                                              max_rss_mb=("max_rss_mb", "max")).reset_index()
    return g.sort_values(["wall_s", "rule"], ascending=[False, True], ignore_index=True)


def reference_text(totals: dict, reference: dict) -> str:
    """The run's job time in units of its reference operations (``machine_reference``'s fields), as a sentence."""
    chol, loop, n = reference["cholesky_s"], reference["python_loop_s"], reference["cholesky_n"]
    for name, value in (("cholesky_s", chol), ("python_loop_s", loop)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ValueError(f"machine reference: {name} must be a positive number of seconds, got {value!r}")
    m = reference.get("machine", {})
    return (f"Reference operations of this run (one BLAS thread, timed by its `machine_reference` job while "
            f"other jobs ran): a float64 Cholesky of n = {n} in {chol:.3f} s, a pure-Python loop of "
            f"{reference['python_loop_count']:.0e} additions in {loop:.3f} s, on "
            f"{m.get('cpu', 'an unnamed CPU')} ({m.get('cores', '?')} cores). "
            f"The job time is {totals['wall_s'] / chol:.0f} such Choleskys, or {totals['wall_s'] / loop:.0f} such "
            f"loops: compare runs on other machines in these units.")


def job_markdown(table: pd.DataFrame, totals: dict, own_rule: str, reference: dict | None = None) -> str:
    """reports/job_benchmarks.md: the totals (in reference units too, given ``reference``), per rule, then every job.

    Notes that ``own_rule``'s row is absent.
    """
    peak = "n/a" if totals["peak_rss_mb"] is None else f"{totals['peak_rss_mb']:.0f} MB"
    lines = ["# Every job of the run", "",
             f"{totals['jobs']} jobs, {totals['wall_s']:.1f} s of job wall time in total (the sum over jobs, "
             f"not the run's elapsed time: jobs run in parallel), peak RSS {peak} (the largest job's).", ""]
    if reference is not None:
        lines += [reference_text(totals, reference), ""]
    if len(table):
        lines += ["## Per rule", "", rule_totals(table).to_markdown(index=False, floatfmt=".1f"), "",
                  "## Every job", ""]
    lines += ["From every benchmark file present in results/benchmarks when this table was written (jobs of "
              "other targets run earlier in the same directory, e.g. `make timing`, included); the wildcards are "
              f"the file's name. This table's own job ({own_rule}) is absent: its benchmark file is written after it.",
              "", table.to_markdown(index=False, floatfmt=".2f") if len(table) else "(no benchmark files)", ""]
    return "\n".join(lines)
