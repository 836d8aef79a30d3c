"""The jobs Snakemake printed in a run or dry run, for tests that check what each job declared."""
import re


def jobs(text):
    """Snakemake's output -> {job id: {"rule", "threads", "priority", "mem_mb", "runtime", "benchmark", "slurm_id"}}.

    Each job's block ("rule NAME:", then "jobid:", "threads:", "priority:", "resources:",
    "benchmark:" lines); ``threads`` 1 and ``priority`` 0 unless printed; ``benchmark`` and
    ``slurm_id`` only where printed (the latter by the SLURM executor: "Job N has been
    submitted with SLURM jobid M").
    """
    found, current = {}, None
    for line in text.splitlines():
        if m := re.match(r"(?:local)?rule (\w+):$", line):
            current = {"rule": m[1], "threads": 1, "priority": 0}
        elif m := re.match(r"Job (\d+) has been submitted with SLURM jobid (\d+)", line):
            found[int(m[1])]["slurm_id"] = m[2]
        elif current is None or not (m := re.match(r"\s+(jobid|threads|priority|resources|benchmark): (.*)$", line)):
            continue
        elif m[1] == "jobid":
            found[int(m[2])] = current
        elif m[1] in ("threads", "priority"):
            current[m[1]] = int(m[2])
        elif m[1] == "benchmark":
            current["benchmark"] = m[2]
        else:
            res = dict(kv.split("=", 1) for kv in m[2].split(", "))
            if "mem_mb" in res:
                current["mem_mb"], current["runtime"] = int(res["mem_mb"]), int(res["runtime"])
    return found


def run_smoke_targets(root, workdir, targets, timeout=900):
    """Run the smoke config to ``targets`` in ``workdir``; assert success and that every target is non-empty."""
    import subprocess
    import sys

    res = subprocess.run([sys.executable, "-m", "snakemake", "--snakefile", str(root / "Snakefile"),
                          "--configfile", str(root / "config.smoke.yaml"), "--cores", "2",
                          "--directory", str(workdir)] + list(targets),
                         cwd=workdir, capture_output=True, text=True, timeout=timeout, check=False)
    assert res.returncode == 0, res.stderr[-4000:]
    for target in targets:
        assert (workdir / target).stat().st_size > 0, target
    return res
