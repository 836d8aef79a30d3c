# Stage 1: environment maps. Procedural kinds are generated (data_synth.scenes);
# user maps (`path:`) are validated and converted to float32 RGB. Changing one
# scene's entry changes only that job's params, so only that scene reruns.


rule scene:
    input:
        scene_input,
    output:
        exr=scene_map("{scene}"),
        preview=report(
            "reports/scenes/{scene}.png",
            caption="../report/scene_preview.rst",
            category="Scenes",
            labels={"scene": "{scene}"},
        ),
    params:
        spec=scene_spec,
        resolution=config["resolution"],
    log:
        "logs/scene/{scene}.log",
    benchmark:
        "results/benchmarks/scene/{scene}.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    script:
        "../scripts/scene.py"


rule contact_sheet:
    input:
        expand("resources/scenes/{scene}.exr", scene=SCENES),
    output:
        report(
            "reports/scenes/contact_sheet.png",
            caption="../report/contact_sheet.rst",
            category="Scenes",
        ),
    params:
        scenes=SCENES,
    log:
        "logs/contact_sheet/contact_sheet.log",
    benchmark:
        "results/benchmarks/contact_sheet/contact_sheet.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    script:
        "../scripts/contact_sheet.py"


ALL_TARGETS += ["reports/scenes/contact_sheet.png"]
