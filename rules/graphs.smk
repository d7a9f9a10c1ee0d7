# Per-part Eq. 2 weights between all pairs of shapes.


rule graphs:
    input:
        aligned=rules.align.output.aligned,
        segmentation=rules.segment.output.segmentation,
    output:
        graphs=f"{RESULTS}/graphs/{V_GRAPHS}/graphs.npz",
        manifest=f"{RESULTS}/graphs/{V_GRAPHS}/manifest.json",
    params:
        version=V_GRAPHS,
    log:
        f"{RESULTS}/logs/graphs/{V_GRAPHS}.log",
    threads: 1
    conda:
        ENV
    script:
        "../scripts/graphs.py"
