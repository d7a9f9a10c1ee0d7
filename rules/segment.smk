# Parts of the template: a user label file or the automatic near-rigid
# segmentation, with adjacency, interfaces and the dominant part.


rule segment:
    input:
        database=rules.ingest.output.database,
        labels=LABELS,
        truth=TRUTH,
    output:
        segmentation=f"{RESULTS}/segment/{{version}}/segmentation.npz",
        parts=f"{RESULTS}/segment/{{version}}/parts.json",
        manifest=f"{RESULTS}/segment/{{version}}/manifest.json",
    params:
        segment=lambda wildcards: chain_of("segment", wildcards.version)["segment_params"],
        version=lambda wildcards: wildcards.version,
    log:
        f"{RESULTS}/logs/segment/{{version}}.log",
    threads: 1
    conda:
        ENV
    script:
        "../scripts/segment.py"
