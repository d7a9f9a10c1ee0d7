# Parts of the template: a user label file or the automatic near-rigid
# segmentation, with adjacency, interfaces and the dominant part.


rule segment:
    input:
        unpack(segment_inputs),
    output:
        segmentation=f"{ROOT}/{{db}}/segment/{{version}}/segmentation.npz",
        parts=f"{ROOT}/{{db}}/segment/{{version}}/parts.json",
        manifest=f"{ROOT}/{{db}}/segment/{{version}}/manifest.json",
    params:
        segment=lambda wildcards: chain_of("segment", wildcards.version)["segment_params"],
        version=lambda wildcards: wildcards.version,
    log:
        f"{ROOT}/{{db}}/logs/segment/{{version}}.log",
    benchmark:
        f"{ROOT}/{{db}}/logs/segment/{{version}}.benchmark.tsv"
    threads: 1
    conda:
        ENV
    script:
        "../scripts/segment.py"
