"""reports/scene_statistics.{csv,md,png}: every scene's statistics beside the real-probe ranges."""
import json

from gpreport.scene_statistics import read_real_probes, statistics_figure, statistics_markdown, statistics_table
from gpreport.skipped_scenes import skipped_note
from gpstudy.io import atomic_write_text, save_figure, script_logging

log = script_logging(snakemake)
c = snakemake.params.statistics
records, skipped = {}, {}  # skipped: the degenerate scenes, which have no statistics
for path in snakemake.input.scenes:
    rec = json.load(open(path))
    if "degenerate" in rec:
        skipped[rec["scene"]] = rec["degenerate"]
    else:
        records[rec.pop("scene")] = rec
probes = read_real_probes(snakemake.input.probes)
table = statistics_table(records)
atomic_write_text(snakemake.output.csv, table.to_csv(index=False))
definitions = (f"Linear luminance. Spectrum C_l by pixel quadrature (exact pixel solid angles) of the map "
               f"area-averaged to {2 * c['spectrum_height']}x{c['spectrum_height']}; slope: least squares of "
               f"ln C_l on ln l over l = {c['slope_range'][0]}..{c['slope_range'][1]}; high-frequency fraction: "
               f"sum C_l over l = {c['high_from']}..{c['lmax']} / sum over l = 1..{c['lmax']}; peak/median and the "
               f"share of the power in the brightest {100 * c['brightest_fraction']:g} % of the solid angle at the "
               "map's resolution. Source-dominated: fraction > 0.3 and slope > -0.5.")
atomic_write_text(snakemake.output.md, statistics_markdown(table, probes, definitions) + skipped_note(skipped))
save_figure(statistics_figure(records, probes, c["slope_range"]), snakemake.output.png)
log.info("scene statistics of %d scenes:\n%s", len(table), table.to_string())
