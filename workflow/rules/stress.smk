# Numerical stress study (issue 12, part 2): gpcore's GP over the whole admissible hyperparameter
# range, noise ratios 0 to 3, ill-posed point sets, value scales and float32 input, against an
# extended-precision or independent solve. Depends on nothing but gpcore. Its own target
# (`make stress`), not part of `rule all`: the full sweep costs more than the budget of `make reproduce`.

STRESS = config["stress"]


rule stress:
    output:
        csv="reports/stress.csv",
    params:
        stress=STRESS,
    log:
        "logs/stress/stress.log",
    benchmark:
        "results/benchmarks/stress/stress.tsv"
    threads: 1
    resources:
        mem_mb=peak_mem_mb("stress"),
        runtime=peak_runtime("stress"),
    script:
        "../scripts/stress.py"


rule stress_report:
    input:
        csv="reports/stress.csv",
    output:
        md="reports/stress.md",
        png="reports/stress.png",
    log:
        "logs/stress_report/stress_report.log",
    benchmark:
        "results/benchmarks/stress_report/stress_report.tsv"
    threads: 1
    resources:
        mem_mb=peak_mem_mb("stress_report"),
        runtime=peak_runtime("stress_report"),
    script:
        "../scripts/stress_report.py"
