"""The reference coefficients' own error (QMC against the exact quadrature of the map), per scene."""
import numpy as np
import pandas as pd

from gpreport import sh_tables
from gpstudy.io import atomic_write_text, script_logging

log = script_logging(snakemake)
rows = []
for path in snakemake.input:  # each reference file names its scene
    with np.load(path) as ref:
        rows.append(sh_tables.reference_error_row(str(ref["scene"]), ref["coefficients"], ref["exact"], ref["n"],
                                                  snakemake.params.targets))
table = pd.DataFrame(rows)
atomic_write_text(snakemake.output.csv, table.to_csv(index=False))
atomic_write_text(snakemake.output.md, "# Error of the QMC reference coefficients\n\n" + table.to_markdown(index=False, floatfmt=".3g") + "\n")
log.info("largest reference error %.3g (smallest target %.3g)", table["er_ref_max_over_L"].max(), min(snakemake.params.targets))
