# Parse-time set-up shared by all rules: config validation, the stage
# versions and the list of pairs. Every output path carries its stage version.
import os
import sys
from pathlib import Path

from snakemake.utils import validate

# The library of this checkout, also when partmorph is not installed (rule
# scripts do the same from their own location).
sys.path.insert(0, str(Path(workflow.basedir) / "src"))

from partmorph.database import mesh_files, random_pairs, shape_name
from partmorph.errors import PartmorphError
from partmorph.provenance import files_digest, stage_version
from partmorph.synthetic import shape_names


validate(config, Path(workflow.basedir) / "config/schema.yaml")

ENV = "../envs/partmorph.yaml"
DB = config["database"]["name"]
RESULTS = f"{config['results']}/{DB}"
GENERATE = None if config["database"].get("path") else config["database"]["generate"]


def _fail(message):
    raise PartmorphError(f"config: {message}")


if GENERATE is not None:
    V_SYNTHESIZE = stage_version("synthesize", GENERATE)
    SYNTHESIZED = f"{RESULTS}/synthesize/{V_SYNTHESIZE}"
    MESH_DIR = f"{SYNTHESIZED}/meshes"
    MESH_INPUTS = [MESH_DIR]
    NAMES = list(shape_names(GENERATE["shapes"]))
    V_INGEST = stage_version("ingest", {}, [V_SYNTHESIZE])
    TRUTH = [f"{SYNTHESIZED}/truth_labels.json"]
else:
    MESH_DIR = config["database"]["path"]
    try:
        MESH_INPUTS = [str(p) for p in mesh_files(MESH_DIR)]
    except PartmorphError as error:
        _fail(f"database.path: {error}")
    NAMES = [shape_name(Path(p)) for p in MESH_INPUTS]
    V_INGEST = stage_version("ingest", {}, [], files_digest(MESH_INPUTS))
    TRUTH = []

SEGMENT = config["segment"]
LABELS = [SEGMENT["labels"]] if SEGMENT.get("labels") else []
if LABELS and not Path(LABELS[0]).is_file():
    _fail(f"segment.labels: no such file {LABELS[0]}")
ALIGN = config["align"]
if ALIGN.get("reference") is not None and ALIGN["reference"] not in NAMES:
    _fail(f"align.reference: unknown shape name {ALIGN['reference']!r}")
INTERPOLATE = config["interpolate"]
QUERY = {
    key: INTERPOLATE[key]
    for key in ("frames", "prune_factor", "seam_width", "blend_width", "taubin_passes")
}
EXPORT = config["export"]
EVALUATE = config["evaluate"]
TETWILD_CACHE = EVALUATE.get("cache") or str(
    Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "partmorph" / "tetwild"
)


def _chain(parts):
    """The versions of every stage downstream of ingest for one part count."""
    segment = {**SEGMENT, "parts": parts}
    v = {"parts": parts, "segment_params": segment}
    v["segment"] = stage_version("segment", segment, [V_INGEST], files_digest(LABELS))
    v["align"] = stage_version("align", ALIGN, [V_INGEST, v["segment"]])
    v["graphs"] = stage_version("graphs", {}, [v["align"], v["segment"]])
    v["interpolate"] = stage_version(
        "interpolate", QUERY, [v["align"], v["segment"], v["graphs"]]
    )
    v["export"] = stage_version("export", EXPORT, [v["interpolate"]])
    scoring = {k: EVALUATE[k] for k in ("backend", "methods")}
    v["evaluate"] = stage_version("evaluate", scoring, [v["interpolate"]])
    return v


# One chain per part count: the main one (segment.parts) and those of the
# evaluation (evaluate.parts); a label file gives a single chain.
PART_COUNTS = [SEGMENT["parts"]] if LABELS else list(
    dict.fromkeys([SEGMENT["parts"], *EVALUATE["parts"]])
)
CHAINS = {parts: _chain(parts) for parts in PART_COUNTS}
MAIN = CHAINS[SEGMENT["parts"]]
_BY_VERSION = {
    (stage, chain[stage]): chain
    for chain in CHAINS.values()
    for stage in ("segment", "align", "graphs", "interpolate", "export", "evaluate")
}


def chain_of(stage, version):
    """The chain a stage version belongs to."""
    try:
        return _BY_VERSION[(stage, version)]
    except KeyError:
        raise PartmorphError(
            f"{stage} version {version} is not one of this config's"
        ) from None


def artifact(stage, chain, name):
    """Path of an artifact of `stage` in `chain`."""
    return f"{RESULTS}/{stage}/{chain[stage]}/{name}"


def upstream(stage, of, name):
    """Input function: artifact `name` of `stage` in the chain of `of`'s version."""
    return lambda wildcards: artifact(stage, chain_of(of, wildcards.version), name)


def _pairs():
    pairs = []
    for source, target in INTERPOLATE["pairs"]:
        for name in (source, target):
            if name not in NAMES:
                _fail(f"interpolate.pairs: unknown shape name {name!r}")
        if source == target:
            _fail(f"interpolate.pairs: source and target are both {source!r}")
        pairs.append((source, target))
    if INTERPOLATE["random_pairs"]:
        for s, t in random_pairs(
            len(NAMES), INTERPOLATE["random_pairs"], INTERPOLATE["pairs_seed"]
        ):
            pairs.append((NAMES[s], NAMES[t]))
    return list(dict.fromkeys(pairs))


PAIRS = _pairs()
if not PAIRS:
    _fail("interpolate: no pairs (set interpolate.pairs or interpolate.random_pairs)")
EVALUATION_PAIRS = [
    (NAMES[s], NAMES[t])
    for s, t in random_pairs(
        len(NAMES), min(EVALUATE["pairs"], len(NAMES) * (len(NAMES) - 1)), EVALUATE["seed"]
    )
]
V_TABLES = stage_version("tables", {}, [c["evaluate"] for c in CHAINS.values()])


wildcard_constraints:
    version="[0-9a-f]{10}",
    method="parts|whole|linear|arap",
    source="[^/]+",
    target="[^/]+",


def expand_sequences():
    """Every exported sequence and summary of the configured pairs and methods."""
    out = []
    for method in INTERPOLATE["methods"]:
        for source, target in PAIRS:
            out.append(artifact("export", MAIN, f"{method}/{source}/{target}/frames"))
            out.append(artifact("interpolate", MAIN, f"{method}/{source}/{target}/summary.json"))
    return out


def expand_tables():
    """The evaluation tables of all part counts."""
    return [f"{RESULTS}/tables/{V_TABLES}/{name}" for name in TABLES]


TABLES = ("table1.csv", "table1.md", "table2.csv", "table2.md", "frames.png")


def evaluation_sequences(wildcards):
    """Input function of evaluate: the pair's frames of every method."""
    chain = chain_of("evaluate", wildcards.version)
    pair = f"{wildcards.source}/{wildcards.target}"
    return {
        method: artifact("interpolate", chain, f"{method}/{pair}/frames.npz")
        for method in EVALUATE["methods"]
    }
