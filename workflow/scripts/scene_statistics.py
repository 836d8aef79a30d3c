"""Luminance statistics of one scene (gpcore.scene_statistics): spectrum, slope, peak, brightest share, histogram."""
from data_synth.exr import read_rgb
from gpcore.equirect import luminance
from gpcore.scene_statistics import map_statistics
from gpstudy.io import atomic_write_json, script_logging

log = script_logging(snakemake)
c = snakemake.params.statistics
rec = map_statistics(luminance(read_rgb(snakemake.input[0])), spectrum_height=c["spectrum_height"], lmax=c["lmax"],
                     slope_range=c["slope_range"], high_from=c["high_from"], brightest=c["brightest_fraction"])
atomic_write_json(snakemake.output[0], {"scene": snakemake.wildcards.scene, **rec})
log.info("%s: slope %.2f, high-frequency fraction %.3f, peak/median %.3g, brightest %.3g%% holds %.3f%s",
         snakemake.wildcards.scene, rec["slope"], rec["high_frequency_fraction"], rec["peak_to_median"],
         100 * c["brightest_fraction"], rec["brightest_share"], " (source-dominated)" if rec["source_dominated"] else "")
