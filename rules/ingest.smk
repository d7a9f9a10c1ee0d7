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
    benchmark:
        f"{RESULTS}/logs/synthesize/{{version}}.benchmark.tsv"
    threads: 1
    conda:
        ENV
    script:
        "../scripts/synthesize.py"


rule ingest:
    input:
        meshes=ingest_inputs,
    output:
        database=f"{ROOT}/{{db}}/ingest/{{version}}/database.npz",
        manifest=f"{ROOT}/{{db}}/ingest/{{version}}/manifest.json",
    params:
        version=lambda wildcards: wildcards.version,
    log:
        f"{ROOT}/{{db}}/logs/ingest/{{version}}.log",
    benchmark:
        f"{ROOT}/{{db}}/logs/ingest/{{version}}.benchmark.tsv"
    threads: 1
    conda:
        ENV
    script:
        "../scripts/ingest.py"
