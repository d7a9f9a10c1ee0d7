# Parse-time set-up shared by all rules: config validation, the stage
# versions and the list of pairs. Every output path carries its stage version.
import os
import re
import sys
from dataclasses import fields
from pathlib import Path

import yaml
from jsonschema import Draft202012Validator, validators
from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

# The library of this checkout, also when partmorph is not installed (rule
# scripts do the same from their own location).
sys.path.insert(0, str(Path(workflow.basedir) / "src"))

from partmorph.augment import (
    admission_count,
    augmentation_pairs,
    evaluation_pairs,
    random_pairs,
    sample_alphas,
    TooFewSamples,
)
from partmorph.errors import PartmorphError
from partmorph.families import GENERATED_VERTICES_AT_LEAST, shape_names
from partmorph.io.artifacts import ensure_folder, remesh_cache, tetwild_folder
from partmorph.io.database import SYNTHESIZED_FILE, announced_vertex_count, mesh_files, shape_name
from partmorph.io.labels import read_label_file
from partmorph.io.meshes import mesh_counts
from partmorph.present.axes import axis_vector, view_direction
from partmorph.present.viewer import bundle_path
from partmorph.query import METHODS, PATH_METHODS, Query, config_query, unused_settings
from partmorph.workflow.resume import settle_interrupted, snakemake_runs_here
from partmorph.workflow.provenance import (
    AUGMENTED_MESHES,
    files_digest,
    foreign_ingest_input,
    source_digest,
    stage_version,
    verify_outputs,
)


SCHEMA = Path(workflow.basedir) / "config/schema.yaml"


def _fail(message):
    raise PartmorphError(f"config: {message}")


def _check_folder(key, folder):
    """`io.artifacts.ensure_folder` of a folder of the config, before any job."""
    try:
        ensure_folder(folder)
    except PartmorphError as error:
        _fail(f"{key}: {error}")


def _strict_schema_errors():
    """The config's errors against the schema, each as "key.path: message"
    (the message alone at the top level), with floats refused where the
    schema wants integers: JSON Schema's "integer" admits 7.0 and 1e308,
    which range() and numpy's counts do not."""
    ints = Draft202012Validator.TYPE_CHECKER.redefine(
        "integer", lambda checker, value: type(value) is int
    )
    strict = validators.extend(Draft202012Validator, type_checker=ints)
    for error in strict(yaml.safe_load(SCHEMA.read_text())).iter_errors(config):
        path = (f"[{k}]" if isinstance(k, int) else f".{k}" for k in error.absolute_path)
        key = "".join(path).lstrip(".")
        message = _schema_message(error)
        if isinstance(error.instance, bool) and _takes_text(error.schema):
            message += " (YAML reads an unquoted off, on, no or yes as a boolean: quote it)"
        yield f"{key}: {message}" if key else message


def _takes_text(schema):
    """Whether a schema (or a branch of its oneOf or anyOf) takes a string."""
    types = schema.get("type", [])
    if "string" in ([types] if isinstance(types, str) else types):
        return True
    if any(isinstance(v, str) for v in schema.get("enum", [])):
        return True
    return any(_takes_text(b) for b in (*schema.get("oneOf", []), *schema.get("anyOf", [])))


def _schema_message(error):
    """The error's message; for a value that no branch of a oneOf or anyOf
    takes ("not valid under any of the given schemas"), the reasons of the
    branches of its type, or the types it could have had."""
    if not error.context:
        return error.message

    def of_type(e):  # a branch of another type fails on its own "type"
        return list(e.relative_schema_path)[1:] == ["type"]

    other = {e.relative_schema_path[0] for e in error.context if of_type(e)}
    typed = [e for e in error.context if e.relative_schema_path[0] not in other]
    reasons = typed or filter(of_type, error.context)
    return "; ".join(dict.fromkeys(e.message for e in reasons))


# A null generate is none (a config that sets path may drop an inherited
# one so): snakemake's filling of its defaults would stop on it.
if isinstance(config.get("database"), dict) and config["database"].get("generate", {}) is None:
    del config["database"]["generate"]
try:
    validate(config, SCHEMA)  # also fills in the schema's defaults
    _rejected = None
except WorkflowError as error:
    # Its message holds the whole schema and config after the error: the
    # strict check's names the key, and only that.
    _rejected = error
for _error in _strict_schema_errors():
    _fail(_error)
if _rejected is not None:  # no schema here lets this happen: the long message
    raise _rejected

ENV = "../envs/partmorph.yaml"
ROOT = config["results"]
_check_folder("results", ROOT)
DB = config["database"]["name"]
RESULTS = f"{ROOT}/{DB}"
GENERATE = None if config["database"].get("path") else config["database"]["generate"]


# Each stage's scripts (their code, with the library modules they
# import, is part of the stage's version: changed code, new version).
STAGE_SCRIPTS = {
    "synthesize": ["synthesize"],
    "ingest": ["ingest"],
    "segment": ["segment"],
    "align": ["align"],
    "graphs": ["graphs"],
    "intersections": ["intersections"],
    "interpolate": ["interpolate"],
    "export": ["export"],
    "render": ["render_segmentation", "render_pair"],
    "evaluate": ["evaluate"],
    "tables": ["tables"],
    "provenance": ["provenance"],
    "augment": [
        "augment_pairs", "augment_sample", "augment_score", "augment_filter",
        "augment_database",
    ],
    "comparison": ["augment_comparison"],
}
_CODE = {}


def _version(stage, params, upstream=(), inputs=None):
    """`stage_version` with the digest of the stage's code."""
    if stage not in _CODE:
        scripts = [Path(workflow.basedir) / "scripts" / f"{s}.py" for s in STAGE_SCRIPTS[stage]]
        _CODE[stage] = source_digest(scripts)
    return stage_version(stage, params, upstream, inputs, _CODE[stage])


if GENERATE is not None:
    V_SYNTHESIZE = _version("synthesize", GENERATE)
    SYNTHESIZED = f"{RESULTS}/synthesize/{V_SYNTHESIZE}"
    MESH_DIR = f"{SYNTHESIZED}/meshes"
    MESH_INPUTS = [MESH_DIR]
    NAMES = list(shape_names(GENERATE["shapes"]))
    V_INGEST = _version("ingest", {}, [V_SYNTHESIZE])
    TRUTH = [f"{SYNTHESIZED}/truth_labels.json"]
else:
    MESH_DIR = config["database"]["path"]
    try:
        MESH_INPUTS = [str(p) for p in mesh_files(MESH_DIR)]
    except PartmorphError as error:
        _fail(f"database.path: {error}")
    # What ingest would refuse that the headers show, before any job: once,
    # by the main process (cluster jobs parse the workflow too).
    VERTICES = None
    if workflow.is_main_process:
        try:
            VERTICES = announced_vertex_count(MESH_DIR, MESH_INPUTS)
        except PartmorphError as error:
            _fail(f"database.path: {error}")
    NAMES = [shape_name(Path(p)) for p in MESH_INPUTS]
    # Shape names become wildcard values in file patterns, where braces are
    # wildcards themselves (the CLI takes any name).
    _braced = [p for p, name in zip(MESH_INPUTS, NAMES) if "{" in name or "}" in name]
    if _braced:
        _fail(
            f"database.path: the workflow cannot use shape names with {{ or }}: "
            f"{', '.join(_braced)}; rename the file(s)"
        )
    # The list of synthesized shapes, if any, is an input too (`ingest`).
    if (Path(MESH_DIR) / SYNTHESIZED_FILE).is_file():
        MESH_INPUTS.append(str(Path(MESH_DIR) / SYNTHESIZED_FILE))
    V_INGEST = _version("ingest", {}, [], files_digest(MESH_INPUTS))
    TRUTH = []

SEGMENT = config["segment"]
LABELS = [SEGMENT["labels"]] if SEGMENT.get("labels") else []
if LABELS and not Path(LABELS[0]).is_file():
    _fail(f"segment.labels: no such file {LABELS[0]}")
ALIGN = config["align"]
if ALIGN.get("reference") is not None and ALIGN["reference"] not in NAMES:
    _fail(f"align.reference: unknown shape name {ALIGN['reference']!r}")
# The segmentation's dominant part is the reference's largest, as the
# alignment's: the reference enters its parameters (and version) only when
# named, so that runs on shape 0 keep their versions.
REFERENCE = {} if ALIGN.get("reference") is None else {"reference": ALIGN["reference"]}
# Which graphs (complete or k-nearest-neighbour) and their k: the graphs
# stage's parameters.
GRAPHS = {key: config["graphs"][key] for key in ("neighbours", "dense_max_shapes")}
INTERPOLATE = config["interpolate"]
try:  # what the schema cannot say (a finite prune factor: it lets .inf pass)
    _QUERY = config_query(INTERPOLATE)
except PartmorphError as error:
    _fail(error)
# The queries' parameters, as the Query reads them; each job names its method,
# and avoidance and contact routes enter only when asked for (below).
QUERY = {
    "frames": INTERPOLATE["frames"],
    **{
        f.name: INTERPOLATE[f.name]
        for f in fields(Query)
        if f.name not in ("method", "avoid_self_intersecting", "contact_routes")
    },
}
# As avoidance below: in the query (and its version) only when asked for.
if INTERPOLATE["contact_routes"]:
    QUERY["contact_routes"] = INTERPOLATE["contact_routes"]
# Avoiding shapes is optional: it enters the query (and its version) only when
# asked for, so that runs without it keep their versions.
_unknown = [name for name in INTERPOLATE["avoid"] if name not in NAMES]
if _unknown:
    _fail(f"interpolate.avoid: unknown shape names {', '.join(map(repr, _unknown))}")
if INTERPOLATE["avoid"]:
    QUERY["avoid"] = sorted(INTERPOLATE["avoid"])  # the order does not matter
if INTERPOLATE["avoid_self_intersecting"] is not None:  # null: each method's own
    QUERY["avoid_self_intersecting"] = INTERPOLATE["avoid_self_intersecting"]
EXPORT = config["export"]
RENDER = config["render"]
try:  # what the schema cannot say: a zero vector, a view along up
    _axes = {k: axis_vector(RENDER[k]) for k in ("up", "view") if RENDER.get(k) is not None}
    if len(_axes) == 2:
        view_direction(_axes["up"], _axes["view"])
except PartmorphError as error:
    _fail(f"render.up / render.view: {error}")
EVALUATE = config["evaluate"]
TETWILD_CACHE = EVALUATE.get("cache") or str(tetwild_folder())
_check_folder("evaluate.cache", TETWILD_CACHE)
# The methods an interpolate job runs for its pair: those the queries and
# the evaluation ask for (one job, one start-up, for all of them).
SEQUENCE_METHODS = [
    m for m in METHODS if m in INTERPOLATE["methods"] or m in EVALUATE["methods"]
]
# A setting that none of those methods uses is said, not silently kept (as
# the command line warns); it stays in the query, and its version.
_unused = unused_settings(_QUERY, SEQUENCE_METHODS, bool(INTERPOLATE["avoid"]))
if workflow.is_main_process:
    for _name, _users in _unused.items():
        _which = (
            f"method {_users[0]}, which this config does not run"
            if len(_users) == 1
            else f"methods {', '.join(_users)}, none of which this config runs"
        )
        print(
            f"partmorph: warning: interpolate.{_name} applies only to the {_which}",
            file=sys.stderr,
        )


def _chain(db, ingest, parts, segment, segment_inputs):
    """The versions of every stage downstream of ingest for one database and
    part count; `segment_inputs` are the files the segmentation reads."""
    v = {"db": db, "ingest": ingest, "parts": parts, "segment_params": segment}
    v["segment"] = _version("segment", segment, [ingest], segment_inputs)
    v["align"] = _version("align", ALIGN, [ingest, v["segment"]])
    v["graphs"] = _version("graphs", GRAPHS, [v["align"], v["segment"]])
    v["intersections"] = _version("intersections", {}, [v["align"], v["segment"]])
    v["interpolate"] = _version(
        "interpolate",
        {**QUERY, "methods": SEQUENCE_METHODS},
        [v["align"], v["segment"], v["graphs"], v["intersections"]],
    )
    v["export"] = _version("export", EXPORT, [v["interpolate"]])
    # Which pairs are rendered is not the pictures' content: not in the version.
    pictures = {**{k: RENDER[k] for k in RENDER if k != "pairs"}, "methods": INTERPOLATE["methods"]}
    v["render"] = _version("render", pictures, [v["export"]])
    scoring = {k: EVALUATE[k] for k in ("backend", "methods")}
    v["evaluate"] = _version("evaluate", scoring, [v["interpolate"]])
    return v


# One chain per part count: the main one (segment.parts) and those of the
# evaluation (evaluate.parts); a label file gives a single chain, of its
# own part count (below).
PART_COUNTS = list(dict.fromkeys([SEGMENT["parts"], *EVALUATE["parts"]]))


def _vertex_count():
    """The meshes' vertex count: their headers', or the generated family's."""
    if GENERATE is not None:
        # Builds the family's rest mesh (igl, pymeshlab): imported only here.
        from partmorph.synthetic import vertex_count

        return vertex_count(
            GENERATE["kind"], GENERATE.get("resolution"), remesh_cache()
        )
    if VERTICES is None:  # a job's parse: the main process checked them all
        return mesh_counts(MESH_INPUTS[0])[0]
    return VERTICES


# A bad label file, more parts than vertices and an unknown dominant part
# are found here, not in the segment job. Every generated family has far
# more vertices than any sensible part count, so its mesh is only built to
# check a large count.
if LABELS:
    if EVALUATE["parts"]:
        _fail(
            "evaluate.parts: a label file (segment.labels) is the one segmentation "
            "there is to evaluate; set evaluate.parts to []"
        )
    try:
        _, _names = read_label_file(LABELS[0], _vertex_count())
    except PartmorphError as error:
        _fail(f"segment.labels: {error}")
    # Its parts, not segment.parts (which it overrides), name the chain, the
    # tables' rows and the segmentation's version.
    PART_COUNTS = [len(_names)]
else:
    if GENERATE is None or max(PART_COUNTS) > GENERATED_VERTICES_AT_LEAST:
        _vertices = _vertex_count()
        if max(PART_COUNTS) > _vertices:
            _fail(
                f"segment.parts / evaluate.parts: {max(PART_COUNTS)} parts for "
                f"meshes of {_vertices} vertices"
            )
    # Automatic parts are part0, part1, ... (fewer where pieces merge).
    _names = [f"part{k}" for k in range(min(PART_COUNTS))]
if SEGMENT.get("dominant") is not None and SEGMENT["dominant"] not in _names:
    _shown = ", ".join(_names[:10]) + (", ..." if len(_names) > 10 else "")
    _fail(
        f"segment.dominant: {SEGMENT['dominant']!r} is not a part of every "
        f"segmentation; their parts are {_shown}"
    )

CHAINS = {
    parts: _chain(
        DB, V_INGEST, parts, {**SEGMENT, "parts": parts, **REFERENCE}, files_digest(LABELS)
    )
    for parts in PART_COUNTS
}
MAIN = CHAINS[PART_COUNTS[0]]
INGEST_INPUTS = {V_INGEST: MESH_INPUTS}
SEGMENT_INPUTS = {
    chain["segment"]: {"labels": LABELS, "truth": TRUTH, "inherit": []}
    for chain in CHAINS.values()
}
TABLE_SETS = {}


CHAIN_STAGES = (
    "segment", "align", "graphs", "intersections", "interpolate", "export", "render",
    "evaluate",
)


def _index_chains(chains):
    return {(stage, chain[stage]): chain for chain in chains for stage in CHAIN_STAGES}


_BY_VERSION = _index_chains(CHAINS.values())


def chain_of(stage, version):
    """The chain a stage version belongs to."""
    try:
        return _BY_VERSION[(stage, version)]
    except KeyError:
        raise PartmorphError(
            f"{stage} version {version} is not one of this config's"
        ) from None


def settled(files):
    """`files` (a path, or a list or dict of them) flagged ancient: a version
    names what made it, so a newer file upstream is no reason to redo it in
    place (a changed one is reported at parse time, below)."""
    if isinstance(files, dict):
        return {key: settled(value) for key, value in files.items()}
    if isinstance(files, (list, tuple)):
        return [settled(f) for f in files]
    # A copy: flagging a rule's output object would flag that output too.
    return ancient(str(files))


def artifact(stage, chain, name):
    """Path of an artifact of `stage` in `chain` (an input: `settled`)."""
    return settled(f"{ROOT}/{chain['db']}/{stage}/{chain[stage]}/{name}")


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
        try:
            drawn = random_pairs(
                len(NAMES), INTERPOLATE["random_pairs"], INTERPOLATE["pairs_seed"]
            )
        except PartmorphError as error:
            _fail(f"interpolate.random_pairs: {error}")
        pairs += [(NAMES[s], NAMES[t]) for s, t in drawn]
    return list(dict.fromkeys(pairs))


PAIRS = _pairs()
if not PAIRS:
    _fail("interpolate: no pairs (set interpolate.pairs or interpolate.random_pairs)")

# Augmentation (rules/augment.smk): pairs of the original database whose
# sampled sequences feed a new database with a chain of its own at the main
# part count; its segmentation is the main one, transferred. AUGMENT is the
# config section (as SEGMENT, ALIGN, ... are theirs), AUGMENTATION_ON whether
# it asks for any pairs (then rules/augment.smk is included), AUGMENTED_DB the
# new database's name and AUGMENTED_CHAIN its stage versions (as MAIN is the
# original's).
AUGMENT = config["augment"]
AUGMENTATION_ON = AUGMENT["pairs"] > 0
AUGMENT_PAIRS = []
if AUGMENTATION_ON:
    try:
        AUGMENT_PAIRS = [
            (NAMES[s], NAMES[t])
            for s, t in augmentation_pairs(len(NAMES), AUGMENT["pairs"], AUGMENT["seed"])
        ]
        AUGMENT_ALPHAS = [float(a) for a in sample_alphas(AUGMENT["samples"])]
    except PartmorphError as error:
        _fail(f"augment: {error}")
    try:
        admission_count(
            len(NAMES),
            len(AUGMENT_PAIRS) * AUGMENT["samples"],
            AUGMENT["admit_count"],
            AUGMENT["admit_fraction"],
        )
    except TooFewSamples as error:
        _fail(
            f"augment: {error} ({len(AUGMENT_PAIRS)} augment.pairs x "
            f"{AUGMENT['samples']} augment.samples); admit fewer "
            "(augment.admit_count or augment.admit_fraction) or score more"
        )
    except PartmorphError as error:
        _fail(f"augment: {error}")
    if "parts" not in EVALUATE["methods"]:
        _fail("augment: evaluate.methods must include parts to compare the databases")
    AUGMENTED_DB = AUGMENT["name"] or f"{DB}-A"
    if AUGMENTED_DB == DB:
        _fail(f"augment.name: the augmented database cannot be called {DB!r} too")
    # Its folder must not be another database's: their `latest` links would
    # mix (the versions stay apart). Checked once, by the main process.
    if workflow.is_main_process:
        _foreign = foreign_ingest_input(f"{ROOT}/{AUGMENTED_DB}", DB)
        if _foreign is not None:
            _fail(
                f"augment.name: {ROOT}/{AUGMENTED_DB} holds another database's "
                f"results (its ingest read {_foreign}): name the augmented "
                "database differently"
            )
    V_AUGMENT = _version(
        "augment", {**AUGMENT, "name": AUGMENTED_DB}, [MAIN["interpolate"]]
    )
    AUGMENT_DIR = f"{RESULTS}/augment/{V_AUGMENT}"
    V_INGEST_AUGMENTED = _version("ingest", {}, [V_AUGMENT])
    INGEST_INPUTS[V_INGEST_AUGMENTED] = [f"{AUGMENT_DIR}/{AUGMENTED_MESHES}"]
    INHERITED = artifact("segment", MAIN, "segmentation.npz")
    AUGMENTED_CHAIN = _chain(
        AUGMENTED_DB,
        V_INGEST_AUGMENTED,
        MAIN["parts"],
        {"inherit": MAIN["segment"]},
        {},
    )
    SEGMENT_INPUTS[AUGMENTED_CHAIN["segment"]] = {
        "labels": [],
        "truth": [],
        "inherit": [INHERITED],
    }
    _BY_VERSION.update(_index_chains([AUGMENTED_CHAIN]))

# Evaluation pairs: never an augmentation pair (either way round).
_index = {name: i for i, name in enumerate(NAMES)}
if 2 * len(AUGMENT_PAIRS) >= len(NAMES) * (len(NAMES) - 1):
    _fail(
        f"augment.pairs: {len(AUGMENT_PAIRS)} is every pair of the {len(NAMES)} "
        "shapes, and the evaluation takes none of them (either way round): ask "
        "for fewer"
    )
EVALUATION_PAIRS = [
    (NAMES[s], NAMES[t])
    for s, t in evaluation_pairs(
        len(NAMES),
        EVALUATE["pairs"],
        EVALUATE["seed"],
        [(_index[s], _index[t]) for s, t in AUGMENT_PAIRS],
    )
]
# The tables' version names their pairs: other pairs are other tables.
V_TABLES = _version(
    "tables", {"pairs": EVALUATION_PAIRS}, [c["evaluate"] for c in CHAINS.values()]
)
TABLE_SETS[V_TABLES] = (DB, list(CHAINS.values()))
DATABASES = [DB]
if AUGMENTATION_ON:
    V_TABLES_AUGMENTED = _version(
        "tables", {"pairs": EVALUATION_PAIRS}, [AUGMENTED_CHAIN["evaluate"]]
    )
    TABLE_SETS[V_TABLES_AUGMENTED] = (AUGMENTED_DB, [AUGMENTED_CHAIN])
    V_COMPARISON = _version(
        "comparison",
        {"pairs": EVALUATION_PAIRS},
        [MAIN["evaluate"], AUGMENTED_CHAIN["evaluate"]],
    )
    DATABASES.append(AUGMENTED_DB)


wildcard_constraints:
    db="|".join(re.escape(name) for name in DATABASES),
    version="[0-9a-f]{10}",
    method="|".join(METHODS),
    source="[^/]+",
    target="[^/]+",


SEQUENCE = "{method}/{source}/{target}"
PAIR = "{source}/{target}"


def sequence_outputs():
    """The interpolate rule's outputs: each method's frames, summary and timings."""
    out = {}
    for method in SEQUENCE_METHODS:
        where = f"{ROOT}/{{db}}/interpolate/{{version}}/{method}/{PAIR}"
        out[f"{method}_frames"] = f"{where}/frames.npz"
        out[f"{method}_summary"] = f"{where}/summary.json"
        out[f"{method}_timings"] = f"{where}/timings.json"
    return out


def expand_sequences():
    """Every exported sequence (meshes, .glb) and summary of the configured pairs."""
    out = []
    for method in INTERPOLATE["methods"]:
        for source, target in PAIRS:
            out.append(artifact("export", MAIN, f"{method}/{source}/{target}/frames"))
            out.append(artifact("export", MAIN, f"{method}/{source}/{target}/sequence.glb"))
            out.append(artifact("interpolate", MAIN, f"{method}/{source}/{target}/summary.json"))
    return out


# The run's provenance, versioned by the whole config it used and the
# database read: another config or other meshes, another file. Of the
# database's path and generate (the default config's), the one it read.
_UNUSED_SOURCE = "path" if GENERATE is not None else "generate"
USED_CONFIG = {
    **config,
    "database": {k: v for k, v in config["database"].items() if k != _UNUSED_SOURCE},
}
V_PROVENANCE = _version("provenance", USED_CONFIG, [V_INGEST])


def expand_pictures():
    """The segmentation picture and the pictures of the first render.pairs pairs."""
    out = [artifact("render", MAIN, "segmentation/segmentation.png")]
    for source, target in PAIRS[: RENDER["pairs"]]:
        out.append(artifact("render", MAIN, f"{source}/{target}/viewer"))
    return out


def viewer_script(wildcards):
    """Input function of render_pair: the built viewer script, so that a
    missing one stops the run before any job (at the DAG), not at the render."""
    return settled(bundle_path())


def render_inputs(wildcards):
    """Input function of render_pair: every method's frames, summary and .glb."""
    chain = chain_of("render", wildcards.version)
    pair = f"{wildcards.source}/{wildcards.target}"
    out = {}
    for method in INTERPOLATE["methods"]:
        out[f"{method}_frames"] = artifact("interpolate", chain, f"{method}/{pair}/frames.npz")
        out[f"{method}_summary"] = artifact("interpolate", chain, f"{method}/{pair}/summary.json")
        out[f"{method}_glb"] = artifact("export", chain, f"{method}/{pair}/sequence.glb")
    return out


TABLES = ("table1.csv", "table1.md", "table2.csv", "table2.md", "frames.png", "timings.png")


def expand_tables(version=V_TABLES):
    """The evaluation tables of one table set (default: the original database's)."""
    db = TABLE_SETS[version][0]
    return [f"{ROOT}/{db}/tables/{version}/{name}" for name in TABLES]


def ingest_inputs(wildcards):
    """Input function of ingest: the mesh files (or directory) of the database."""
    return settled(INGEST_INPUTS[wildcards.version])


def segment_inputs(wildcards):
    """Input function of segment: the database and whatever labels it reads."""
    chain = chain_of("segment", wildcards.version)
    return {
        "database": artifact("ingest", chain, "database.npz"),
        **settled(SEGMENT_INPUTS[chain["segment"]]),
    }


def table_inputs(wildcards):
    """Input function of tables: per part count and evaluation pair its scores
    and every method's timings, and per part count its graphs' timings, each
    named by what it is (scores/<parts>/<source>/<target>,
    timings/<parts>/<method>/<source>/<target>, graphs/<parts>)."""
    out = {}
    for chain in TABLE_SETS[wildcards.version][1]:
        parts = chain["parts"]
        for source, target in EVALUATION_PAIRS:
            pair = f"{source}/{target}"
            out[f"scores/{parts}/{pair}"] = artifact("evaluate", chain, f"{pair}/scores.json")
            for method in EVALUATE["methods"]:
                out[f"timings/{parts}/{method}/{pair}"] = artifact(
                    "interpolate", chain, f"{method}/{pair}/timings.json"
                )
        out[f"graphs/{parts}"] = artifact("graphs", chain, "timings.json")
    return out


def augment_samples(wildcards):
    """Input function of augment_database: every pair's samples, named
    samples/<source>/<target>."""
    return {
        f"samples/{s}/{t}": settled(
            expand(rules.augment_sample.output.samples, source=s, target=t)[0]
        )
        for s, t in AUGMENT_PAIRS
    }


def evaluation_sequences(wildcards):
    """Input function of evaluate: the pair's frames of every method."""
    chain = chain_of("evaluate", wildcards.version)
    pair = f"{wildcards.source}/{wildcards.target}"
    return {
        method: artifact("interpolate", chain, f"{method}/{pair}/frames.npz")
        for method in EVALUATE["methods"]
    }


def _version_directories():
    """The folders of every stage version this config reads or writes."""
    dirs = [SYNTHESIZED] if GENERATE is not None else []
    chains = [*CHAINS.values(), *([AUGMENTED_CHAIN] if AUGMENTATION_ON else [])]
    for chain in chains:
        dirs.append(f"{ROOT}/{chain['db']}/ingest/{chain['ingest']}")
        dirs += [artifact(stage, chain, "") for stage in CHAIN_STAGES]
    dirs += [f"{ROOT}/{db}/tables/{version}" for version, (db, _) in TABLE_SETS.items()]
    dirs.append(f"{RESULTS}/provenance/{V_PROVENANCE}")
    if AUGMENTATION_ON:
        dirs += [AUGMENT_DIR, f"{ROOT}/{AUGMENTED_DB}/comparison/{V_COMPARISON}"]
    return list(dict.fromkeys(d.rstrip("/") for d in dirs))


# A finished version is never rerun in place (the profile's rerun triggers
# leave out mtime): a file it holds that no longer matches its manifest is
# reported before any job runs, and nothing downstream of it is touched.
# Checked once, by the main process (cluster jobs parse the workflow too).
if workflow.is_main_process:
    # The check's cache sits with Snakemake's own state, not among the results.
    _problems = verify_outputs(_version_directories(), ".snakemake/partmorph/verified.json")
    if _problems:
        shown = "\n  ".join(_problems[:10])
        more = f"\n  ... and {len(_problems) - 10} more" if len(_problems) > 10 else ""
        raise PartmorphError(
            f"finished artifacts changed since their stage wrote them:\n  {shown}{more}\n"
            "Restore the file, or remove its version folder: it is made again when a "
            "job needs it, or when named as a target (what was made from it is kept)."
        )
    # An interrupt's incomplete marks would cost the next run every job
    # downstream of the marked ones (`workflow.resume`): a job that wrote its
    # manifest finished, one that did not runs again from nothing. Not while
    # another Snakemake runs here: its running jobs' outputs are marked.
    if not snakemake_runs_here(".snakemake"):
        settle_interrupted(".snakemake", _version_directories())
