# V and P of every method on the evaluation pairs (one job per pair), then
# the paper's Tables 1 and 2 over all part counts.


rule evaluate:
    input:
        unpack(evaluation_sequences),
        aligned=upstream("align", "evaluate", "aligned.npz"),
    output:
        scores=f"{RESULTS}/evaluate/{{version}}/{{source}}/{{target}}/scores.json",
        manifest=f"{RESULTS}/evaluate/{{version}}/{{source}}/{{target}}/manifest.json",
    params:
        methods=EVALUATE["methods"],
        backend=EVALUATE["backend"],
        cache=TETWILD_CACHE,
        version=lambda wildcards: wildcards.version,
    log:
        f"{RESULTS}/logs/evaluate/{{version}}/{{source}}/{{target}}.log",
    threads: 1
    conda:
        ENV
    script:
        "../scripts/evaluate.py"


rule tables:
    input:
        scores=[
            artifact("evaluate", chain, f"{source}/{target}/scores.json")
            for chain in CHAINS.values()
            for source, target in EVALUATION_PAIRS
        ],
        timings=[
            artifact("interpolate", chain, f"{method}/{source}/{target}/timings.json")
            for chain in CHAINS.values()
            for source, target in EVALUATION_PAIRS
            for method in EVALUATE["methods"]
        ],
        graphs=[artifact("graphs", chain, "timings.json") for chain in CHAINS.values()],
    output:
        table1_csv=report(
            f"{RESULTS}/tables/{V_TABLES}/table1.csv",
            caption="../report/table1.rst",
            category="Evaluation",
        ),
        table1_md=f"{RESULTS}/tables/{V_TABLES}/table1.md",
        table2_csv=report(
            f"{RESULTS}/tables/{V_TABLES}/table2.csv",
            caption="../report/table2.rst",
            category="Evaluation",
        ),
        table2_md=f"{RESULTS}/tables/{V_TABLES}/table2.md",
        frames_plot=report(
            f"{RESULTS}/tables/{V_TABLES}/frames.png",
            caption="../report/frames.rst",
            category="Evaluation",
        ),
        manifest=f"{RESULTS}/tables/{V_TABLES}/manifest.json",
    params:
        database=DB,
        methods=EVALUATE["methods"],
        parts=[chain["parts"] for chain in CHAINS.values()],
        pairs=len(EVALUATION_PAIRS),
        version=V_TABLES,
    log:
        f"{RESULTS}/logs/tables/{V_TABLES}.log",
    threads: 1
    conda:
        ENV
    script:
        "../scripts/tables.py"
