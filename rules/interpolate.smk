# One job per (method, source, target): the sequence, then its mesh files.


rule interpolate:
    input:
        aligned=rules.align.output.aligned,
        segmentation=rules.segment.output.segmentation,
        graphs=rules.graphs.output.graphs,
    output:
        frames=f"{RESULTS}/interpolate/{V_INTERPOLATE}/{{method}}/{{source}}/{{target}}/frames.npz",
        summary=f"{RESULTS}/interpolate/{V_INTERPOLATE}/{{method}}/{{source}}/{{target}}/summary.json",
        timings=f"{RESULTS}/interpolate/{V_INTERPOLATE}/{{method}}/{{source}}/{{target}}/timings.json",
        manifest=f"{RESULTS}/interpolate/{V_INTERPOLATE}/{{method}}/{{source}}/{{target}}/manifest.json",
    params:
        query=QUERY,
        version=V_INTERPOLATE,
    log:
        f"{RESULTS}/logs/interpolate/{V_INTERPOLATE}/{{method}}/{{source}}/{{target}}.log",
    threads: 1
    conda:
        ENV
    script:
        "../scripts/interpolate.py"


rule export:
    input:
        frames=rules.interpolate.output.frames,
    output:
        frames=directory(
            f"{RESULTS}/export/{V_EXPORT}/{{method}}/{{source}}/{{target}}/frames"
        ),
        manifest=f"{RESULTS}/export/{V_EXPORT}/{{method}}/{{source}}/{{target}}/manifest.json",
    params:
        format=EXPORT["format"],
        version=V_EXPORT,
    log:
        f"{RESULTS}/logs/export/{V_EXPORT}/{{method}}/{{source}}/{{target}}.log",
    threads: 1
    conda:
        ENV
    script:
        "../scripts/export.py"
