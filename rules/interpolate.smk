# One job per (source, target) writes every method's sequence (a job's
# start-up costs more than most methods' frames); then one export job per
# (method, source, target) writes its mesh files.

rule interpolate:
    input:
        aligned=upstream("align", "interpolate", "aligned.npz"),
        segmentation=upstream("segment", "interpolate", "segmentation.npz"),
        graphs=upstream("graphs", "interpolate", "graphs.npz"),
        intersections=upstream("intersections", "interpolate", "intersections.npz"),
    output:
        **sequence_outputs(),
        manifest=f"{ROOT}/{{db}}/interpolate/{{version}}/pairs/{PAIR}/manifest.json",
    params:
        query=QUERY,
        methods=SEQUENCE_METHODS,
        version=lambda wildcards: wildcards.version,
    log:
        f"{ROOT}/{{db}}/logs/interpolate/{{version}}/{PAIR}.log",
    benchmark:
        f"{ROOT}/{{db}}/logs/interpolate/{{version}}/{PAIR}.benchmark.tsv"
    threads: 1
    conda:
        ENV
    script:
        "../scripts/interpolate.py"


rule export:
    input:
        frames=upstream("interpolate", "export", f"{SEQUENCE}/frames.npz"),
    output:
        frames=directory(f"{ROOT}/{{db}}/export/{{version}}/{SEQUENCE}/frames"),
        glb=f"{ROOT}/{{db}}/export/{{version}}/{SEQUENCE}/sequence.glb",
        manifest=f"{ROOT}/{{db}}/export/{{version}}/{SEQUENCE}/manifest.json",
    params:
        format=EXPORT["format"],
        version=lambda wildcards: wildcards.version,
    log:
        f"{ROOT}/{{db}}/logs/export/{{version}}/{SEQUENCE}.log",
    benchmark:
        f"{ROOT}/{{db}}/logs/export/{{version}}/{SEQUENCE}.benchmark.tsv"
    threads: 1
    conda:
        ENV
    script:
        "../scripts/export.py"
