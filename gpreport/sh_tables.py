"""Tables, figures and claims of the SH study (Section 5.3).

Builders for the report outputs from the arrays of
:func:`gpstudy.sh_study.run_study`: Figure 6 (table, markdown, plot), the
samples-needed table, the reference's own error and the Section 5.3 claims.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from gpcore.metrics import error_ratio_curves, relative_error
from gpstudy.sh_study import METHODS, STATUS

from .claims import claim_row, claims_frame

__all__ = [
    "figure6_table",
    "samples_needed_table",
    "reference_error_row",
    "sh_claims",
    "study_summary",
    "figure6_markdown",
    "samples_markdown",
    "figure6_plot",
]


def _flagged(n, status, n_min, n_max) -> str:
    """A sample count for a table: the number, or ``<=n_min`` / ``>n_max`` for a flagged search."""
    return {0: f"{int(n)}", 1: f"<={n_min}", 2: f">{n_max}", 3: "not searched"}[int(status)]


def figure6_table(res, scenes) -> pd.DataFrame:
    """Rows ``(scene, target, L)`` with the GP's ``n``, every ``Er`` there and ``E`` (eq 40).

    ``E_ipi`` is eq 40 for IPI; ``D_lsq`` is the *signed* ``100 (Er_LSQ -
    Er_GP) / Er_GP``. Both are empty unless the GP's search status is
    ``found``. Rows with ``scene = "mean"`` average the found scenes and count them.
    """
    n, status, er = res["n_needed"][0], res["status"][0], res["er_at_gp_n"]
    S, nL, T = n.shape
    s, j, t = (a.ravel() for a in np.meshgrid(np.arange(S), np.arange(nL), np.arange(T), indexing="ij"))
    found = status[s, j, t] == 0
    gp, ipi, lsq = (er[m, s, j, t] for m in range(3))
    with np.errstate(invalid="ignore", divide="ignore"):
        df = pd.DataFrame({
            "scene": np.asarray(scenes)[s], "target": res["targets"][t], "L": res["L"][j],
            "n_gp": n[s, j, t], "status": np.asarray(STATUS)[status[s, j, t]],
            "er_gp": gp, "er_ipi": ipi, "er_lsq": lsq,
            "E_ipi": np.where(found, relative_error(ipi, gp), np.nan),
            "D_lsq": np.where(found, 100.0 * (lsq - gp) / gp, np.nan),
        })
    ok = df[df["status"] == "found"]
    mean = ok.groupby(["target", "L"], as_index=False)[["n_gp", "er_gp", "er_ipi", "er_lsq", "E_ipi", "D_lsq"]].mean()
    mean["scenes_found"] = ok.groupby(["target", "L"]).size().to_numpy()
    mean["scene"], mean["status"] = "mean", "found"
    full = pd.MultiIndex.from_product([res["targets"], res["L"]], names=["target", "L"]).to_frame(index=False)
    mean = full.merge(mean, on=["target", "L"], how="left").fillna({"scene": "mean", "scenes_found": 0, "status": "none found"})
    return pd.concat([mean, df], ignore_index=True)[["scene", "target", "L", "n_gp", "status", "scenes_found", "er_gp", "er_ipi", "er_lsq", "E_ipi", "D_lsq"]]


def samples_needed_table(res, scenes, degrees) -> pd.DataFrame:
    """Per scene (and ``mean`` over scenes) the ``n`` each method needs, at ``degrees`` and each target.

    ``n_<method>`` is the lattice ``n`` (``-1`` above ``n_max``), ``status_<method>``
    its search status; the mean row is the mean over scenes only when every
    scene's search found it (otherwise empty, with ``scenes_found`` telling how many).
    """
    degrees = [int(L) for L in degrees if 1 <= L <= res["L"][-1]]
    rows = []
    for L in degrees:
        j = L - 1
        for t, target in enumerate(res["targets"]):
            per = []
            for s, scene in enumerate(scenes):
                row = {"scene": scene, "L": L, "target": target}
                for m, name in enumerate(METHODS):
                    row[f"n_{name}"] = int(res["n_needed"][m, s, j, t])
                    row[f"status_{name}"] = STATUS[int(res["status"][m, s, j, t])]
                per.append(row)
            mean = {"scene": "mean", "L": L, "target": target}
            for name in METHODS:
                found = [r[f"n_{name}"] for r in per if r[f"status_{name}"] == "found"]
                mean[f"n_{name}"] = float(np.mean(found)) if len(found) == len(per) else np.nan
                mean[f"status_{name}"] = "found" if len(found) == len(per) else f"{len(found)} of {len(per)} found"
                mean[f"scenes_found_{name}"] = len(found)
            rows += [mean] + per
    df = pd.DataFrame(rows)
    both = (df["status_gp"] == "found") & (df["status_ipi"] == "found")
    df["ratio_ipi_gp"] = np.where(both, df["n_ipi"] / df["n_gp"].where(both, 1), np.nan)
    return df


def reference_error_row(scene, reference, exact, n, targets) -> dict:
    """The reference's own error: ``Er`` of the QMC reference against the exact quadrature, every L."""
    er = error_ratio_curves(reference, exact)[1:]
    return {
        "scene": scene, "reference_samples": int(n), "L_max": len(er),
        "er_ref_max_over_L": float(er.max()), "er_ref_at_L_max": float(er[-1]),
        "smallest_target": float(min(targets)), "ratio_to_smallest_target": float(er.max() / min(targets)),
    }


# Our tolerances on the Section 5.3 claims (the paper gives none).
# E (eq 40) is a ratio of two small errors, so it moves a lot with the scenes: 50 % (relative).
E_RELATIVE = 0.5
# Sample counts, and their IPI / GP ratio: 25 % (relative), since our scenes are not the paper's.
COUNT_RELATIVE = 0.25
# "E increases with L": the Spearman rank correlation of E with L within 0.2 of 1,
# which lets the scene-mean curve dip at a few L.
RANK_CORRELATION = 0.2
# "eq 35 equals the Wigner-D rotation": a relative difference of 1e-10, far above
# double-precision rounding and far below any error in the rotation.
ROTATION_EQUAL = 1e-10
SOURCE = "Section 5.3"


def _at(table, target, L, col):
    """``table[(target, L), col]`` of a table indexed by ``(target, L)``; NaN when absent or empty."""
    key = (float(target), int(L))
    return float(table.loc[key, col]) if key in table.index and pd.notna(table.loc[key, col]) else np.nan


def _published_claims(mean6, means, samples, paper) -> list:
    """The paper's numbers: E of IPI at (target, L), sample counts per method and their IPI / GP ratio."""
    rows = []
    for _, p in paper.iterrows():
        tgt, L = float(p["target"]), int(p["L"])
        if p["quantity"] == "E_ipi":
            found = _at(mean6, tgt, L, "scenes_found")
            rows.append(claim_row(f"figure6.E_ipi.L{L}.Er{tgt:.1%}", SOURCE, p["value"], _at(mean6, tgt, L, "E_ipi"),
                                  E_RELATIVE, "relative", f"mean over the {0 if np.isnan(found) else int(found)} "
                                                           f"scenes whose GP reached Er={tgt:.1%}"))
        else:
            m = p["method"]
            found = _at(means, tgt, L, f"scenes_found_{m}")
            note = (f"L = {L} not in the table (table_degrees / lmax)" if np.isnan(found) else
                    f"mean n over scenes, only when all found ({found:.0f} of "
                    f"{len(samples['scene'].unique()) - 1} found)")
            rows.append(claim_row(f"samples.{m}.L{L}.Er{tgt:.1%}", SOURCE, p["value"], _at(means, tgt, L, f"n_{m}"),
                                  COUNT_RELATIVE, "relative", note))
    for (tgt, L), grp in paper[paper["quantity"] == "n"].groupby(["target", "L"]):
        val = grp.set_index("method")["value"]
        if {"gp", "ipi"} <= set(val.index):
            rows.append(claim_row(f"samples.ratio_ipi_gp.L{int(L)}.Er{tgt:.1%}", SOURCE, float(val["ipi"] / val["gp"]),
                                  _at(means, tgt, L, "ratio_ipi_gp"), COUNT_RELATIVE, "relative",
                                  "n_IPI / n_GP of the scene means"))
    return rows


def _statement_claims(fig6, mean6, samples, paper) -> list:
    """The paper's statements, each encoded as a number that is 1 when it holds (a fraction, an indicator)."""
    rows = []
    per = samples[samples["scene"] != "mean"]
    for (tgt, L), grp in per[per["L"] == per["L"].max()].groupby(["target", "L"]):
        ipi_ok = grp[grp["status_ipi"] == "found"]
        fewer = (ipi_ok["status_gp"] == "below_n_min") | ((ipi_ok["status_gp"] == "found")
                                                          & (ipi_ok["n_gp"] < ipi_ok["n_ipi"]))
        rows.append(claim_row(f"samples.gp_fewer_than_ipi.L{int(L)}.Er{tgt:.1%}", SOURCE, 1.0,
                              float(fewer.mean()) if len(ipi_ok) else np.nan, 0.0, "absolute",
                              f"fraction of the {len(ipi_ok)} scenes where IPI reached the target in which the GP "
                              "needed fewer samples"))
    found = fig6[(fig6["scene"] != "mean") & (fig6["status"] == "found")]
    rows.append(claim_row("figure6.ipi_worse_than_gp", SOURCE, 1.0,
                          float((found["er_ipi"] > found["er_gp"]).mean()) if len(found) else np.nan, 0.0,
                          "absolute", "fraction of (scene, L, target) with Er_IPI > Er_GP at the GP's n "
                                      "('always larger')"))
    for tgt, grp in mean6.reset_index().groupby("target"):
        g = grp.dropna(subset=["E_ipi"])
        rho = float(g["E_ipi"].rank().corr(g["L"].rank())) if len(g) > 2 else np.nan
        rows.append(claim_row(f"figure6.E_increases_with_L.Er{tgt:.1%}", SOURCE, 1.0, rho, RANK_CORRELATION,
                              "absolute", "Spearman rank correlation of the scene-mean E with L"))
    targets = sorted(mean6.index.get_level_values(0).unique())
    for L in sorted(paper.loc[paper["quantity"] == "E_ipi", "L"].unique()):  # where the paper gives E per target
        E = [_at(mean6, t, L, "E_ipi") for t in targets]
        ordered = float(np.all(np.diff(E) > 0)) if len(E) > 1 and not np.any(np.isnan(E)) else np.nan
        rows.append(claim_row(f"figure6.E_grows_with_target.L{int(L)}", SOURCE, 1.0, ordered, 0.0, "absolute",
                              " < ".join(f"E({t:.1%})" for t in targets) + f" at L = {int(L)}"))
    return rows


def _rotation_claims(rotation) -> list:
    """Eq 35 equals the Wigner-D rotation (to rounding) and is faster than it at the largest L."""
    if not len(rotation):
        return []
    diff = float(rotation[["rel_diff_eq35_vs_recursion", "rel_diff_eq35_vs_quadrature"]].to_numpy().max())
    last = rotation.iloc[-1]
    speed = float(last["ms_per_rotation_recursion"] / last["ms_per_rotation_eq35"])
    return [claim_row("rotation.eq35_equals_wigner", SOURCE, 0.0, diff, ROTATION_EQUAL, "absolute",
                      f"largest |c_eq35 - D(R) c*| / |c*| over L = {', '.join(map(str, rotation['L']))}"),
            claim_row(f"rotation.eq35_faster_than_wigner.L{int(last['L'])}", SOURCE, 1.0, speed, 0.0, "greater",
                      "time(Ivanic-Ruedenberg D(R) c) / time(eq 35); the paper claims > 1")]


def sh_claims(fig6: pd.DataFrame, samples: pd.DataFrame, rotation: pd.DataFrame, paper: pd.DataFrame) -> pd.DataFrame:
    """The Section 5.3 claims from the three report tables and the paper's numbers.

    ``paper``: :func:`gpreport.paper_values.figure6` (``quantity, target, L,
    method, value``). The published numbers are judged relatively (:data:`E_RELATIVE`,
    :data:`COUNT_RELATIVE`); the qualitative statements are encoded as a
    fraction or indicator that is 1 when the statement holds.
    """
    mean6 = fig6[fig6["scene"] == "mean"].set_index(["target", "L"])
    means = samples[samples["scene"] == "mean"].set_index(["target", "L"])
    rows = (_published_claims(mean6, means, samples, paper) + _statement_claims(fig6, mean6, samples, paper)
            + _rotation_claims(rotation))
    return claims_frame(rows)


def study_summary(res, scenes) -> dict:
    """JSON-able summary of :func:`run_study`: evaluations, statuses, re-crossings, jitter, time."""
    status = np.asarray(res["status"])
    return {
        "scenes": list(scenes),
        "lattice_points": int(len(res["lattice"])),
        "evaluations_gp_ipi": int(len(res["evaluated_n"])),
        "evaluations_lsq": int(len(res["evaluated_n_lsq"])),
        "evaluated_n": [int(n) for n in res["evaluated_n"]],
        "evaluated_n_lsq": [int(n) for n in res["evaluated_n_lsq"]],
        "status_counts": {m: {s: int((status[i] == k).sum()) for k, s in enumerate(STATUS)} for i, m in enumerate(METHODS)},
        "combinations_with_recrossings": int((np.asarray(res["recrossings"]) > 0).sum()),
        "max_relative_jitter": float(np.nanmax(res["jitter"])) if len(res["jitter"]) else 0.0,
        "seconds_per_method": {m: float(np.sum(res["timing_s"][res["timing_method"] == m])) for m in METHODS},
    }


def figure6_markdown(table: pd.DataFrame, paper: pd.DataFrame) -> str:
    """Figure 6 numbers: the paper's values of E beside ours, then the scene means at every L."""
    mean = table[table["scene"] == "mean"]
    lines = ["# Figure 6: E of IPI (and least squares) relative to the GP", "",
             "E = |Er_IPI - Er_GP| / Er_GP x 100 (eq 40) at the n where Er_GP reaches the target; "
             "D_lsq = 100 (Er_LSQ - Er_GP) / Er_GP (signed).", "", "## Paper (text of Section 5.3) versus ours", ""]
    rows = []
    for _, p in paper[paper["quantity"] == "E_ipi"].iterrows():
        ours = mean[(np.isclose(mean["target"], p["target"])) & (mean["L"] == p["L"])]
        per = table[(table["scene"] != "mean") & np.isclose(table["target"], p["target"]) & (table["L"] == p["L"])]
        rows.append({"target Er_GP": f"{p['target']:.1%}", "L": int(p["L"]), "paper E (%)": p["value"],
                     "ours E (%), scene mean": ours["E_ipi"].iloc[0] if len(ours) else np.nan,
                     "ours, min-max over scenes": f"{per['E_ipi'].min():.3g} - {per['E_ipi'].max():.3g}" if len(per) else "",
                     "scenes found": int(ours["scenes_found"].iloc[0]) if len(ours) else 0})
    lines += [pd.DataFrame(rows).to_markdown(index=False, floatfmt=".3g"), "", "## Scene means at every L", ""]
    wide = mean.pivot(index="L", columns="target", values=["E_ipi", "D_lsq", "n_gp"])
    wide.columns = [f"{a} @ {b:.1%}" for a, b in wide.columns]
    lines += [wide.reset_index().to_markdown(index=False, floatfmt=".3g"), ""]
    return "\n".join(lines)


def samples_markdown(table: pd.DataFrame, n_min: int, n_max: int) -> str:
    """The samples-needed table with ``<=n_min`` / ``>n_max`` for searches that did not bracket."""
    out = table[["scene", "L", "target"]].copy()
    out["target"] = out["target"].map(lambda t: f"{t:.1%}")
    codes = {s: k for k, s in enumerate(STATUS)}
    for m in METHODS:
        cells = []
        for n, st, scene in zip(table[f"n_{m}"], table[f"status_{m}"], table["scene"]):
            if scene == "mean":  # a mean over scenes, or how many scenes were found
                cells.append(f"{n:.0f}" if pd.notna(n) else st)
            else:
                cells.append(_flagged(n, codes[st], n_min, n_max))
        out[m.upper()] = cells
    # the ratio only where both searches bracketed n; a bound where the GP met the target at n_min
    bound = (table["status_gp"] == "below_n_min") & (table["status_ipi"] == "found")
    out["IPI/GP"] = [f">={i / n_min:.3g}" if b else ("" if pd.isna(r) else f"{r:.3g}")
                     for r, b, i in zip(table["ratio_ipi_gp"], bound, table["n_ipi"])]
    head = ["# Samples needed to reach a target Er (eq 39)", "",
            f"Sample counts on a geometric lattice from {n_min} to {n_max}; '<={n_min}' = reached at the "
            f"smallest n searched, '>{n_max}' = not reached. Scene 'mean' = mean over scenes (only when "
            "every scene reached it).", ""]
    return "\n".join(head + [out.to_markdown(index=False, floatfmt=".3g"), ""])


def figure6_plot(table: pd.DataFrame, paper: pd.DataFrame):
    """Figure 6 as in the paper (left: E of IPI) plus least squares (right: signed D_lsq)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharex=True)
    colours = ["tab:red", "tab:green", "tab:blue", "tab:purple", "tab:orange"]
    for k, tgt in enumerate(sorted(table["target"].unique())):
        col = colours[k % len(colours)]
        sub = table[np.isclose(table["target"], tgt)]
        for ax, key in zip(axes, ("E_ipi", "D_lsq")):
            for scene, grp in sub[sub["scene"] != "mean"].groupby("scene"):
                ax.plot(grp["L"], grp[key], color=col, alpha=0.2, lw=0.8)
            m = sub[sub["scene"] == "mean"]
            ax.plot(m["L"], m[key], color=col, lw=2, label=f"Er_GP = {tgt:.1%}")
        pv = paper[(paper["quantity"] == "E_ipi") & np.isclose(paper["target"], tgt)]
        axes[0].plot(pv["L"], pv["value"], "*", color=col, ms=12, mec="k", label=f"paper, {tgt:.1%}" if len(pv) else None)
    # logarithmic: across scenes E spans orders of magnitude (IPI with n < (L+1)^2 aliases badly)
    axes[0].set(xlabel="L", ylabel="E (%), eq 40", title="IPI relative to GP (Figure 6)", yscale="log")
    axes[1].set(xlabel="L", ylabel="100 (Er_LSQ - Er_GP) / Er_GP (%)", title="Least squares relative to GP")
    axes[1].set_yscale("symlog", linthresh=1.0)
    axes[1].axhline(0.0, color="k", lw=0.5)
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    return fig
