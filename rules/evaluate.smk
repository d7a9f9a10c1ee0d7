# V and P of every method on the evaluation pairs (one job per pair), then
# the paper's Tables 1 and 2 over all part counts.


def _sequences(wildcards):
    chain = chain_of("evaluate", wildcards.version)
    pair = f"{wildcards.source}/{wildcards.target}"
    return {
        method: artifact("interpolate", chain, f"{method}/{pair}/frames.npz")
        for method in EVALUATE["methods"]
    }


rule evaluate:
    input:
        unpack(_sequences),
        aligned=upstream("align", "evaluate", "aligned.npz"),
    output:
        scores=f"{RESULTS}/evaluate/{{version}}/{{source}}/{{target}}/scores.json",
        manifest=f"{RESULTS}/evaluate/{{version}}/{{source}}/{{target}}/manifest.json",
    params:
        methods=EVALUATE["methods"],
        backend=EVALUATE["backend"],
        cache=f"{RESULTS}/cache/tetwild",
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
        table1_csv=f"{RESULTS}/tables/{V_TABLES}/table1.csv",
        table1_md=f"{RESULTS}/tables/{V_TABLES}/table1.md",
        table2_csv=f"{RESULTS}/tables/{V_TABLES}/table2.csv",
        table2_md=f"{RESULTS}/tables/{V_TABLES}/table2.md",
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
