# partmorph: part-based data-driven shape interpolation, as a workflow.
# Stages (rules/*.smk): synthesize -> ingest -> segment -> align -> graphs,
# intersections -> interpolate -> export -> render, evaluate -> tables; augment
# (target `augmentation`)
# feeds a new database through the same chain. Config keys: config/schema.yaml.
from pathlib import Path


configfile: Path(workflow.basedir) / "config/config.yaml"


report: "report/workflow.rst"


include: "rules/common.smk"
include: "rules/ingest.smk"
include: "rules/segment.smk"
include: "rules/align.smk"
include: "rules/graphs.smk"
include: "rules/intersections.smk"
include: "rules/interpolate.smk"
include: "rules/evaluate.smk"
include: "rules/render.smk"


if AUGMENTATION_ON:

    include: "rules/augment.smk"


rule all:
    input:
        expand_sequences(),
        expand_tables(),
        expand_pictures(),
        rules.provenance.output.provenance,
    default_target: True
