"""Command-line entry points: ``partmorph interpolate``, ``partmorph generate``
and ``partmorph metrics``."""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import fields
from pathlib import Path

import numpy as np

from . import __version__
from .errors import PartmorphError
from .graphs import (
    DEFAULT_NEIGHBOURS,
    DENSE_MAX_SHAPES,
    MAX_DENSE_SHAPES,
    MAX_NEIGHBOURS,
    avoided_shapes,
)
from .interpolate import MAX_FRAMES
from .io.artifacts import (
    DiskCache,
    Terminated,
    ensure_folder,
    ensure_new_directory,
    raise_received,
    remesh_cache,
    sigterm_raises,
    tetwild_folder,
    write_json,
)
from .io.database import MAX_SEED, Database, ingest, write_database
from .io.export import MESH_FORMATS, write_sequence
from .io.meshes import read_mesh
from .metrics import BACKENDS, score_sequence
from .query import (
    MAX_BLEND_WIDTH,
    MAX_CONTACT_ROUTES,
    MAX_SEAM_WIDTH,
    MAX_TAUBIN_PASSES,
    METHODS,
    PATH_METHODS,
    PROGRESSES,
    STRETCHES,
    Query,
    QueryError,
    unused_settings,
)
from .segmentation import MAX_PARTS
from .synthetic import (
    KINDS,
    MAX_RESOLUTION,
    MAX_SHAPES,
    MIN_RESOLUTION,
    articulated_family,
    truth_labels,
)
from .workflow.pipeline import DEFAULT_PARTS, Pipeline, build_pipeline

QUERY = Query()
"""The defaults of the query options."""


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="partmorph", description="Part-based data-driven shape interpolation."
    )
    parser.add_argument("--version", action="version", version=__version__)
    sub = parser.add_subparsers(dest="command", required=True)
    _add_interpolate_parser(sub)
    _add_generate_parser(sub)
    _add_metrics_parser(sub)
    return parser


def _add_interpolate_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "interpolate",
        help="interpolate between two shapes of a database directory",
        description=(
            "Interpolate from SOURCE to TARGET through the shapes of DB_DIR "
            "(OFF/OBJ/PLY meshes in one-to-one vertex correspondence). Frames are "
            "written in the reference's input coordinates (by default the "
            "source's: frame 0 is the source, the last frame the target rigidly "
            "aligned to it)."
        ),
    )
    p.add_argument("db_dir", metavar="DB_DIR", type=Path)
    p.add_argument(
        "--source", required=True, help="source shape name (file name without suffix)"
    )
    p.add_argument("--target", required=True, help="target shape name")
    p.add_argument(
        "--reference",
        help="shape every other one is aligned to, whose areas also choose the "
        "dominant part (default: the source)",
    )
    _add_part_options(p)
    _add_query_options(p)
    _add_output_options(p)


def _add_part_options(p: argparse.ArgumentParser) -> None:
    """Where the parts come from, and the dominant one."""
    parts = p.add_mutually_exclusive_group()
    parts.add_argument(
        "--labels",
        type=Path,
        help=(
            "part label file: one integer per vertex, or a JSON/YAML map "
            "part name -> vertex indices"
        ),
    )
    parts.add_argument(
        "--parts",
        type=int,
        help=f"number of automatic near-rigid parts, 1..{MAX_PARTS} "
        f"(default {DEFAULT_PARTS})",
    )
    p.add_argument(
        "--dominant", help="name of the dominant part (default: largest part)"
    )


def _add_query_options(p: argparse.ArgumentParser) -> None:
    """The method, its graphs and its `query.Query` parameters."""
    p.add_argument(
        "--method",
        choices=METHODS,
        default=QUERY.method,
        help="parts (gradient-domain part-based, the default), paper (the paper's "
        "method as published), whole (M1), linear (M2) or arap (M5)",
    )
    p.add_argument(
        "--frames",
        type=int,
        required=True,
        help=f"number of frames N, 2..{MAX_FRAMES} (alpha = i / (N - 1))",
    )
    p.add_argument(
        "--prune-factor",
        type=float,
        default=QUERY.prune_factor,
        help=f"prune edges heavier than this x the mean (default {QUERY.prune_factor})",
    )
    p.add_argument(
        "--neighbours",
        type=int,
        default=DEFAULT_NEIGHBOURS,
        help=f"k of the k-nearest-neighbour graphs of a large database, "
        f"1..{MAX_NEIGHBOURS} (default {DEFAULT_NEIGHBOURS}); a pair they "
        "cannot connect widens its part's graph",
    )
    p.add_argument(
        "--dense-max-shapes",
        type=int,
        default=DENSE_MAX_SHAPES,
        help=f"the largest database whose graphs are complete, as in the paper; "
        f"larger ones get k-nearest-neighbour graphs, 0..{MAX_DENSE_SHAPES} "
        f"(default {DENSE_MAX_SHAPES})",
    )
    p.add_argument(
        "--avoid",
        default="",
        help="comma-separated shape names that no path may pass through (the "
        "source and target excepted)",
    )
    p.add_argument(
        "--avoid-self-intersecting",
        action=argparse.BooleanOptionalAction,
        default=QUERY.avoid_self_intersecting,
        help="every part avoids the shapes in which that part self-intersects "
        "(default: yes for parts, no for paper and whole)",
    )
    p.add_argument(
        "--stretch",
        choices=STRETCHES,
        default=QUERY.stretch,
        help="method parts: each face's stretch goes straight from the source's "
        "to the target's and a path shape lends only each part's rigid turn "
        "(ends), or its shape follows the path and only its "
        "scale goes from end to end (path; for databases of one subject), or "
        "auto (the default): path where the measured (not synthesized) shapes' "
        "surface areas spread by less than 5%% (one subject), else ends",
    )
    p.add_argument(
        "--progress",
        choices=PROGRESSES,
        default=QUERY.progress,
        help="method parts: how far along its path each part is at an alpha: "
        "by its path shapes' index, as the paper's Bezier curves (index), or "
        "by its path's length, so that all parts progress alike (length, the "
        "default)",
    )
    p.add_argument(
        "--contact-routes",
        type=int,
        default=QUERY.contact_routes,
        metavar="N",
        help=f"method parts: every part, the dominant one too, tries its N "
        f"shortest routes through one other shape and keeps the one whose "
        f"in-betweens have the fewest self-intersecting triangles, 0.."
        f"{MAX_CONTACT_ROUTES} (default {QUERY.contact_routes}: the shortest "
        f"paths); seconds per query",
    )
    p.add_argument(
        "--seam-width",
        type=int,
        default=QUERY.seam_width,
        help=f"method paper: vertex rings smoothed on each side of a seam, "
        f"0..{MAX_SEAM_WIDTH} (default {QUERY.seam_width})",
    )
    p.add_argument(
        "--blend-width",
        type=int,
        default=QUERY.blend_width,
        help=f"method paper: rings on each side of a seam that blend the "
        f"neighbouring parts' motions, 0..{MAX_BLEND_WIDTH} (default "
        f"{QUERY.blend_width}, the paper's merge)",
    )
    p.add_argument(
        "--taubin-passes",
        type=int,
        default=QUERY.taubin_passes,
        help=f"method paper: at most this many Taubin passes, "
        f"0..{MAX_TAUBIN_PASSES} (default {QUERY.taubin_passes})",
    )


def _add_output_options(p: argparse.ArgumentParser) -> None:
    """Where the frames go, in which format, with which extras."""
    p.add_argument(
        "--out",
        type=output_path,
        required=True,
        help="output directory (must not exist, or be an empty folder other than "
        "the current directory and not a symbolic link)",
    )
    p.add_argument(
        "--format",
        choices=MESH_FORMATS,
        default="ply",
        help="frame mesh format (default %(default)s)",
    )
    p.add_argument(
        "--export",
        default="",
        help="comma-separated extras written into OUT_DIR: glb (sequence.glb, the "
        "frames as glTF morph targets), png (filmstrip.png), gif (sequence.gif), "
        "viewer (viewer/index.html, an offline three.js page; implies glb)",
    )
    p.add_argument(
        "--up", help="axis shown upwards in pictures (x, y, z, -x, ...; default: auto)"
    )
    p.add_argument("--view", help="axis towards the camera in pictures (default: auto)")
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")


def output_path(text: str) -> Path:
    """An `--out` path; an empty one is refused here, where Path("") would
    become the current directory."""
    if not text:
        raise argparse.ArgumentTypeError("an empty path")
    return Path(text)


def _add_generate_parser(sub: argparse._SubParsersAction) -> None:
    g = sub.add_parser(
        "generate",
        help="write a generated articulated family as a database directory",
        description=(
            "Write SHAPES seeded poses of a generated character into OUT as "
            "<name>.ply (binary) plus truth_labels.json (the ground-truth parts, "
            "a label map for --labels), as the workflow's synthesize rule does."
        ),
    )
    g.add_argument("kind", choices=KINDS)
    g.add_argument(
        "--shapes", type=int, required=True, help=f"number of poses, 2..{MAX_SHAPES}"
    )
    g.add_argument("--seed", type=int, default=0, help="seed of the poses (default 0)")
    g.add_argument(
        "--resolution",
        type=int,
        help=f"mesh density, {MIN_RESOLUTION}..{MAX_RESOLUTION} (default: the "
        "kind's own, ~3000 vertices)",
    )
    g.add_argument(
        "--out",
        type=output_path,
        required=True,
        help="output directory (new, or an empty folder other than the current "
        "directory and not a symbolic link)",
    )
    g.add_argument("--quiet", action="store_true", help="print nothing but errors")


def _add_metrics_parser(sub: argparse._SubParsersAction) -> None:
    m = sub.add_parser(
        "metrics",
        help="score any mesh sequence: volume change V and self-intersection P",
        description=(
            "Score the in-between FRAME files of a sequence from SOURCE to TARGET "
            "(all with the same faces) and print one JSON object with V, V_lerp, "
            "P, source_P, target_P, warnings (and the volumes and unit they "
            "come from) and per frame its alpha, volume and P; the warnings "
            "(an inside-out mesh, large holes) go to stderr as well."
        ),
    )
    m.add_argument("--source", required=True, type=Path, help="source mesh file")
    m.add_argument("--target", required=True, type=Path, help="target mesh file")
    m.add_argument("frames", metavar="FRAME_FILE", nargs="+", type=Path)
    m.add_argument("--backend", choices=BACKENDS, default="fast", help="volume backend")
    m.add_argument(
        "--cache",
        type=Path,
        default=tetwild_folder(),
        help="directory to cache tetrahedralizations in, so that V repeats "
        "exactly (fTetWild is not deterministic; default %(default)s, the "
        "workflow's)",
    )


def metrics_command(args: argparse.Namespace) -> None:
    try:
        ensure_folder(args.cache)
    except PartmorphError as error:
        raise PartmorphError(f"--cache: {error}") from None
    source, F = read_mesh(args.source)
    target, _ = _same_faces(args.target, F, len(source))
    frames = [_same_faces(path, F, len(source))[0] for path in args.frames]
    scores = score_sequence(
        source, target, np.stack(frames), F, args.backend, DiskCache(args.cache)
    )
    # Frame i of the warnings is the i-th FRAME_FILE.
    for warning in scores["warnings"]:
        print(f"partmorph: warning: {warning}", file=sys.stderr)
    print(json.dumps(scores, indent=2))


def _same_faces(path: Path, F: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    V, G = read_mesh(path)
    if len(V) != n:
        raise PartmorphError(f"{path}: has {len(V)} vertices but the source has {n}")
    if not np.array_equal(G, F):
        raise PartmorphError(f"{path}: its faces differ from the source's")
    return V, G


def _check_ranges(*checks: tuple[str, int | None, int, int]) -> None:
    """Refuse an option outside its range: (option, value, low, high) each;
    a value of None (not given) passes."""
    for option, value, low, high in checks:
        if value is not None and not low <= value <= high:
            raise PartmorphError(
                f"{option} must be between {low} and {high}, got {value}"
            )


def generate_command(args: argparse.Namespace) -> None:
    ensure_new_directory(args.out)
    _check_ranges(
        ("--shapes", args.shapes, 2, MAX_SHAPES), ("--seed", args.seed, 0, MAX_SEED)
    )
    try:
        family = articulated_family(
            args.kind, args.shapes, args.seed, args.resolution, cache=remesh_cache()
        )
    except ValueError as error:
        raise PartmorphError(f"--resolution: {error}") from None
    write_database(
        Database(family.X, family.F, family.names),
        args.out,
        progress=_progress("writing shapes", args.quiet),
        extras=lambda tmp: write_json(tmp / TRUTH_LABELS, truth_labels(family)),
    )
    if not args.quiet:
        print(f"wrote {args.shapes} shapes and {TRUTH_LABELS} to {args.out}")


TRUTH_LABELS = "truth_labels.json"
"""The ground-truth part file of `partmorph generate`'s directory."""

EXPORTS = ("glb", "png", "gif", "viewer")


def _exports(text: str) -> list[str]:
    # A kind named twice is made once.
    kinds = list(dict.fromkeys(k.strip() for k in text.split(",") if k.strip()))
    unknown = [k for k in kinds if k not in EXPORTS]
    if unknown:
        raise PartmorphError(
            f"--export: unknown {', '.join(map(repr, unknown))}; "
            f"choose from {', '.join(EXPORTS)}"
        )
    return kinds


def _progress(label: str, quiet: bool):
    """A one-line progress bar on stderr (when it is a terminal and not quiet)."""
    if quiet or not sys.stderr.isatty():
        return None

    def show(done: int, total: int) -> None:
        bar = "#" * (30 * done // total)
        end = "\n" if done == total else ""
        print(f"\r{label} [{bar:<30}] {done}/{total}", end=end, file=sys.stderr)

    return show


def _write_exports(directory: Path, kinds: list[str], frames, F, alphas, args) -> None:
    """The requested extras of `--export`, into the output's temporary directory."""
    from .io.gltf import write_glb
    from .present.render import filmstrip_and_animation, fit_camera, save_gif, save_png
    from .present.viewer import write_viewer

    if not kinds:
        return
    if set(kinds) & set(PICTURE_EXPORTS):
        camera = fit_camera(frames, args.up, args.view)
    if "glb" in kinds or "viewer" in kinds:
        write_glb(directory / "sequence.glb", frames, F)
    if "viewer" in kinds:
        write_viewer(
            directory / "viewer",
            [(args.method, args.method, directory / "sequence.glb")],
            f"{args.source} -> {args.target}",
            camera.up,
            camera.view,
        )
    if "png" in kinds or "gif" in kinds:
        strip, pictures = filmstrip_and_animation(
            frames, F, camera, alphas, args.source, args.target,
            progress=_progress("rendering", args.quiet),
        )  # fmt: skip
        if "png" in kinds:
            save_png(directory / "filmstrip.png", strip)
        if "gif" in kinds:
            save_gif(directory / "sequence.gif", pictures)


def interpolate_command(args: argparse.Namespace) -> None:
    kinds, query = _checked_request(args)
    db = ingest(args.db_dir)
    source, target = db.index(args.source), db.index(args.target)
    if source == target:
        raise PartmorphError(
            f"--source and --target are both {args.source!r}: nothing to interpolate"
        )
    avoided = _avoided_shapes(args.avoid, db, query, source, target)
    reference = source if args.reference is None else db.index(args.reference)
    pipeline, parts_from = _pipeline(args, db, reference, query)
    segmentation = pipeline.segmentation
    avoid = avoided_shapes(
        segmentation.part_count, db.shape_count, list(avoided.values())
    )
    alphas = np.linspace(0.0, 1.0, args.frames)
    sequence = pipeline.interpolator.interpolate(source, target, alphas, query, avoid)
    summary = {
        "partmorph": __version__,
        "database": str(args.db_dir),
        "frames": args.frames,
        "avoid": {"shapes": list(avoided)},
        "segmentation": {
            "from": parts_from,
            "parts": list(segmentation.part_names),
            "dominant": segmentation.part_names[segmentation.dominant],
        },
        "graphs": None if pipeline.graphs is None else pipeline.graphs.summary(),
        **sequence.summary(db.names, segmentation.part_names),
    }
    weighed = {} if pipeline.graphs is None else {"edge_weights": pipeline.weights_ms}
    summary["timings_ms"] = {**weighed, **sequence.timings_ms}
    write_sequence(
        args.out,
        sequence.frames,
        db.F,
        alphas,
        summary,
        args.format,
        extras=lambda tmp: _write_exports(
            tmp, kinds, sequence.frames, db.F, alphas, args
        ),
        progress=_progress("writing frames", args.quiet) if args.frames >= 20 else None,
    )
    if not args.quiet:
        extra = f" and {', '.join(kinds)}" if kinds else ""
        print(f"wrote {args.frames} frames{extra} to {args.out}")


def _checked_request(args: argparse.Namespace) -> tuple[list[str], Query]:
    """Everything of an interpolation that can be checked before any work:
    the output folder, the extras, the axes, the ranges; the extras and the
    query."""
    from .present.axes import axis_vector, view_direction
    from .present.viewer import bundle_path

    ensure_new_directory(args.out)
    kinds = _exports(args.export)
    up, view = (None if a is None else axis_vector(a) for a in (args.up, args.view))
    if up is not None and view is not None:
        view_direction(up, view)
    if "viewer" in kinds:
        bundle_path()
    # The caps are the config schema's maxima too (the library's constants).
    _check_ranges(
        ("--frames", args.frames, 2, MAX_FRAMES),
        ("--parts", args.parts, 1, MAX_PARTS),
        ("--neighbours", args.neighbours, 1, MAX_NEIGHBOURS),
        ("--dense-max-shapes", args.dense_max_shapes, 0, MAX_DENSE_SHAPES),
    )
    try:
        # Every field of the query is an option of the same name.
        query = Query(**{f.name: getattr(args, f.name) for f in fields(Query)})
    except QueryError as error:
        option = f"--{error.field.replace('_', '-')}"
        raise PartmorphError(error.named(option)) from None
    # Options the method (or the extras) do not use: said, not silently
    # dropped.
    ignored = unused_settings(query, (query.method,), bool(args.avoid.strip()))
    takes_path = query.method in PATH_METHODS
    # A method that takes no path gets no graphs (`_pipeline`).
    unused_graphs = [
        name
        for name, default in GRAPH_OPTIONS.items()
        if not takes_path and getattr(args, name) != default
    ]
    pictures = set(kinds) & set(PICTURE_EXPORTS)
    unused_axes = [] if pictures else [a for a in ("up", "view") if getattr(args, a)]
    if not args.quiet:
        method = query.method
        for name, users in ignored.items():
            # The switch as typed: --no-avoid-self-intersecting sets it False.
            typed = f"no_{name}" if getattr(args, name, None) is False else name
            _warn_ignored(typed, f"--method {_either(users)}", f"ignored for {method}")
        for name in unused_graphs:
            paths = f"--method {_either(PATH_METHODS)}"
            _warn_ignored(name, paths, f"ignored ({method} walks no graph)")
        for name in unused_axes:
            exports = f"--export {_either(PICTURE_EXPORTS)}"
            _warn_ignored(name, exports, "ignored (no picture is made)")
    return kinds, query


GRAPH_OPTIONS = {"neighbours": DEFAULT_NEIGHBOURS, "dense_max_shapes": DENSE_MAX_SHAPES}
"""The graphs' options and their defaults: only the path methods search them."""
PICTURE_EXPORTS = ("png", "gif", "viewer")
"""The extras that `--up` and `--view` orient."""


def _either(names: tuple[str, ...]) -> str:
    """The names as a list in prose: a; a or b; a, b or c."""
    return " or ".join([", ".join(names[:-1]), names[-1]] if names[1:] else names)


def _warn_ignored(name: str, users: str, outcome: str) -> None:
    """Warns that the option `name` ("seam_width") applies only to `users`
    ("--method paper"), and what comes of it here."""
    print(f"partmorph: warning: --{name.replace('_', '-')} applies only to "
          f"{users}; {outcome}", file=sys.stderr)  # fmt: skip


def _avoided_shapes(
    text: str, db: Database, query: Query, source: int, target: int
) -> dict[str, int]:
    """The shapes of `--avoid` that the query avoids, name -> index: every
    one is checked, but linear and ARAP take no path, so they avoid nothing,
    and the ends never are."""
    names = [name.strip() for name in text.split(",") if name.strip()]
    indices = [db.index(name) for name in names]
    takes_path = query.method in PATH_METHODS
    kept = {name: i for name, i in zip(names, indices, strict=True)
            if takes_path and i not in (source, target)}  # fmt: skip
    return kept


def _pipeline(
    args: argparse.Namespace, db: Database, reference: int, query: Query
) -> tuple[Pipeline, str]:
    """The database segmented (`--labels` or `--parts`), aligned on the
    reference and, for a method that takes a path, weighed (the graphs of
    10,000 shapes take a minute); and where its parts came from."""
    K = DEFAULT_PARTS if args.parts is None else args.parts
    pipeline = build_pipeline(
        db, reference, K, args.labels, args.dominant,
        neighbours=args.neighbours, dense_max_shapes=args.dense_max_shapes,
        graphs=query.method in PATH_METHODS,
    )  # fmt: skip
    if args.labels is not None:
        return pipeline, str(args.labels)
    found = pipeline.segmentation.part_count
    if found < K and not args.quiet:
        # Pieces too small to stay connected join a neighbour.
        print(f"partmorph: found {found} connected parts of the {K} asked for",
              file=sys.stderr)  # fmt: skip
    return pipeline, f"automatic, K={K}"


AXIS_OPTIONS = ("--up", "--view")
"""Options whose value may begin with "-" (an axis such as -z)."""


def _joined_axes(argv: list[str]) -> list[str]:
    """`--up -z` as `--up=-z`: argparse reads a value that begins with "-"
    as an option, and would say `--up` expected one argument."""
    joined, rest = [], iter(argv)
    for word in rest:
        if word == "--":  # what follows is no option
            joined += [word, *rest]
            break
        if word in AXIS_OPTIONS:
            value = next(rest, None)
            if value is not None and value.startswith("-") and value[1:2] != "-":
                word = f"{word}={value}"
            elif value is not None:
                joined.append(word)
                word = value
        joined.append(word)
    return joined


def _said(error: PartmorphError | OSError) -> str:
    """An error as a user reads it: an `OSError` as "<file>: <reason>" (a
    rename's "<file> -> <other file>: <reason>")."""
    if isinstance(error, OSError) and error.filename is not None and error.strerror:
        names = (str(n) for n in (error.filename, error.filename2) if n is not None)
        return f"{' -> '.join(names)}: {error.strerror}"
    return str(error)


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(_joined_axes(sys.argv[1:] if argv is None else argv))
    command = {
        "interpolate": interpolate_command,
        "generate": generate_command,
        "metrics": metrics_command,
    }
    try:
        with sigterm_raises():
            command[args.command](args)
            raise_received()  # one a library swallowed (metrics' report)
    except (PartmorphError, OSError) as error:
        print(f"partmorph: error: {_said(error)}", file=sys.stderr)
        return 1
    except MemoryError:
        print("partmorph: error: not enough memory", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("partmorph: interrupted; no partial output is left", file=sys.stderr)
        return 130
    except Terminated:
        print("partmorph: terminated; no partial output is left", file=sys.stderr)
        return 143
    return 0


if __name__ == "__main__":
    sys.exit(main())
