"""Figure 6: E (eq 40) versus L for the three target errors, per scene and the fixed-membership median."""
import numpy as np

from gpreport import paper_values, sh_tables
from gpstudy.io import atomic_write_text, save_figure, script_logging

log = script_logging(snakemake)
res = dict(np.load(snakemake.input.study))
table = sh_tables.figure6_table(res, list(res["scenes"]))
paper = paper_values.figure6(snakemake.input.paper)
fig = sh_tables.figure6_plot(table, paper)
for key in ("png", "pdf"):
    save_figure(fig, snakemake.output[key])
atomic_write_text(snakemake.output.csv, table.to_csv(index=False))
atomic_write_text(snakemake.output.md,
                  sh_tables.figure6_markdown(table, paper) + sh_tables.band_limit_note(res, list(res["scenes"])))
median = table[table["scene"] == sh_tables.MEDIAN]
log.info("figure 6: %d rows; fixed members per target: %s", len(table),
         median.groupby("target")["members"].first().to_dict())
