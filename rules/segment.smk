# Parts of the template: a user label file or the automatic near-rigid
# segmentation, with adjacency, interfaces and the dominant part.


rule segment:
    input:
        database=rules.ingest.output.database,
        labels=LABELS,
        truth=TRUTH,
    output:
        segmentation=f"{RESULTS}/segment/{V_SEGMENT}/segmentation.npz",
        parts=f"{RESULTS}/segment/{V_SEGMENT}/parts.json",
        manifest=f"{RESULTS}/segment/{V_SEGMENT}/manifest.json",
    params:
        segment=SEGMENT,
        version=V_SEGMENT,
    log:
        f"{RESULTS}/logs/segment/{V_SEGMENT}.log",
    threads: 1
    conda:
        ENV
    script:
        "../scripts/segment.py"
