# Per-part Eq. 2 weights between all pairs of shapes (k-nearest-neighbour
# graphs beyond graphs.dense_max_shapes shapes; summary.json says which).


rule graphs:
    input:
        aligned=upstream("align", "graphs", "aligned.npz"),
        segmentation=upstream("segment", "graphs", "segmentation.npz"),
    output:
        graphs=f"{ROOT}/{{db}}/graphs/{{version}}/graphs.npz",
        timings=f"{ROOT}/{{db}}/graphs/{{version}}/timings.json",
        summary=f"{ROOT}/{{db}}/graphs/{{version}}/summary.json",
        manifest=f"{ROOT}/{{db}}/graphs/{{version}}/manifest.json",
    params:
        graphs=GRAPHS,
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
