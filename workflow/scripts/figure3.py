"""Figure 3: Legendre coefficients a_l of each kernel (eqs 17-21) and their asymptotic slopes."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from gpcore import kernels, spectral
from gpreport.claims import verdict
from gpstudy.io import atomic_write_text, save_figure, script_logging

log = script_logging(snakemake)
p = snakemake.params
lmin, lfit = p.slope_range
rows, top, fig = [], 0.0, plt.figure(figsize=(6, 4.5))
ax = fig.gca()
for spec in p.kernels:
    k = kernels.make(**spec)
    a = spectral.legendre_coefficients(k, p.lmax)
    l, top = np.arange(1, p.lmax + 1), max(top, a.max())
    ax.loglog(l, np.where(a[1:] > 0, a[1:], np.nan), label=repr(k))
    beta = spectral.asymptotic_slope(a, lmin, lfit) if np.all(a[lmin : lfit + 1] > 0) else np.inf
    rows.append({"kernel": repr(k), "name": k.name, "beta": beta, **spectral.paper_slope(k)})
ax.set(xlabel="degree l", ylabel="a_l", title="Spectral densities (Figure 3)", ylim=(1e-14, 10 * top))
ax.legend(fontsize=8)
save_figure(fig, snakemake.output.png)
table = pd.DataFrame(rows)
atomic_write_text(snakemake.output.csv, table.to_csv(index=False))
claims = pd.DataFrame(
    [
        {"claim": f"asymptotic slope of {r['kernel']} over l in [{lmin}, {lfit}]", "source": "Section 4.1, Figure 3",
         "paper": r["paper_beta"], "reproduced": round(r["beta"], 3), "tolerance": r["tolerance"],
         "verdict": verdict(r["paper_beta"], r["beta"], r["tolerance"], relative=False), "note": r["paper_text"]}
        for r in rows if np.isfinite(r["paper_beta"])
    ]
)
atomic_write_text(snakemake.output.claims, claims.to_csv(index=False))
log.info("slopes: %s", {r["kernel"]: round(r["beta"], 3) for r in rows})
