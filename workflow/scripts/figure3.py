"""Figure 3: Legendre coefficients a_l of each kernel (eqs 17-21) and their asymptotic slopes."""
from gpcore import kernels, spectral
from gpreport import paper_values
from gpreport.spectral_tables import figure3_claims, figure3_figure, figure3_table
from gpstudy.io import atomic_write_text, save_figure, script_logging

log = script_logging(snakemake)
p = snakemake.params
paper = paper_values.figure3(snakemake.input.paper)
ks = [kernels.make(**spec) for spec in p.kernels]
coefficients = [spectral.legendre_coefficients(k, p.lmax) for k in ks]
save_figure(figure3_figure(ks, coefficients), snakemake.output.png)
table = figure3_table(ks, coefficients, p.slope_range, paper)
atomic_write_text(snakemake.output.csv, table.to_csv(index=False))
atomic_write_text(snakemake.output.claims, figure3_claims(table, p.slope_range, paper).to_csv(index=False))
log.info("slopes: %s", dict(zip(table["kernel"], table["beta"].round(3))))
