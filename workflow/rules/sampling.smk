# Stage 2: rotated spherical Fibonacci sample sets, one job per scene writing
# every (N, rotation). The rotation of (N, r) is the same for every scene, so at
# a given N all datasets share the base-frame point set (and the matrix K).


rule sample:
    input:
        "resources/scenes/{scene}.exr",
    output:
        expand("results/samples/{{scene}}/N{n}_r{r}.npz", n=NS, r=ROTATIONS),
    params:
        ns=NS,
        rotations=ROTATIONS,
        seed=config["seed"],
        value=config["value"],
    log:
        "logs/sample/{scene}.log",
    benchmark:
        "results/benchmarks/sample/{scene}.tsv"
    threads: 1
    resources:
        mem_mb=1500,
        runtime=10,
    script:
        "../scripts/sample.py"


ALL_TARGETS += expand("results/samples/{scene}/N{n}_r{r}.npz", scene=SCENES, n=NS, r=ROTATIONS)
