"""Tables of the learning study: Table 2, its per-scene version, eq 36 and Table 3; the Sections 5.1-5.2 claims.

Input: the learner's records (:func:`gpstudy.learning.learn`, one JSON per
``(kernel, N)``), read and validated by :func:`read_learning_results`.

Averages. Each learned parameter is averaged over the datasets for which it is
*not* flagged (:func:`gpstudy.learning.parameter_flags`: not on a search bound,
objective not flat along it, not a white-noise MLE optimum, converged); the
count of flagged datasets is carried beside it (and which bound in the CSV),
and the mean over all datasets is kept in the CSV for comparison. A cell whose
datasets are all flagged has no mean (shown as ``all flagged``).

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
  (:func:`gpstudy.grids.support_profile`), the optima are the learned ones.
  Noise ratio = mean over N, datasets and both criteria of the best noise
  ratio at that support.

Claims (:func:`learning_claims`): our values against the paper's, read by
:mod:`gpreport.paper_values`, with the tolerances defined below.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from gpcore.kernels import KERNEL_NAMES
from gpstudy.learning import check_records, parameter_flags

from .claims import claim_row, claims_frame

__all__ = [
    "read_learning_results",
    "summarise",
    "table2",
    "table2_markdown",
    "table2_latex",
    "per_scene",
    "fit_power_law",
    "eq36_fits",
    "support_penalties",
    "recommend",
    "reconstruction_summary",
    "ranking",
    "holds_ranking",
    "learning_claims",
]

_KERNEL_ORDER = {k: i for i, k in enumerate(KERNEL_NAMES)}
_SYMBOL = {"ls": "l_s", "sg": "s_g"}


# ------------------------------------------------------------------ reading
def read_learning_results(paths) -> pd.DataFrame:
    """All records of the learning result files as one DataFrame (validated).

    A file that is unreadable, lacks ``records``, holds a record with a missing
    or non-finite entry, or repeats a (kernel, N, scene, r, criterion) is a
    ``ValueError`` naming the file.
    """
    rows = []
    for path in paths:
        try:
            obj = json.loads(Path(path).read_text())
        except (OSError, ValueError) as exc:
            raise ValueError(f"{path}: not a readable learning result ({exc})") from None
        if not isinstance(obj, dict) or "records" not in obj:
            raise ValueError(f"{path}: not a learning result (no 'records')")
        for rec in check_records(obj["records"], str(path)):
            p = rec["param"]
            fv, fn = parameter_flags(rec)
            rows.append({
                "kernel": rec["kernel"], "n": int(rec["n"]), "scene": rec["scene"], "r": int(rec["r"]),
                "criterion": rec["criterion"], "param": p, "value": rec["value"],
                "noise_ratio": rec["noise_ratio"], "objective": rec["objective"],
                "log_likelihood": rec["log_likelihood"], "rmse": rec.get("rmse"), "rmse_sa": rec.get("rmse_sa"),
                "flagged": rec["flagged"], "flagged_value": fv, "flagged_noise_ratio": fn,
                "white_noise": rec["white_noise"], "converged": rec["converged"],
                "objective_valid": bool(rec["converged"] and not rec["white_noise"]
                                        and not (rec["flat"][p] and rec["flat"]["noise_ratio"])),
                "at_lower_param": rec["at_lower"][p], "at_upper_param": rec["at_upper"][p],
                "at_lower_noise": rec["at_lower"]["noise_ratio"], "at_upper_noise": rec["at_upper"]["noise_ratio"],
                "source": str(path),
            })
    if not rows:
        raise ValueError("no learning result files given")
    df = pd.DataFrame(rows)
    key = ["kernel", "n", "scene", "r", "criterion"]
    dup = df.duplicated(key, keep=False)
    if dup.any():
        first = df[dup].iloc[0]
        raise ValueError(f"{first['source']}: record {tuple(first[key])} appears more than once")
    return df.sort_values(key, key=_order).reset_index(drop=True)


def _order(col):
    return col.map(_KERNEL_ORDER) if col.name == "kernel" else col


# ------------------------------------------------------------------ Table 2
def _stats(values: pd.Series) -> tuple:
    v = values.to_numpy(dtype=float)
    if v.size == 0:
        return np.nan, np.nan
    return float(v.mean()), float(v.std(ddof=1)) if v.size > 1 else np.nan


def summarise(df: pd.DataFrame, by=("kernel", "n", "criterion")) -> pd.DataFrame:
    """Mean and standard deviation of each learned parameter over the datasets not flagged for it."""
    rows = []
    for key, g in df.groupby(list(by), sort=False):
        vm, vs = _stats(g.loc[~g["flagged_value"], "value"])
        nm, ns = _stats(g.loc[~g["flagged_noise_ratio"], "noise_ratio"])
        rows.append({
            **dict(zip(by, key)), "param": g["param"].iloc[0],
            "value_mean": vm, "value_std": vs, "noise_ratio_mean": nm, "noise_ratio_std": ns,
            "datasets": len(g), "flagged_value": int(g["flagged_value"].sum()),
            "flagged_noise_ratio": int(g["flagged_noise_ratio"].sum()), "flagged": int(g["flagged"].sum()),
            "at_lower_param": int(g["at_lower_param"].sum()), "at_upper_param": int(g["at_upper_param"].sum()),
            "at_lower_noise": int(g["at_lower_noise"].sum()), "at_upper_noise": int(g["at_upper_noise"].sum()),
            "white_noise": int(g["white_noise"].sum()),
            "value_mean_all": float(g["value"].mean()), "noise_ratio_mean_all": float(g["noise_ratio"].mean()),
        })
    return pd.DataFrame(rows).sort_values(list(by), key=_order).reset_index(drop=True)


def table2(df: pd.DataFrame, paper: pd.DataFrame) -> pd.DataFrame:
    """Table 2 in long form: one row per (kernel, N, criterion), ours beside the paper's."""
    s = summarise(df)
    p = paper.rename(columns={"value": "paper_value", "noise_ratio": "paper_noise_ratio"})
    out = s.merge(p[["kernel", "n", "criterion", "paper_value", "paper_noise_ratio"]],
                  on=["kernel", "n", "criterion"], how="left")
    return out.sort_values(["kernel", "n", "criterion"], key=_order).reset_index(drop=True)


def _cell(mean, std, paper, flagged, total, digits=2):
    if flagged == total:
        ours = "all flagged"
    else:
        ours = f"{mean:.{digits}f}" + ("" if not np.isfinite(std) else f" ± {std:.{digits}f}")
    if paper is not None and np.isfinite(paper):
        ours += f" ({paper:.{digits}f})"
    return ours


def _wide(t: pd.DataFrame, keys=("kernel", "n")) -> list:
    """Rows (key values..., {criterion: (param cell, noise cell, "flagged value, noise / all")})."""
    rows = []
    for key, g in t.groupby(list(keys), sort=False):
        cells = {}
        for _, row in g.iterrows():
            fv, fn, tot = int(row["flagged_value"]), int(row["flagged_noise_ratio"]), int(row["datasets"])
            prefix = "" if fv == tot else f"{_SYMBOL.get(row['param'], row['param'])} = "
            cells[row["criterion"]] = (
                prefix + _cell(row["value_mean"], row["value_std"], row.get("paper_value"), fv, tot),
                _cell(row["noise_ratio_mean"], row["noise_ratio_std"], row.get("paper_noise_ratio"), fn, tot),
                f"{fv}, {fn} / {tot}",
            )
        rows.append((*[str(x) for x in key], cells))
    return rows


def table2_markdown(t: pd.DataFrame, title="Table 2", keys=("kernel", "n")) -> str:
    """The paper's layout: rows kernel x N (x scene); MLE and RMSE columns; ``ours ± std (paper)``."""
    crits = [c for c in ("mle", "rmse") if c in set(t["criterion"])]
    head = ["N" if k == "n" else k for k in keys]
    for c in crits:
        head += [f"{c.upper()} hyperparameter", f"{c.upper()} σ'n", f"{c.upper()} flagged"]
    lines = [f"# {title}: learned hyperparameters, ours (paper)", "",
             "Mean ± standard deviation of each parameter over the datasets for which it is not flagged "
             "(on a search bound, objective flat along it, white-noise MLE or unconverged); `flagged` "
             "counts the others as `hyperparameter, noise ratio / datasets` (which bound: "
             "`reports/table2.csv`). The paper's value is in parentheses.", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for *key, cells in _wide(t, keys):
        row = list(key)
        for c in crits:
            row += list(cells.get(c, ("", "", "")))
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"


def table2_latex(t: pd.DataFrame) -> str:
    """Table 2 as a LaTeX ``tabular`` (booktabs), same cells as :func:`table2_markdown`."""
    crits = [c for c in ("mle", "rmse") if c in set(t["criterion"])]
    cols = "ll" + "lll" * len(crits)
    out = [r"\begin{tabular}{" + cols + "}", r"\toprule",
           " & ".join(["", ""] + [r"\multicolumn{3}{c}{" + c.upper() + "}" for c in crits]) + r" \\",
           " & ".join(["kernel", "$N$"] + [r"hyper.", r"$\sigma'_n$", "flagged"] * len(crits)) + r" \\",
           r"\midrule"]
    for *key, cells in _wide(t):
        row = list(key)
        for c in crits:
            a, b, f = cells.get(c, ("", "", ""))
            a = a.replace("l_s", "$l_s$").replace("s_g", "$s_g$")
            row += [a.replace("±", r"$\pm$"), b.replace("±", r"$\pm$"), f]
        out.append(" & ".join(row) + r" \\")
    out += [r"\bottomrule", r"\end{tabular}"]
    return "\n".join(out) + "\n"


def per_scene(df: pd.DataFrame) -> pd.DataFrame:
    """The additional material's per-scene table: mean over rotations per (kernel, N, scene, criterion)."""
    return summarise(df, by=("kernel", "n", "scene", "criterion"))


# ------------------------------------------------------------------ eq 36
def fit_power_law(n, ls) -> tuple[float, float]:
    """Least squares of ``ln ls = a ln N + b`` (eq 36): returns ``(a, b)``; needs two distinct N."""
    n = np.asarray(n, dtype=float)
    ls = np.asarray(ls, dtype=float)
    ok = np.isfinite(n) & np.isfinite(ls) & (n > 0) & (ls > 0)
    if len(np.unique(n[ok])) < 2:
        raise ValueError("eq 36 fit needs finite positive ls at two or more distinct N")
    a, b = np.polyfit(np.log(n[ok]), np.log(ls[ok]), 1)
    return float(a), float(b)


def eq36_fits(t2: pd.DataFrame, paper: pd.DataFrame, published: tuple) -> pd.DataFrame:
    """Eq 36 fits to the ``ks`` Table 2 means (ours and the paper's), per criterion and both.

    ``paper``: the paper's Table 2; ``published``: the paper's eq 36 ``(a, b)``, the last row.
    """
    rows = []
    for source, frame, col in (("ours", t2, "value_mean"), ("paper Table 2", paper, "value")):
        ks = frame[frame["kernel"] == "ks"]
        for which, crits in (("both", ("mle", "rmse")), ("mle", ("mle",)), ("rmse", ("rmse",))):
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

    ``profile``: a :func:`gpstudy.grids.support_profile` result for one N with
    ``scenes``/``rs`` labels and ``n``. A dataset whose learned optimum is no
    valid reference for a criterion (white-noise MLE, unconverged, flat in both
    parameters) is left out of that criterion's penalty (NaN); an optimum on a
    bound stays in -- the profile searches the same box.
    """
    n = int(profile["n"])
    rows = []
    learned = df[(df["kernel"] == kernel) & (df["n"] == n)].set_index(["scene", "r", "criterion"])
    for d, (scene, r) in enumerate(zip(profile["scenes"], profile["rs"])):
        opt = {}
        for c in ("mle", "rmse"):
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
    """Per N the smallest support meeting both median tolerances; overall the largest of those."""
    med = pen.groupby(["n", "support"])[["ll_penalty", "rmse_penalty"]].median().reset_index()
    per_n, unmet = {}, []
    for n, g in med.groupby("n"):
        ok = g[(g["ll_penalty"] <= ll_tol) & (g["rmse_penalty"] <= rmse_tol)]
        if ok.empty:
            unmet.append(int(n))
            per_n[int(n)] = float(g["support"].max())
        else:
            per_n[int(n)] = float(ok["support"].min())
    return max(per_n.values()), per_n, unmet, med


def recommend(df: pd.DataFrame, t2: pd.DataFrame, eq36: tuple, penalties: dict, rmse_tol: float,
              ll_tol: float, ns) -> tuple[pd.DataFrame, dict, pd.DataFrame]:
    """Table 3 by the rule of the module docstring.

    ``penalties``: kernel -> :func:`support_penalties` frame (all N) for kp0/kp1.
    Returns ``(table, recommended, medians)``: the table rows, the values per
    kernel and N used downstream (``{kernel: {param, noise_ratio, value_by_n}}``)
    and the median penalties per (kernel, N, support).
    """
    rows, rec, meds = [], {}, []
    for k in [k for k in KERNEL_NAMES if k in set(df["kernel"])]:
        mine = df[df["kernel"] == k]
        param = mine["param"].iloc[0]
        values = mine.loc[~mine["flagged_value"], "value"]
        ratios = mine.loc[~mine["flagged_noise_ratio"], "noise_ratio"]
        note = ""
        if k == "kgd":
            value = float(values.mean()) if len(values) else np.nan
            nr = float(ratios.mean()) if len(ratios) else np.nan
            if not np.isfinite(value):
                raise ValueError("Table 3: every learned kgd s_g is flagged")
            by_n = {int(n): value for n in ns}
            rule = "mean learned s_g and noise ratio over all N, datasets and both criteria"
        elif k == "ks":
            a, b = eq36
            by_n = {int(n): float(np.exp(a * np.log(n) + b)) for n in ns}
            value = np.nan
            nr = float(ratios.mean()) if len(ratios) else np.nan
            rule = f"ls = f_g(N) = exp({a:.3f} ln N + {b:.3f}) (our eq 36 fit); mean learned noise ratio"
        else:
            pen = penalties.get(k)
            if pen is None or pen.empty:
                raise ValueError(f"Table 3 rule for {k} needs its support profile penalties")
            value, per_n, unmet, med = _smallest_support(pen, rmse_tol, ll_tol)
            med.insert(0, "kernel", k)
            meds.append(med)
            at = pen[np.isclose(pen["support"], value)]
            nr = float(np.nanmean(np.r_[at.loc[at["ll_penalty"].notna(), "mle_noise_ratio"],
                                        at.loc[at["rmse_penalty"].notna(), "rmse_noise_ratio"]]))
            by_n = {int(n): value for n in ns}
            rule = (f"smallest support with median RMSE penalty <= {rmse_tol:g} and median likelihood "
                    f"penalty <= {ll_tol:g} nats/sample at every N (per N: "
                    + ", ".join(f"{n}: {s:g}" for n, s in sorted(per_n.items())) + ")")
            if unmet:
                note = f"tolerances not met at N = {unmet}: largest candidate used"
        if not np.isfinite(nr):
            raise ValueError(f"Table 3: no unflagged learned values for {k}")
        rec[k] = {"param": param, "noise_ratio": nr, "value_by_n": by_n}
        rows.append({"kernel": k, "param": param, "value": value, "noise_ratio": nr, "rule": rule, "note": note})
    medians = pd.concat(meds, ignore_index=True) if meds else pd.DataFrame()
    return pd.DataFrame(rows), rec, medians


# ------------------------------------------------------------------ Figure 5 table
def reconstruction_summary(rows: pd.DataFrame) -> pd.DataFrame:
    """Mean (and std) over rotations of the reconstruction RMSE per (kernel, N, scene)."""
    need = {"kernel", "n", "scene", "r", "rmse", "rmse_sa"}
    missing = need - set(rows.columns)
    if missing:
        raise ValueError(f"reconstruction rows lack column(s) {sorted(missing)}")
    bad = ~np.isfinite(rows[["rmse", "rmse_sa"]].to_numpy(dtype=float)).all(axis=1)
    if bad.any():
        r = rows[bad].iloc[0]
        raise ValueError(f"non-finite reconstruction RMSE for ({r['kernel']}, {r['n']}, {r['scene']}, {r['r']})")
    g = rows.groupby(["n", "scene", "kernel"])
    out = g.agg(rmse=("rmse", "mean"), rmse_std=("rmse", "std"), rmse_sa=("rmse_sa", "mean"),
                rotations=("r", "count")).reset_index()
    out["rank"] = out.groupby(["n", "scene"])["rmse"].rank(method="min").astype(int)
    return out.sort_values(["n", "scene", "kernel"], key=_order).reset_index(drop=True)


def ranking(summary: pd.DataFrame, n: int, scene: str) -> list:
    """Kernels from best (lowest mean RMSE) to worst for one (N, scene)."""
    sel = summary[(summary["n"] == n) & (summary["scene"] == scene)].sort_values("rmse")
    if sel.empty:
        raise ValueError(f"no reconstruction results for scene {scene!r} at N = {n}")
    return list(sel["kernel"])


# ------------------------------------------------------------------ claims
# Our tolerances (the paper gives none), all absolute in the unit of the value.
# A relative part of 25 %: our scenes and samples are not the paper's, so we ask
# only for agreement to about a quarter. A floor tied to the paper's printed
# precision, so that a small printed value is not judged to its rounding:
# Table 2 prints two decimals (floor 0.02); Table 3 prints one (supports and s_g
# within 0.1, noise ratios at least 0.05).
TABLE2_RELATIVE, TABLE2_FLOOR = 0.25, 0.02
TABLE3_VALUE_TOLERANCE = 0.1
TABLE3_NOISE_RELATIVE, TABLE3_NOISE_FLOOR = 0.25, 0.05
# Eq 36: a within 0.1; b within 0.75, since b shifts by -mean(ln N) = -7.25 (the
# paper's N = 500..4000) times any change of a.
EQ36_TOLERANCE = {"a": 0.1, "b": 0.75}


def _floored(paper: float, relative: float, floor: float) -> float:
    """The absolute tolerance ``max(relative |paper|, floor)``."""
    return max(relative * abs(paper), floor)


def _table2_claims(t2: pd.DataFrame) -> list:
    """One claim per Table 2 cell the paper gives: our mean of the unflagged datasets."""
    rows = []
    for _, r in t2.iterrows():
        for name, ours, paper, flagged in ((r["param"], r["value_mean"], r.get("paper_value"), "flagged_value"),
                                           ("noise_ratio", r["noise_ratio_mean"], r.get("paper_noise_ratio"),
                                            "flagged_noise_ratio")):
            if paper is None or not np.isfinite(paper):
                continue
            used = int(r["datasets"]) - int(r[flagged])
            rows.append(claim_row(f"table2.{r['kernel']}.N{int(r['n'])}.{r['criterion']}.{name}", "Table 2", paper,
                                  ours, _floored(paper, TABLE2_RELATIVE, TABLE2_FLOOR), "absolute",
                                  f"mean of {used} unflagged of {int(r['datasets'])} datasets; "
                                  f"tolerance max({TABLE2_RELATIVE:.0%} of paper, {TABLE2_FLOOR:g})"))
    return rows


def _table3_claims(t3: pd.DataFrame, paper_t3: pd.DataFrame) -> list:
    """Table 3: each kernel's recommended value (where the paper gives one) and noise ratio."""
    rows, ours = [], t3.set_index("kernel")
    for _, r in paper_t3.iterrows():
        k = r["kernel"]
        if k not in ours.index:
            continue
        if np.isfinite(r["value"]):
            rows.append(claim_row(f"table3.{k}.{r['param']}", "Table 3", r["value"], ours.loc[k, "value"],
                                  TABLE3_VALUE_TOLERANCE, "absolute", ours.loc[k, "rule"]))
        tol = _floored(r["noise_ratio"], TABLE3_NOISE_RELATIVE, TABLE3_NOISE_FLOOR)
        rows.append(claim_row(f"table3.{k}.noise_ratio", "Table 3", r["noise_ratio"], ours.loc[k, "noise_ratio"],
                              tol, "absolute", f"tolerance max({TABLE3_NOISE_RELATIVE:.0%} of paper, "
                                               f"{TABLE3_NOISE_FLOOR:g})"))
    return rows


def _eq36_claims(eq36: tuple, paper_eq36: tuple) -> list:
    notes = {"a": "least squares ln ls = a ln N + b, Table 2 ks means, both criteria",
             "b": "b shifts by -7.25 x any change of a"}
    return [claim_row(f"eq36.{c}", "eq 36", paper, ours, EQ36_TOLERANCE[c], "absolute", notes[c])
            for c, paper, ours in zip("ab", paper_eq36, eq36)]


def _stability_claim(t2: pd.DataFrame, stable: pd.Series) -> list:
    """Section 5.1: the Table 2 cell of ``stable.kernel`` farthest from ``stable.value`` within ``plus_minus``."""
    cells = t2[t2["kernel"] == stable["kernel"]]
    if not (len(cells) and cells["value_mean"].notna().any()):
        return []
    worst = cells.loc[(cells["value_mean"] - stable["value"]).abs().idxmax()]
    return [claim_row(f"{stable['param']}_near_{stable['value']:g}", stable["source"], stable["value"],
                      worst["value_mean"], stable["plus_minus"], "absolute",
                      f"{stable['kernel']} cell farthest from {stable['value']:g} (N = {int(worst['n'])}, "
                      f"{worst['criterion']}); cells span {cells['value_mean'].min():.3f}-"
                      f"{cells['value_mean'].max():.3f}; tolerance: the paper's ± {stable['plus_minus']:g}")]


def holds_ranking(order: list, paper_ranking: pd.DataFrame) -> bool:
    """Whether kernels ``order``-ed best to worst put the paper's ``best`` kernels first and ``worst`` last."""
    best = set(paper_ranking.loc[paper_ranking["place"] == "best", "kernel"])
    worst = set(paper_ranking.loc[paper_ranking["place"] == "worst", "kernel"])
    return set(order[: len(best)]) == best and set(order[len(order) - len(worst):]) == worst


def _ranking_claim(recon: pd.DataFrame, scene: str, n: int, paper_ranking: pd.DataFrame) -> list:
    """Figure 5: 1 when the paper's ranking holds for ``(scene, n)``, else 0; the other cases in the note."""
    if not len(recon):
        return []
    order = ranking(recon, n, scene)
    cases = recon[["n", "scene"]].drop_duplicates().itertuples(index=False)
    held = [holds_ranking(ranking(recon, nn, sc), paper_ranking) for nn, sc in cases]
    return [claim_row("figure5.ranking", paper_ranking["source"].iloc[0], 1.0,
                      float(holds_ranking(order, paper_ranking)), 0.0, "absolute",
                      f"{scene}, N = {n}: " + " < ".join(order) + f" (RMSE); the paper's ordering holds in "
                      f"{sum(held)} of {len(held)} (scene, N) cases")]


def learning_claims(t2: pd.DataFrame, t3: pd.DataFrame, eq36: tuple, recon: pd.DataFrame, scene: str, n: int,
                    *, paper_table3: pd.DataFrame, paper_eq36: tuple, paper_stability: pd.Series,
                    paper_ranking: pd.DataFrame) -> pd.DataFrame:
    """Claims of Sections 5.1-5.2: Table 2 cells, Table 3, eq 36, the stable ``s_g``, the Figure 5 ranking.

    Ours: ``t2`` (:func:`table2`, with the paper's Table 2 merged in), ``t3``
    (:func:`recommend`), our eq 36 fit ``(a, b)``, ``recon``
    (:func:`reconstruction_summary`) and the Figure 5 case ``(scene, n)``.
    The paper's: the readers of :mod:`gpreport.paper_values` (``table3``,
    ``eq36``, ``sg_stability``, ``figure5``). Tolerances: the constants above.
    """
    rows = (_table2_claims(t2) + _table3_claims(t3, paper_table3) + _eq36_claims(eq36, paper_eq36)
            + _stability_claim(t2, paper_stability) + _ranking_claim(recon, scene, n, paper_ranking))
    return claims_frame(rows)
