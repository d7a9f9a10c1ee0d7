# Parse-time set-up shared by all rules: config validation, the stage
# versions and the list of pairs. Every output path carries its stage version.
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
V_SEGMENT = stage_version("segment", SEGMENT, [V_INGEST], files_digest(LABELS))

ALIGN = config["align"]
if ALIGN.get("reference") is not None and ALIGN["reference"] not in NAMES:
    _fail(f"align.reference: unknown shape name {ALIGN['reference']!r}")
V_ALIGN = stage_version("align", ALIGN, [V_INGEST, V_SEGMENT])
V_GRAPHS = stage_version("graphs", {}, [V_ALIGN, V_SEGMENT])

INTERPOLATE = config["interpolate"]
QUERY = {
    key: INTERPOLATE[key]
    for key in ("frames", "prune_factor", "seam_width", "taubin_passes")
}
V_INTERPOLATE = stage_version("interpolate", QUERY, [V_ALIGN, V_SEGMENT, V_GRAPHS])
EXPORT = config["export"]
V_EXPORT = stage_version("export", EXPORT, [V_INTERPOLATE])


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


wildcard_constraints:
    method="parts|whole|linear",
    source="[^/]+",
    target="[^/]+",


def expand_sequences():
    """Every exported sequence and summary of the configured pairs and methods."""
    out = []
    for method in INTERPOLATE["methods"]:
        for source, target in PAIRS:
            out.append(f"{RESULTS}/export/{V_EXPORT}/{method}/{source}/{target}/frames")
            out.append(
                f"{RESULTS}/interpolate/{V_INTERPOLATE}/{method}/{source}/{target}/summary.json"
            )
    return out
