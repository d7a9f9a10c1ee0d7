# Database: a generated family (synthesize) or a mesh directory, read and
# validated into one artifact (ingest).


rule synthesize:
    output:
        meshes=directory(f"{RESULTS}/synthesize/{{version}}/meshes"),
        truth=f"{RESULTS}/synthesize/{{version}}/truth_labels.json",
        manifest=f"{RESULTS}/synthesize/{{version}}/manifest.json",
    params:
        generate=GENERATE,
        version=lambda wildcards: wildcards.version,
    log:
        f"{RESULTS}/logs/synthesize/{{version}}.log",
    threads: 1
    conda:
        ENV
    script:
        "../scripts/synthesize.py"


rule ingest:
    input:
        meshes=MESH_INPUTS,
    output:
        database=f"{RESULTS}/ingest/{V_INGEST}/database.npz",
        manifest=f"{RESULTS}/ingest/{V_INGEST}/manifest.json",
    params:
        version=V_INGEST,
    log:
        f"{RESULTS}/logs/ingest/{V_INGEST}.log",
    threads: 1
    conda:
        ENV
    script:
        "../scripts/ingest.py"
