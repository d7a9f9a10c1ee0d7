# Per-part Eq. 2 weights between all pairs of shapes.


rule graphs:
    input:
        aligned=upstream("align", "graphs", "aligned.npz"),
        segmentation=upstream("segment", "graphs", "segmentation.npz"),
    output:
        graphs=f"{RESULTS}/graphs/{{version}}/graphs.npz",
        timings=f"{RESULTS}/graphs/{{version}}/timings.json",
        manifest=f"{RESULTS}/graphs/{{version}}/manifest.json",
    params:
        version=lambda wildcards: wildcards.version,
    log:
        f"{RESULTS}/logs/graphs/{{version}}.log",
    threads: 1
    conda:
        ENV
    script:
        "../scripts/graphs.py"
