"""Figure 1(a): the covariance functions against the geodesic angle."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from gpcore import kernels
from gpstudy.io import save_figure, script_logging

log = script_logging(snakemake)
theta = np.linspace(0.0, np.pi, 721)
r = 2.0 * np.sin(theta / 2.0)  # eq 6
fig, ax = plt.subplots(figsize=(6, 4))
for spec in snakemake.params.kernels:
    k = kernels.make(**spec)
    ax.plot(np.degrees(theta), k(r), label=repr(k))
ax.axhline(0.0, color="0.6", lw=0.5)
ax.set(xlabel="geodesic angle theta (degrees)", ylabel="k(theta)", title="Covariance functions on S^2 (Figure 1a)")
ax.legend(fontsize=8)
save_figure(fig, snakemake.output.png)
log.info("figure 1 with %d kernels", len(snakemake.params.kernels))
