"""Claims fragment of the SH study: the paper's Section 5.3 numbers and statements against ours."""
import numpy as np
import pandas as pd

from gpreport import paper_values, sh_claims
from gpstudy.io import atomic_write_text, script_logging

log = script_logging(snakemake)
i = snakemake.input
claims = sh_claims.sh_claims(pd.read_csv(i.figure6), pd.read_csv(i.samples), pd.read_csv(i.rotation),
                             pd.read_csv(i.rotation_times), paper_values.figure6(i.paper), dict(np.load(i.study)))
atomic_write_text(snakemake.output[0], claims.to_csv(index=False))
log.info("SH claims: %s", claims["verdict"].value_counts().to_dict())
