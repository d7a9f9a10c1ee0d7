# Per-part Eq. 2 weights between all pairs of shapes.


rule graphs:
    input:
        aligned=upstream("align", "graphs", "aligned.npz"),
        segmentation=upstream("segment", "graphs", "segmentation.npz"),
    output:
        graphs=f"{ROOT}/{{db}}/graphs/{{version}}/graphs.npz",
        timings=f"{ROOT}/{{db}}/graphs/{{version}}/timings.json",
        manifest=f"{ROOT}/{{db}}/graphs/{{version}}/manifest.json",
    params:
        version=lambda wildcards: wildcards.version,
    log:
        f"{ROOT}/{{db}}/logs/graphs/{{version}}.log",
    benchmark:
        f"{ROOT}/{{db}}/logs/graphs/{{version}}.benchmark.tsv"
    threads: 1
    conda:
        ENV
    script:
        "../scripts/graphs.py"
