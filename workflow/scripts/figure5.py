"""Figure 5: the original map, the sample pattern and the four reconstructions with their RMSE (Table 3
hyperparameters); plus the reconstruction RMSE of every kernel, scene and N."""
import json

import numpy as np
import pandas as pd

from data_synth.exr import read_values
from gpcore import kernels
from gpcore.equirect import EquirectLookup, pixel_directions
from gpcore.metrics import rmse, solid_angle_rmse
from gpcore.regression import GaussianProcess
from gpreport.learning_plots import figure5_figure
from gpreport.learning_tables import ranking, reconstruction_summary
from gpstudy.io import atomic_write_text, save_figure, script_logging

log = script_logging(snakemake)
i, p = snakemake.input, snakemake.params
rows = pd.DataFrame([r for f in i.results for r in json.loads(open(f).read())["rows"]])
summary = reconstruction_summary(rows)
atomic_write_text(snakemake.output.csv, summary.to_csv(index=False))
wide = summary.pivot_table(index=["n", "scene"], columns="kernel", values="rmse").reset_index()
atomic_write_text(snakemake.output.md, "# Reconstruction RMSE (mean over rotations), Table 3 hyperparameters\n\n"
                  + wide.to_markdown(index=False, floatfmt=".4g") + "\n")
rec = json.loads(open(i.recommended).read())
h, w = p.image_resolution["height"], p.image_resolution["width"]
dirs = pixel_directions(h, w).reshape(-1, 3)
reference = EquirectLookup(read_values(i.scene, p.value))(dirs)
with np.load(i.samples) as z:
    X, t = z["dirs"], z["values"]
images = {}
for k in p.kernels:
    v = rec[k]["value_by_n"][str(p.n)]
    gp = GaussianProcess(kernels.make(k, **{rec[k]["param"]: v}), rec[k]["noise_ratio"], mean=p.mean).fit(X, t)
    f = gp.predict(dirs)
    images[k] = (f.reshape(h, w), rmse(f, reference), solid_angle_rmse(f, reference, h, w), rec[k]["param"], v,
                 rec[k]["noise_ratio"])
fig = figure5_figure(reference.reshape(h, w), X, images, p.scene, p.n)
save_figure(fig, snakemake.output.png)
save_figure(fig, snakemake.output.pdf)
log.info("figure 5 (%s, N=%d, rotation 0): %s; mean over rotations ranks %s", p.scene, p.n,
         {k: round(v[1], 5) for k, v in images.items()}, ranking(summary, p.n, p.scene))
