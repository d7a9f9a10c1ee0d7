# Rigid alignment of every shape on the dominant part.


rule align:
    input:
        database=upstream("ingest", "align", "database.npz"),
        segmentation=upstream("segment", "align", "segmentation.npz"),
    output:
        aligned=f"{ROOT}/{{db}}/align/{{version}}/aligned.npz",
        transforms=f"{ROOT}/{{db}}/align/{{version}}/transforms.npz",
        manifest=f"{ROOT}/{{db}}/align/{{version}}/manifest.json",
    params:
        align=ALIGN,
        version=lambda wildcards: wildcards.version,
    log:
        f"{ROOT}/{{db}}/logs/align/{{version}}.log",
    benchmark:
        f"{ROOT}/{{db}}/logs/align/{{version}}.benchmark.tsv"
    threads: 1
    conda:
        ENV
    script:
        "../scripts/align.py"
