# One job per (method, source, target): the sequence, then its mesh files.

SEQUENCE = "{method}/{source}/{target}"


rule interpolate:
    input:
        aligned=upstream("align", "interpolate", "aligned.npz"),
        segmentation=upstream("segment", "interpolate", "segmentation.npz"),
        graphs=upstream("graphs", "interpolate", "graphs.npz"),
        intersections=upstream("intersections", "interpolate", "intersections.npz"),
    output:
        frames=f"{ROOT}/{{db}}/interpolate/{{version}}/{SEQUENCE}/frames.npz",
        summary=f"{ROOT}/{{db}}/interpolate/{{version}}/{SEQUENCE}/summary.json",
        timings=f"{ROOT}/{{db}}/interpolate/{{version}}/{SEQUENCE}/timings.json",
        manifest=f"{ROOT}/{{db}}/interpolate/{{version}}/{SEQUENCE}/manifest.json",
    params:
        query=QUERY,
        version=lambda wildcards: wildcards.version,
    log:
        f"{ROOT}/{{db}}/logs/interpolate/{{version}}/{SEQUENCE}.log",
    benchmark:
        f"{ROOT}/{{db}}/logs/interpolate/{{version}}/{SEQUENCE}.benchmark.tsv"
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
    threads: 1
    conda:
        ENV
    script:
        "../scripts/export.py"
