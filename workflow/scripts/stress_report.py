"""The numerical stress study's report: reports/stress.md (tables) and reports/stress.png (heat map)."""
from gpreport.stress_plots import heatmap_figure
from gpreport.stress_tables import heatmap_grid, read_stress, stress_markdown
from gpstudy.io import atomic_write_text, save_figure, script_logging

log = script_logging(snakemake)
df = read_stress(snakemake.input.csv)
atomic_write_text(snakemake.output.md, stress_markdown(df))
save_figure(heatmap_figure(heatmap_grid(df)), snakemake.output.png)
log.info("%d cases, worst digits lost %.1f", len(df), df["digits_lost"].max())
