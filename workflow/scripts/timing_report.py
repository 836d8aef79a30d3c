"""The run-time-against-error report: reports/timing.md, the three plots and the CSVs behind them."""
import json

from gpreport.timing_plots import learning_figure, regression_figure, sh_figure
from gpreport.timing_tables import read_timing, timing_markdown
from gpstudy.io import atomic_write_text, save_figure, script_logging

log = script_logging(snakemake)
i, o = snakemake.input, snakemake.output
frames = {study: read_timing(i[study], study) for study in ("sh", "regression", "learning")}
infos = {}
for path in i.machine:
    with open(path) as f:
        infos[path.rsplit("/", 1)[-1].removesuffix(".json")] = json.load(f)
for study, df in frames.items():
    atomic_write_text(o[f"{study}_csv"], df.to_csv(index=False))
save_figure(sh_figure(frames["sh"]), o.sh_png)
save_figure(regression_figure(frames["regression"]), o.regression_png)
save_figure(learning_figure(frames["learning"]), o.learning_png)
atomic_write_text(o.md, timing_markdown(frames["sh"], frames["regression"], frames["learning"], infos))
log.info("timing report: %s rows", {k: len(v) for k, v in frames.items()})
