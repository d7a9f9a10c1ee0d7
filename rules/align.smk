# Rigid alignment of every shape on the dominant part.


rule align:
    input:
        database=rules.ingest.output.database,
        segmentation=upstream("segment", "align", "segmentation.npz"),
    output:
        aligned=f"{RESULTS}/align/{{version}}/aligned.npz",
        transforms=f"{RESULTS}/align/{{version}}/transforms.npz",
        manifest=f"{RESULTS}/align/{{version}}/manifest.json",
    params:
        align=ALIGN,
        version=lambda wildcards: wildcards.version,
    log:
        f"{RESULTS}/logs/align/{{version}}.log",
    threads: 1
    conda:
        ENV
    script:
        "../scripts/align.py"
