"""Eq 36: least-squares fit ls = exp(a ln N + b) to our ks values, against the paper's a = -0.46, b = 0.56."""
import numpy as np
import pandas as pd

from gpreport.learning_plots import eq36_figure
from gpreport.learning_tables import PAPER_EQ36, eq36_fits
from gpstudy.io import atomic_write_json, atomic_write_text, save_figure, script_logging

log = script_logging(snakemake)
ours, paper = pd.read_csv(snakemake.input.table2), pd.read_csv(snakemake.input.paper)
fits = eq36_fits(ours, paper)
primary = fits[(fits["source"] == "ours") & (fits["fit_to"] == "both")].iloc[0]
if not np.isfinite([primary["a"], primary["b"]]).all():
    raise ValueError("eq 36: our ks values do not support a fit (every ks cell flagged?)")
atomic_write_text(snakemake.output.csv, fits.to_csv(index=False))
md = ["# Eq 36: ls = exp(a ln N + b) fitted to the ks values of Table 2", "",
      f"Ours (both criteria, the primary fit used by Table 3): a = {primary['a']:.3f}, b = {primary['b']:.3f}; "
      f"paper: a = {PAPER_EQ36[0]}, b = {PAPER_EQ36[1]}.", "", fits.to_markdown(index=False, floatfmt=".3f"), ""]
atomic_write_text(snakemake.output.md, "\n".join(md))
atomic_write_json(snakemake.output.json, {"a": primary["a"], "b": primary["b"], "fit_to": "both"})
fig = eq36_figure(ours, paper, (primary["a"], primary["b"]))
save_figure(fig, snakemake.output.png)
save_figure(fig, snakemake.output.pdf)
log.info("eq 36: a = %.3f, b = %.3f (paper %.2f, %.2f)", primary["a"], primary["b"], *PAPER_EQ36)
