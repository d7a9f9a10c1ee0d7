# V and P of every method on the evaluation pairs (one job per pair), then
# the paper's Tables 1 and 2 over all part counts.


rule evaluate:
    input:
        unpack(evaluation_sequences),
        aligned=upstream("align", "evaluate", "aligned.npz"),
    output:
        scores=f"{ROOT}/{{db}}/evaluate/{{version}}/{{source}}/{{target}}/scores.json",
        manifest=f"{ROOT}/{{db}}/evaluate/{{version}}/{{source}}/{{target}}/manifest.json",
    params:
        methods=EVALUATE["methods"],
        backend=EVALUATE["backend"],
        cache=TETWILD_CACHE,
        version=lambda wildcards: wildcards.version,
    log:
        f"{ROOT}/{{db}}/logs/evaluate/{{version}}/{{source}}/{{target}}.log",
    benchmark:
        f"{ROOT}/{{db}}/logs/evaluate/{{version}}/{{source}}/{{target}}.benchmark.tsv"
    threads: 1
    # fTetWild of the source (once per cache) takes up to a minute and a
    # few GB, with the tetwild backend every frame does.
    resources:
        mem_mb=8000,
        runtime=60,
    conda:
        ENV
    script:
        "../scripts/evaluate.py"


rule tables:
    input:
        unpack(table_inputs),
    output:
        table1_csv=report(
            f"{ROOT}/{{db}}/tables/{{version}}/table1.csv",
            caption="../report/table1.rst",
            category="Evaluation",
            subcategory="{db}",
        ),
        table1_md=f"{ROOT}/{{db}}/tables/{{version}}/table1.md",
        table2_csv=report(
            f"{ROOT}/{{db}}/tables/{{version}}/table2.csv",
            caption="../report/table2.rst",
            category="Evaluation",
            subcategory="{db}",
        ),
        table2_md=f"{ROOT}/{{db}}/tables/{{version}}/table2.md",
        frames_plot=report(
            f"{ROOT}/{{db}}/tables/{{version}}/frames.png",
            caption="../report/frames.rst",
            category="Evaluation",
            subcategory="{db}",
        ),
        timings_plot=report(
            f"{ROOT}/{{db}}/tables/{{version}}/timings.png",
            caption="../report/timings.rst",
            category="Evaluation",
            subcategory="{db}",
        ),
        manifest=f"{ROOT}/{{db}}/tables/{{version}}/manifest.json",
    params:
        database=lambda wildcards: TABLE_SETS[wildcards.version][0],
        methods=EVALUATE["methods"],
        parts=lambda wildcards: [c["parts"] for c in TABLE_SETS[wildcards.version][1]],
        pairs=EVALUATION_PAIRS,
        version=lambda wildcards: wildcards.version,
    log:
        f"{ROOT}/{{db}}/logs/tables/{{version}}.log",
    benchmark:
        f"{ROOT}/{{db}}/logs/tables/{{version}}.benchmark.tsv"
    threads: 1
    conda:
        ENV
    script:
        "../scripts/tables.py"


rule provenance:
    input:
        # After the database is read: bad input leaves no record of a run.
        database=f"{RESULTS}/ingest/{V_INGEST}/manifest.json",
    output:
        provenance=report(
            f"{RESULTS}/provenance/{V_PROVENANCE}/provenance.json",
            caption="../report/provenance.rst",
            category="Provenance",
        ),
        manifest=f"{RESULTS}/provenance/{V_PROVENANCE}/manifest.json",
    params:
        config=USED_CONFIG,
        version=V_PROVENANCE,
    log:
        f"{RESULTS}/logs/provenance/{V_PROVENANCE}.log",
    benchmark:
        f"{RESULTS}/logs/provenance/{V_PROVENANCE}.benchmark.tsv"
    threads: 1
    conda:
        ENV
    script:
        "../scripts/provenance.py"
