# Rigid alignment of every shape on the dominant part.


rule align:
    input:
        database=rules.ingest.output.database,
        segmentation=rules.segment.output.segmentation,
    output:
        aligned=f"{RESULTS}/align/{V_ALIGN}/aligned.npz",
        transforms=f"{RESULTS}/align/{V_ALIGN}/transforms.npz",
        manifest=f"{RESULTS}/align/{V_ALIGN}/manifest.json",
    params:
        align=ALIGN,
        version=V_ALIGN,
    log:
        f"{RESULTS}/logs/align/{V_ALIGN}.log",
    threads: 1
    conda:
        ENV
    script:
        "../scripts/align.py"
