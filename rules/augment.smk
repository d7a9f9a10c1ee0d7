# Database augmentation (the paper's Section 5.3.2): seeded pairs, one
# sampling job and one scoring job per pair (scatter), the samples of least
# volume change admitted (gather, `augment.rank`), the augmented database
# written as meshes; then the usual ingest -> ... -> tables chain runs on it
# under its own name.
# Target: `augmentation` (the comparison table and the augmented tables).


rule augment_pairs:
    output:
        pairs=f"{AUGMENT_DIR}/pairs/pairs.json",
        manifest=f"{AUGMENT_DIR}/pairs/manifest.json",
    params:
        pairs=AUGMENT_PAIRS,
        seed=AUGMENT["seed"],
        version=V_AUGMENT,
    log:
        f"{RESULTS}/logs/augment/{V_AUGMENT}/pairs.log",
    benchmark:
        f"{RESULTS}/logs/augment/{V_AUGMENT}/pairs.benchmark.tsv"
    threads: 1
    conda:
        ENV
    script:
        "../scripts/augment_pairs.py"


rule augment_sample:
    input:
        pairs=settled(rules.augment_pairs.output.pairs),
        aligned=artifact("align", MAIN, "aligned.npz"),
        segmentation=artifact("segment", MAIN, "segmentation.npz"),
        graphs=artifact("graphs", MAIN, "graphs.npz"),
        intersections=artifact("intersections", MAIN, "intersections.npz"),
    output:
        samples=f"{AUGMENT_DIR}/samples/{{source}}/{{target}}/samples.npz",
        manifest=f"{AUGMENT_DIR}/samples/{{source}}/{{target}}/manifest.json",
    params:
        alphas=AUGMENT_ALPHAS,
        query=QUERY,
        version=V_AUGMENT,
    log:
        f"{RESULTS}/logs/augment/{V_AUGMENT}/samples/{{source}}/{{target}}.log",
    benchmark:
        f"{RESULTS}/logs/augment/{V_AUGMENT}/samples/{{source}}/{{target}}.benchmark.tsv"
    threads: 1
    conda:
        ENV
    script:
        "../scripts/augment_sample.py"


rule augment_score:
    input:
        samples=settled(rules.augment_sample.output.samples),
        aligned=artifact("align", MAIN, "aligned.npz"),
    output:
        scores=f"{AUGMENT_DIR}/scores/{{source}}/{{target}}/scores.json",
        manifest=f"{AUGMENT_DIR}/scores/{{source}}/{{target}}/manifest.json",
    params:
        backend=AUGMENT["backend"],
        cache=TETWILD_CACHE,
        version=V_AUGMENT,
    log:
        f"{RESULTS}/logs/augment/{V_AUGMENT}/scores/{{source}}/{{target}}.log",
    benchmark:
        f"{RESULTS}/logs/augment/{V_AUGMENT}/scores/{{source}}/{{target}}.benchmark.tsv"
    threads: 1
    # fTetWild of the template (once per cache) takes up to a minute and a
    # few GB; a scoring job is otherwise about a second.
    resources:
        mem_mb=8000,
        runtime=60,
    conda:
        ENV
    script:
        "../scripts/augment_score.py"


rule augment_filter:
    input:
        aligned=artifact("align", MAIN, "aligned.npz"),
        scores=settled(
            expand(
                rules.augment_score.output.scores,
                zip,
                source=[s for s, _ in AUGMENT_PAIRS],
                target=[t for _, t in AUGMENT_PAIRS],
            )
        ),
    output:
        admitted=f"{AUGMENT_DIR}/admitted/admitted.json",
        manifest=f"{AUGMENT_DIR}/admitted/manifest.json",
    params:
        shapes=len(NAMES),
        admit_count=AUGMENT["admit_count"],
        admit_fraction=AUGMENT["admit_fraction"],
        rank=AUGMENT["rank"],
        version=V_AUGMENT,
    log:
        f"{RESULTS}/logs/augment/{V_AUGMENT}/admitted.log",
    benchmark:
        f"{RESULTS}/logs/augment/{V_AUGMENT}/admitted.benchmark.tsv"
    threads: 1
    conda:
        ENV
    script:
        "../scripts/augment_filter.py"


rule augment_database:
    input:
        unpack(augment_samples),
        admitted=settled(rules.augment_filter.output.admitted),
        aligned=artifact("align", MAIN, "aligned.npz"),
    output:
        meshes=directory(f"{AUGMENT_DIR}/{AUGMENTED_MESHES}"),
        shapes=f"{AUGMENT_DIR}/database/shapes.json",
        manifest=f"{AUGMENT_DIR}/database/manifest.json",
    params:
        name=AUGMENTED_DB,
        version=V_AUGMENT,
    log:
        f"{RESULTS}/logs/augment/{V_AUGMENT}/database.log",
    benchmark:
        f"{RESULTS}/logs/augment/{V_AUGMENT}/database.benchmark.tsv"
    threads: 1
    conda:
        ENV
    script:
        "../scripts/augment_database.py"


rule augment_comparison:
    input:
        original=[
            artifact("evaluate", MAIN, f"{source}/{target}/scores.json")
            for source, target in EVALUATION_PAIRS
        ],
        augmented=[
            artifact("evaluate", AUGMENTED_CHAIN, f"{source}/{target}/scores.json")
            for source, target in EVALUATION_PAIRS
        ],
        shapes=settled(rules.augment_database.output.shapes),
    output:
        csv=report(
            f"{ROOT}/{AUGMENTED_DB}/comparison/{V_COMPARISON}/comparison.csv",
            caption="../report/comparison.rst",
            category="Augmentation",
        ),
        md=f"{ROOT}/{AUGMENTED_DB}/comparison/{V_COMPARISON}/comparison.md",
        manifest=f"{ROOT}/{AUGMENTED_DB}/comparison/{V_COMPARISON}/manifest.json",
    params:
        databases=[DB, AUGMENTED_DB],
        parts=MAIN["parts"],
        methods=[m for m in PATH_METHODS if m in EVALUATE["methods"]],
        version=V_COMPARISON,
    log:
        f"{ROOT}/{AUGMENTED_DB}/logs/comparison/{V_COMPARISON}.log",
    benchmark:
        f"{ROOT}/{AUGMENTED_DB}/logs/comparison/{V_COMPARISON}.benchmark.tsv"
    threads: 1
    conda:
        ENV
    script:
        "../scripts/augment_comparison.py"


rule augmentation:
    input:
        rules.augment_comparison.output.md,
        expand_tables(V_TABLES_AUGMENTED),
