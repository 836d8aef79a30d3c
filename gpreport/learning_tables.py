"""Tables of the learning study: Table 2, its per-scene version, eq 36 and Table 3; the Sections 5.1-5.2 claims.

Input: the learner's records, read and checked by
:func:`gpreport.learning_records.read_learning_results`.

Averages. Every statistic of a learned parameter follows the one rule of
:func:`gpreport.censoring.censored_summary`: a value the data do not identify
(status ``unidentified``, e.g. the noise ratio in the white-noise limit) is
left out and counted; a value on a search bound toward which the objective
still improves (``lower``/``upper``: "at most"/"at least" the bound) enters at
the bound, as a censored value, with the counts censored at each bound beside
the mean; the median is given too (censoring of fewer than half the values does
not move it; when it does, the median is marked as a bound). A Table 2 cell
also carries its near-optimal interval: the means over the same datasets of
the ends of each dataset's near-optimal range (``<col>_near_lo``,
``<col>_near_hi``; :mod:`gpreport.learning_records`).

Eq 36 (:func:`fit_power_law`): least squares of ``ln ls = a ln N + b`` to the
Table 2 means of ``ks`` -- the paper says "using the ls values of Table 2",
i.e. both criteria; the MLE-only and RMSE-only fits are shown beside it, and
the same three fits of the paper's own Table 2.

Table 3 (:func:`recommend`), the rule written down:

* ``kgd``: ``sg`` = mean of the learned ``sg`` over every N, dataset and both
  criteria (the paper: ``sg`` is stable across N); noise ratio likewise.
* ``ks``: ``ls = f_g(N)`` of our eq 36 fit; noise ratio = mean of the learned
  noise ratios over every N, dataset and both criteria.
* ``kp0``/``kp1``: the smallest candidate support whose *median* (over
  datasets) RMSE penalty ``RMSE(ls) / RMSE_opt - 1`` is at most
  ``rmse_tolerance`` and whose median likelihood penalty ``(ln p_opt -
  ln p(ls)) / N`` (nats per sample) is at most ``ll_tolerance``, at *every* N;
  ``RMSE(ls)``/``ln p(ls)`` are optimised over the noise ratio at fixed ``ls``
  (:func:`gpstudy.grids.scan_support_profile`: the candidates are the RMSE lattice's supports in
  ``learning.table3.support_range``), the optima are the learned ones.
  Noise ratio = mean over N, datasets and both criteria of the best noise
  ratio at that support.

Criteria: the paper's two (:data:`PAPER_CRITERIA`) make Table 3 and eq 36;
a variant criterion of ours in the records (``rmse_clamped``) gets its own
Table 2 rows beside them. Each Table 2 mean carries its standard error and
the spread of its per-scene means (:func:`summarise`).

The claims built from these tables: :mod:`gpreport.learning_claims`.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from gpcore.kernels import KERNEL_NAMES

from .censoring import UNIDENTIFIED, censored_summary
from .figure5_ranking import metrics_present
from .learning_records import order_key, read_result_list

__all__ = [
    "PAPER_CRITERIA",
    "TABLE2_NOTE",
    "criteria_order",
    "summarise",
    "table2",
    "table2_markdown",
    "table2_latex",
    "per_scene",
    "fit_power_law",
    "power_law_covariance",
    "power_law_standard_errors",
    "eq36_fits",
    "support_penalties",
    "recommend",
    "read_reconstruction_rows",
    "reconstruction_summary",
    "ranking",
]

_SYMBOL = {"ls": "l_s", "sg": "s_g"}


# ------------------------------------------------------------------ Table 2
#: the paper's two criteria; Table 3 and eq 36 use these only, other criteria (our variants) are shown beside
PAPER_CRITERIA = ("mle", "rmse")
#: the parameter columns of the records and tables (the kernel's hyperparameter, the noise ratio)
PARAMETERS = ("value", "noise_ratio")
#: how a Markdown cell marks a median that is only a bound (:attr:`gpreport.censoring.CensoredSummary.median_bound`)
_BOUND_SIGN = {"at most": "≤", "at least": "≥", "undetermined": "?"}

TABLE2_NOTE = (
    "Each cell: mean ± standard deviation [standard error of the mean], the median, and the near-optimal "
    "interval (the means, over the same datasets, of the ends of each dataset's range of points the data do "
    "not tell apart from its optimum: for the MLE, eq 25 within half a nat of the optimum's; for an RMSE "
    "criterion, lattice points whose RMSE is within the learner's relative tolerance of its optimum); the paper's value "
    "in parentheses. The rule (`gpreport.censoring`): a value on a search bound toward which the objective "
    "still improves is censored (\"at most\" or \"at least\" the bound) and enters every statistic at the "
    "bound; a value the data do not identify (the noise ratio in the white-noise limit, an objective flat "
    "along it) is left out. `censored` counts, per cell, the hyperparameter's and the noise ratio's values "
    "censored at the lower / upper bound / left out as unidentified, of the datasets. Censoring of fewer "
    "than half the values does not move the median; when at least half are censored on one side the median "
    "is only a bound, marked ≤ or ≥ (? when the middle values are censored on opposite sides). With values "
    "censored on one side only, the mean is likewise a bound on the mean of the true values. The spread of "
    "the per-scene means is in the CSV.")


def criteria_order(present) -> list:
    """The criteria ``present``, the paper's first (:data:`PAPER_CRITERIA`), then ours in name order."""
    present = set(present)
    return [c for c in PAPER_CRITERIA if c in present] + sorted(present - set(PAPER_CRITERIA))


def _spread(g: pd.DataFrame, col: str) -> dict:
    """Statistics of ``col`` (``value`` or ``noise_ratio``) over the datasets of ``g``, keyed ``<col>_<stat>``.

    The fields of :func:`~gpreport.censoring.censored_summary` (mean, std, se,
    median and its bound, the counts used, censored at each bound and
    unidentified); ``scene_std``, ``scene_min``, ``scene_max`` over the
    per-scene means of the used datasets, ``scenes`` their number (the spread
    over scenes, which the rotations' standard error does not show);
    ``near_lo``, ``near_hi``: the means over the used datasets of their
    near-optimal range.
    """
    used = g[g[f"{col}_status"] != UNIDENTIFIED]
    by_scene = used.groupby("scene")[col].mean().to_numpy(dtype=float)
    near = {end: float(used[f"{col}_near_{end}"].mean()) if used[f"{col}_near_{end}"].notna().all() and len(used)
            else np.nan for end in ("lo", "hi")}
    return {**censored_summary(g[col], g[f"{col}_status"]).columns(col),
            f"{col}_scene_std": float(by_scene.std(ddof=1)) if by_scene.size > 1 else np.nan,
            f"{col}_scene_min": float(by_scene.min()) if by_scene.size else np.nan,
            f"{col}_scene_max": float(by_scene.max()) if by_scene.size else np.nan,
            f"{col}_scenes": int(by_scene.size), f"{col}_near_lo": near["lo"], f"{col}_near_hi": near["hi"]}


def summarise(df: pd.DataFrame, by=("kernel", "n", "criterion")) -> pd.DataFrame:
    """The statistics of :func:`_spread` of each learned parameter per group ``by``, and its counts of datasets."""
    rows = [{**dict(zip(by, key)), "param": g["param"].iloc[0], **_spread(g, "value"), **_spread(g, "noise_ratio"),
             "datasets": len(g), "white_noise": int(g["white_noise"].sum())}
            for key, g in df.groupby(list(by), sort=False)]
    return pd.DataFrame(rows).sort_values(list(by), key=order_key).reset_index(drop=True)


def table2(df: pd.DataFrame, paper: pd.DataFrame) -> pd.DataFrame:
    """Table 2 in long form: one row per (kernel, N, criterion), ours beside the paper's."""
    s = summarise(df)
    p = paper.rename(columns={"value": "paper_value", "noise_ratio": "paper_noise_ratio"})
    out = s.merge(p[["kernel", "n", "criterion", "paper_value", "paper_noise_ratio"]],
                  on=["kernel", "n", "criterion"], how="left")
    return out.sort_values(["kernel", "n", "criterion"], key=order_key).reset_index(drop=True)


def median_bound(row: pd.Series, col: str) -> str:
    """A table row's ``<col>_median_bound`` ('' when the median is a value; a CSV's empty cell reads as NaN)."""
    bound = row.get(f"{col}_median_bound")
    return bound if isinstance(bound, str) else ""


def _cell(row: pd.Series, col: str, digits=2) -> str:
    """``mean ± std [se], median m, near lo-hi (paper)``, the parts that exist; ``unidentified`` when none is used."""
    f = f".{digits}f"
    paper = row.get(f"paper_{col}")
    if row[f"{col}_used"] == 0:
        ours = "unidentified"
    else:
        ours = f"{row[f'{col}_mean']:{f}}" + (f" ± {row[f'{col}_std']:{f}}" if np.isfinite(row[f"{col}_std"]) else "")
        ours += f" [{row[f'{col}_se']:{f}}]" if np.isfinite(row[f"{col}_se"]) else ""
        ours += f", median {_BOUND_SIGN.get(median_bound(row, col), '')}{row[f'{col}_median']:{f}}"
        if np.isfinite(row[f"{col}_near_lo"]):
            ours += f", near {row[f'{col}_near_lo']:{f}}-{row[f'{col}_near_hi']:{f}}"
    if paper is not None and np.isfinite(paper):
        ours += f" ({paper:{f}})"
    return ours


def _counts(row: pd.Series) -> str:
    """``lower/upper/unidentified`` of the hyperparameter, then of the noise ratio, ``of`` the datasets."""
    parts = [f"{int(row[f'{c}_censored_lower'])}/{int(row[f'{c}_censored_upper'])}/{int(row[f'{c}_unidentified'])}"
             for c in PARAMETERS]
    return f"{parts[0]}, {parts[1]} of {int(row['datasets'])}"


def _wide(t: pd.DataFrame, keys=("kernel", "n")) -> list:
    """Rows (key values..., {criterion: (param cell, noise cell, censored counts)})."""
    rows = []
    for key, g in t.groupby(list(keys), sort=False):
        cells = {}
        for _, row in g.iterrows():
            prefix = "" if row["value_used"] == 0 else f"{_SYMBOL.get(row['param'], row['param'])} = "
            cells[row["criterion"]] = (prefix + _cell(row, "value"), _cell(row, "noise_ratio"), _counts(row))
        rows.append((*[str(x) for x in key], cells))
    return rows


def table2_markdown(t: pd.DataFrame, title="Table 2", keys=("kernel", "n")) -> str:
    """The paper's layout: rows kernel x N (x scene); a column group per criterion; cells of :data:`TABLE2_NOTE`.

    The criteria are the paper's MLE and RMSE, then any variant of ours (e.g.
    ``rmse_clamped``), which has no paper value.
    """
    crits = criteria_order(t["criterion"])
    head = ["N" if k == "n" else k for k in keys]
    for c in crits:
        head += [f"{c.upper()} hyperparameter", f"{c.upper()} σ'n", f"{c.upper()} censored"]
    lines = [f"# {title}: learned hyperparameters, ours (paper)", "", TABLE2_NOTE, "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for *key, cells in _wide(t, keys):
        row = list(key)
        for c in crits:
            row += list(cells.get(c, ("", "", "")))
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"


def table2_latex(t: pd.DataFrame) -> str:
    """Table 2 as a LaTeX ``tabular`` (booktabs), same cells as :func:`table2_markdown`."""
    crits = criteria_order(t["criterion"])
    cols = "ll" + "lll" * len(crits)
    out = [r"\begin{tabular}{" + cols + "}", r"\toprule",
           " & ".join(["", ""] + [r"\multicolumn{3}{c}{" + c.upper().replace("_", r"\_") + "}"
                                  for c in crits]) + r" \\",
           " & ".join(["kernel", "$N$"] + [r"hyper.", r"$\sigma'_n$", "censored"] * len(crits)) + r" \\",
           r"\midrule"]
    tex = {"±": r"$\pm$", "≤": r"$\le$", "≥": r"$\ge$", "l_s": "$l_s$", "s_g": "$s_g$"}
    for *key, cells in _wide(t):
        row = list(key)
        for c in crits:
            for text in cells.get(c, ("", "", "")):
                for a, b in tex.items():
                    text = text.replace(a, b)
                row.append(text)
        out.append(" & ".join(row) + r" \\")
    out += [r"\bottomrule", r"\end{tabular}"]
    return "\n".join(out) + "\n"


def per_scene(df: pd.DataFrame) -> pd.DataFrame:
    """The additional material's per-scene table: mean over rotations per (kernel, N, scene, criterion)."""
    return summarise(df, by=("kernel", "n", "scene", "criterion"))


# ------------------------------------------------------------------ eq 36
def _log_points(n, ls) -> tuple[np.ndarray, np.ndarray]:
    """``(ln N, ln ls)`` of the finite positive points; two distinct N or a ``ValueError``."""
    n = np.asarray(n, dtype=float)
    ls = np.asarray(ls, dtype=float)
    ok = np.isfinite(n) & np.isfinite(ls) & (n > 0) & (ls > 0)
    if len(np.unique(n[ok])) < 2:
        raise ValueError("eq 36 fit needs finite positive ls at two or more distinct N")
    return np.log(n[ok]), np.log(ls[ok])


def fit_power_law(n, ls) -> tuple[float, float]:
    """Least squares of ``ln ls = a ln N + b`` (eq 36): returns ``(a, b)``; needs two distinct N."""
    a, b = np.polyfit(*_log_points(n, ls), 1)
    return float(a), float(b)


def power_law_covariance(n, ls) -> np.ndarray:
    """Covariance ``2 x 2`` of the eq 36 least-squares ``(a, b)`` from the residual scatter of the points.

    With ``x = ln N``, ``y = ln ls`` over ``m`` points, residual variance
    ``s^2 = sum (y - a x - b)^2 / (m - 2)`` and ``Sxx = sum (x - mean x)^2``:
    ``var(a) = s^2 / Sxx``, ``var(b) = s^2 (1/m + mean(x)^2 / Sxx)``,
    ``cov(a, b) = -s^2 mean(x) / Sxx`` (ordinary least squares). NaN for fewer
    than three points.
    """
    x, y = _log_points(n, ls)
    if x.size < 3:
        return np.full((2, 2), np.nan)
    a, b = np.polyfit(x, y, 1)
    s2 = float(np.sum((y - a * x - b) ** 2)) / (x.size - 2)
    sxx, mx = float(np.sum((x - x.mean()) ** 2)), float(x.mean())
    return s2 * np.array([[1.0 / sxx, -mx / sxx], [-mx / sxx, 1.0 / x.size + mx**2 / sxx]])


def power_law_standard_errors(n, ls) -> tuple[float, float]:
    """Standard errors of the eq 36 least-squares ``(a, b)``: the root diagonal of :func:`power_law_covariance`."""
    se = np.sqrt(np.diag(power_law_covariance(n, ls)))
    return float(se[0]), float(se[1])


def eq36_fits(t2: pd.DataFrame, paper: pd.DataFrame, published: tuple) -> pd.DataFrame:
    """Eq 36 fits to the ``ks`` Table 2 means (ours and the paper's), per criterion and both.

    ``paper``: the paper's Table 2; ``published``: the paper's eq 36 ``(a, b)``, the last row.
    """
    rows = []
    for source, frame, col in (("ours", t2, "value_mean"), ("paper Table 2", paper, "value")):
        ks = frame[frame["kernel"] == "ks"]
        for which, crits in (("both", PAPER_CRITERIA), ("mle", ("mle",)), ("rmse", ("rmse",))):
            sel = ks[ks["criterion"].isin(crits)]
            try:
                a, b = fit_power_law(sel["n"], sel[col])
            except ValueError:
                a = b = np.nan
            rows.append({"source": source, "fit_to": which, "a": a, "b": b, "points": int(sel[col].notna().sum())})
    rows.append({"source": "paper eq 36", "fit_to": "published", "a": published[0], "b": published[1],
                 "points": np.nan})
    return pd.DataFrame(rows)


# ------------------------------------------------------------------ Table 3
def support_penalties(profile: dict, df: pd.DataFrame, kernel: str) -> pd.DataFrame:
    """Per (support, dataset): RMSE and likelihood penalties at fixed support against the learned optima.

    ``profile``: a :func:`gpstudy.grids.scan_support_profile` result for one N with
    ``scenes``/``rs`` labels and ``n``. A dataset whose learned optimum is no
    valid reference for a criterion (``objective_valid`` false: a white-noise
    optimum, or unidentified in both parameters) is left out of that criterion's penalty (NaN); an optimum on a
    bound stays in -- the profile searches the same box.
    """
    n = int(profile["n"])
    rows = []
    learned = df[(df["kernel"] == kernel) & (df["n"] == n)].set_index(["scene", "r", "criterion"])
    for d, (scene, r) in enumerate(zip(profile["scenes"], profile["rs"])):
        opt = {}
        for c in PAPER_CRITERIA:
            key = (str(scene), int(r), c)
            if key in learned.index and learned.loc[key, "objective_valid"]:
                opt[c] = learned.loc[key, "objective"]
        for i, s in enumerate(profile["v"]):
            row = {"n": n, "support": float(s), "scene": str(scene), "r": int(r)}
            row["ll_penalty"] = (opt["mle"] - profile["mle_best"][i, d]) / n if "mle" in opt else np.nan
            row["rmse_penalty"] = profile["rmse_best"][i, d] / opt["rmse"] - 1.0 if "rmse" in opt else np.nan
            row["mle_noise_ratio"] = profile["mle_noise_ratio"][i, d]
            row["rmse_noise_ratio"] = profile["rmse_noise_ratio"][i, d]
            rows.append(row)
    return pd.DataFrame(rows)


def _smallest_support(pen: pd.DataFrame, rmse_tol: float, ll_tol: float):
    """Per N the smallest support meeting both median tolerances; overall the largest of those.

    Returns ``(support, per N, N unmet, medians, bracket)``: ``bracket`` is ``(low, support)``, where
    ``low`` is the largest over N of the candidate just below each N's choice (that N's own choice where
    it is the smallest candidate or no candidate meets the tolerances): the candidates are lattice points, so the support the rule would pick
    from a continuum lies in that bracket.
    """
    med = pen.groupby(["n", "support"])[["ll_penalty", "rmse_penalty"]].median().reset_index()
    per_n, below, unmet = {}, {}, []
    for n, g in med.groupby("n"):
        ok = g[(g["ll_penalty"] <= ll_tol) & (g["rmse_penalty"] <= rmse_tol)]
        if ok.empty:
            unmet.append(int(n))
            per_n[int(n)] = float(g["support"].max())
        else:
            per_n[int(n)] = float(ok["support"].min())
        smaller = g.loc[g["support"] < per_n[int(n)], "support"]  # unmet: the choice lies above, no bracket
        below[int(n)] = float(smaller.max()) if len(smaller) and not ok.empty else per_n[int(n)]
    value = max(per_n.values())
    return value, per_n, unmet, med, (max(below.values()), value)


def _support_rule(k: str, penalties: dict, rmse_tol: float, ll_tol: float):
    """kp0/kp1: ``(support, rule text, note, medians, noise ratios at the support, candidate bracket)`` of the
    Table 3 rule (:func:`_smallest_support`)."""
    pen = penalties.get(k)
    if pen is None or pen.empty:
        raise ValueError(f"Table 3 rule for {k} needs its support profile penalties")
    value, per_n, unmet, med, bracket = _smallest_support(pen, rmse_tol, ll_tol)
    med.insert(0, "kernel", k)
    at = pen[np.isclose(pen["support"], value)]
    ratios = np.r_[at.loc[at["ll_penalty"].notna(), "mle_noise_ratio"],
                   at.loc[at["rmse_penalty"].notna(), "rmse_noise_ratio"]].astype(float)
    rule = (f"smallest support with median RMSE penalty <= {rmse_tol:g} and median likelihood "
            f"penalty <= {ll_tol:g} nats/sample at every N (per N: "
            + ", ".join(f"{n}: {s:g}" for n, s in sorted(per_n.items())) + ")")
    note = f"tolerances not met at N = {unmet}: largest candidate used" if unmet else ""
    return value, rule, note, med, ratios[np.isfinite(ratios)], bracket


def _averaged(col: str, s) -> dict:
    """Table 3 columns of a mean value: standard error, values used (cases), censored and unidentified counts.

    ``s`` is its :class:`~gpreport.censoring.CensoredSummary`, ``None`` for a
    value that is no mean (the eq 36 ``ls``, a chosen support): NaN and 0.
    """
    counts = ("censored_lower", "censored_upper", "unidentified")
    if s is None:
        return {f"{col}_se": np.nan, f"{col}_cases": np.nan, **{f"{col}_{c}": 0 for c in counts}}
    return {f"{col}_se": s.se, f"{col}_cases": s.used, **{f"{col}_{c}": getattr(s, c) for c in counts}}


def recommend(df: pd.DataFrame, t2: pd.DataFrame, eq36: tuple, penalties: dict, rmse_tol: float,
              ll_tol: float, ns) -> tuple[pd.DataFrame, dict, pd.DataFrame]:
    """Table 3 by the rule of the module docstring.

    ``penalties``: kernel -> :func:`support_penalties` frame (all N) for kp0/kp1.
    Only the paper's criteria (:data:`PAPER_CRITERIA`) enter, whatever else ``df`` holds.
    Every mean of learned values follows :func:`~gpreport.censoring.censored_summary`;
    the kp0/kp1 noise ratio is the mean of the profile's best noise ratios at
    the chosen support, which carry no status (all used).
    Returns ``(table, recommended, medians)``: the table rows, the values per
    kernel and N used downstream (``{kernel: {param, noise_ratio, value_by_n}}``)
    and the median penalties per (kernel, N, support). A table row carries, per
    mean, the columns of :func:`_averaged` (``value_se``, ``value_cases``, the
    censored counts ...; NaN and 0 for a value that is no mean).
    """
    rows, rec, meds = [], {}, []
    df = df[df["criterion"].isin(PAPER_CRITERIA)]
    for k in [k for k in KERNEL_NAMES if k in set(df["kernel"])]:
        mine = df[df["kernel"] == k]
        param, value_s, note, bracket = mine["param"].iloc[0], None, "", (np.nan, np.nan)
        ratios = censored_summary(mine["noise_ratio"], mine["noise_ratio_status"])
        if k == "kgd":
            value_s = censored_summary(mine["value"], mine["value_status"])
            if not value_s.used:
                raise ValueError("Table 3: every learned kgd s_g is unidentified")
            value = value_s.mean
            rule = "mean learned s_g and noise ratio over all N, datasets and both criteria"
        elif k == "ks":
            a, b = eq36
            value = np.nan
            rule = f"ls = f_g(N) = exp({a:.3f} ln N + {b:.3f}) (our eq 36 fit); mean learned noise ratio"
        else:
            value, rule, note, med, profile_ratios, bracket = _support_rule(k, penalties, rmse_tol, ll_tol)
            meds.append(med)
            ratios = censored_summary(profile_ratios, ["interior"] * len(profile_ratios))
        if not ratios.used:
            raise ValueError(f"Table 3: no identified learned noise ratio for {k}")
        by_n = {int(n): float(np.exp(eq36[0] * np.log(n) + eq36[1])) if k == "ks" else value for n in ns}
        rec[k] = {"param": param, "noise_ratio": ratios.mean, "value_by_n": by_n}
        rows.append({"kernel": k, "param": param, "value": value, "noise_ratio": ratios.mean, "rule": rule,
                     "note": note, "value_low": bracket[0], "value_high": bracket[1],
                     **_averaged("value", value_s), **_averaged("noise_ratio", ratios)})
    medians = pd.concat(meds, ignore_index=True) if meds else pd.DataFrame()
    return pd.DataFrame(rows), rec, medians


# ------------------------------------------------------------------ Figure 5 table
def read_reconstruction_rows(paths) -> pd.DataFrame:
    """The ``rows`` of the reconstruction result files (``results/regression/{kernel}/N{n}.json``), one frame.

    One row per (kernel, N, scene, rotation), with every metric the files
    carry; a file unreadable or without a ``rows`` list is a ``ValueError`` naming it.
    """
    frames = [pd.DataFrame(read_result_list(path, "rows", "reconstruction result")) for path in paths]
    if not frames:
        raise ValueError("no reconstruction result files given")
    return pd.concat(frames, ignore_index=True)


def reconstruction_summary(rows: pd.DataFrame) -> pd.DataFrame:
    """Mean (and std) over rotations of the reconstruction errors per (kernel, N, scene).

    ``rmse`` (the paper's literal RMSE) and ``rmse_sa`` always; each variant
    metric of :data:`~gpreport.figure5_ranking.RANKING_METRICS` the rows carry
    (``rmse_clamped``, ``rmse_log``) likewise, with its ``<metric>_std``. The
    rank is by the mean ``rmse``.
    """
    need = {"kernel", "n", "scene", "r", "rmse", "rmse_sa"}
    missing = need - set(rows.columns)
    if missing:
        raise ValueError(f"reconstruction rows lack column(s) {sorted(missing)}")
    metrics = ["rmse", "rmse_sa"] + [m for m in metrics_present(rows) if m != "rmse"]
    bad = ~np.isfinite(rows[metrics].to_numpy(dtype=float)).all(axis=1)
    if bad.any():
        r = rows[bad].iloc[0]
        raise ValueError(f"non-finite reconstruction RMSE for ({r['kernel']}, {r['n']}, {r['scene']}, {r['r']})")
    g = rows.groupby(["n", "scene", "kernel"])
    extra = {f"{m}{s}": (m, f) for m in metrics[2:] for s, f in (("", "mean"), ("_std", "std"))}
    out = g.agg(rmse=("rmse", "mean"), rmse_std=("rmse", "std"), rmse_sa=("rmse_sa", "mean"),
                rotations=("r", "count"), **extra).reset_index()
    out["rank"] = out.groupby(["n", "scene"])["rmse"].rank(method="min").astype(int)
    return out.sort_values(["n", "scene", "kernel"], key=order_key).reset_index(drop=True)


def ranking(summary: pd.DataFrame, n: int, scene: str) -> list:
    """Kernels from best (lowest mean RMSE) to worst for one (N, scene); a display, not the claim.

    The claim judges the ordering rotation by rotation: :mod:`gpreport.figure5_ranking`.
    """
    sel = summary[(summary["n"] == n) & (summary["scene"] == scene)].sort_values("rmse")
    if sel.empty:
        raise ValueError(f"no reconstruction results for scene {scene!r} at N = {n}")
    return list(sel["kernel"])
