"""reports/sh_setting.{csv,md,png}: the paper's GP setting, each scene's MLE setting and the best swept one."""
import numpy as np
import pandas as pd

from gpreport import sh_setting_tables as tables
from gpstudy.io import atomic_write_text, save_figure, script_logging

log = script_logging(snakemake)
inp = snakemake.input
sweep = dict(np.load(inp.sweep))
scenes, param, paper = list(sweep["scenes"]), str(sweep["param"]), tuple(sweep["paper"])
learned = pd.read_csv(inp.learned).set_index("scene").loc[scenes].reset_index()
degrees = [int(L) for L in sweep["L"]]
study = tables.scene_columns(dict(np.load(inp.study)), scenes, inp.study)
mle_res = dict(np.load(inp.search))
if list(mle_res["scenes"]) != scenes:
    raise ValueError(f"{inp.search}: scenes {list(mle_res['scenes'])} differ from the sweep's {scenes}")
paper_values = pd.DataFrame({"scene": scenes, "value": paper[0], "noise_ratio": paper[1]})
figure6 = pd.concat([tables.figure6_rows(study, scenes, degrees, "paper", paper_values),
                     tables.figure6_rows(mle_res, scenes, degrees, "mle", learned)], ignore_index=True)
table = tables.setting_table(learned, tables.sweep_table(sweep, scenes, paper, learned), figure6)
atomic_write_text(snakemake.output.csv, table.to_csv(index=False))
steps = [f"{np.max(r['lattice'][1:] / r['lattice'][:-1]) - 1:.0%}" for r in (study, mle_res)]
note = (f"Lattice steps of n: paper setting (the SH study's search) <= {steps[0]}, MLE setting <= {steps[1]} "
        "(sh_study.setting_sweep.n_tolerance).")
atomic_write_text(snakemake.output.md, tables.setting_markdown(table, paper, param, note))
save_figure(tables.setting_plot(table, param), snakemake.output.png)
log.info("sh_setting: %d rows; medians over scenes:\n%s", len(table),
         tables.sweep_summary(table[table["part"] == "sweep"], param).groupby(["L", "n"])
         [["paper / IPI", "MLE / IPI", "best / IPI"]].median().to_string())
