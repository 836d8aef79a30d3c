"""Figure 4: contours of the profiled log likelihood (top) and RMSE (bottom) per kernel, both optima marked."""
import numpy as np

from gpreport.learning_plots import figure4_figure
from gpstudy.io import save_figure, script_logging

log = script_logging(snakemake)
grids = [dict(np.load(f)) for f in snakemake.input]
fig = figure4_figure(grids)
save_figure(fig, snakemake.output.png)
save_figure(fig, snakemake.output.pdf)
log.info("figure 4: %d kernels", len(grids))
