"""Claims of Sections 5.1-5.2 (Table 2 cells, Table 3, eq 36, Figure 5 ranking, sg near 1.5)."""
import json

import pandas as pd

from gpreport.learning_tables import learning_claims
from gpstudy.io import atomic_write_text, script_logging

log = script_logging(snakemake)
i, p = snakemake.input, snakemake.params
eq = json.loads(open(i.eq36).read())
claims = learning_claims(pd.read_csv(i.table2), pd.read_csv(i.table3), pd.read_csv(i.paper_table3),
                         (eq["a"], eq["b"]), pd.read_csv(i.figure5), p.scene, p.n)
atomic_write_text(snakemake.output[0], claims.to_csv(index=False))
log.info("%d claims: %s", len(claims), claims["verdict"].value_counts().to_dict())
