"""reports/claims_by_condition.{csv,md,png}: the claim x condition matrix of verdicts (conditions.smk)."""
import pandas as pd
import yaml

from gpreport.conditions import conditions_figure, conditions_markdown, verdict_counts, verdict_matrix
from gpstudy.io import atomic_write_text, save_figure, script_logging

log = script_logging(snakemake)
p = snakemake.params
matrix = verdict_matrix({name: pd.read_csv(path) for name, path in p.conditions.items()})
counts = verdict_counts(matrix)
atomic_write_text(snakemake.output.csv, matrix.to_csv())
scale = ("Each condition is the whole claims pipeline rerun on the run's config with `conditions.scale` "
         f"merged in ({yaml.safe_dump(p.scale, default_flow_style=True, width=10**6).strip()}) and the "
         "condition's overlay on top; every condition's run is in conditions/<name>/.")
atomic_write_text(snakemake.output.md, conditions_markdown(matrix, p.overlays, p.notes, scale))
save_figure(conditions_figure(matrix, counts), snakemake.output.png)
log.info("%d claims under %d conditions; verdicts per condition:\n%s", len(matrix), len(matrix.columns),
         counts.to_string())
