"""The package's layers (README, The library): the maths at the top level,
`io/` (files), `present/` (pictures, tables, the viewer) and `workflow/`
(the pipeline of stages, provenance, manifests, the rule scripts' stage). A
module never imports one downstream of it, and the maths touches no file:
what it keeps (fTetWild volumes, remeshing) goes through a cache its caller
passes."""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "partmorph"
LAYERS = ("io", "present", "workflow")
NOT_BELOW = {
    # layer: the layers (and the command line) it may not import
    "maths": {"io", "present", "workflow", "cli"},
    "io": {"present", "workflow", "cli"},
    "present": {"workflow", "cli"},
    "workflow": {"cli"},
}
FILE_MODULES = {"os", "pathlib", "shutil", "tempfile", "glob", "subprocess", "io"}
"""Standard modules that reach files; the maths imports none of them, but for
`SCRATCH`."""
SCRATCH = {"metrics.py": {"tempfile"}}
"""fTetWild leaves a file in the working directory: `metrics._tetrahedra` runs
it in a temporary one."""
FILE_CALLS = {
    "open", "read_text", "write_text", "read_bytes", "write_bytes", "mkdir",
    "unlink", "rmtree", "save", "savez", "load", "save_npz", "load_npz",
}  # fmt: skip


def _layer(path: Path) -> str:
    relative = path.relative_to(PACKAGE)
    return relative.parts[0] if len(relative.parts) > 1 else "maths"


def _modules() -> list[Path]:
    return sorted(p for p in PACKAGE.rglob("*.py") if p.name != "__init__.py")


def _imported(path: Path) -> set[str]:
    """The first component below partmorph of every partmorph module that
    `path` imports (relative imports resolved)."""
    package = path.relative_to(PACKAGE.parent).with_suffix("").parts[:-1]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            base = list(package[: len(package) - node.level + 1]) if node.level else []
            names = [*base, *(node.module.split(".") if node.module else [])]
            if names[:1] == ["partmorph"]:
                below = names[1:2] or [alias.name for alias in node.names]
                found.update(below)
        elif isinstance(node, ast.Import):
            for alias in node.names:
                parts = alias.name.split(".")
                if parts[0] == "partmorph" and len(parts) > 1:
                    found.add(parts[1])
    return found


def test_the_layers_are_the_ones_the_readme_names():
    assert {p.name for p in PACKAGE.iterdir() if (p / "__init__.py").exists()} == set(
        LAYERS
    )


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_module_imports_one_downstream_of_it(path):
    if path.name == "cli.py":
        return  # the command line stands on everything
    imported = _imported(path)
    layers = {name if name in LAYERS or name == "cli" else "maths" for name in imported}
    assert not layers & NOT_BELOW[_layer(path)], sorted(imported)


@pytest.mark.parametrize(
    "path",
    [p for p in _modules() if _layer(p) == "maths" and p.name != "cli.py"],
    ids=lambda p: str(p.relative_to(PACKAGE)),
)
def test_the_maths_touches_no_file(path):
    tree = ast.parse(path.read_text())
    imported = {
        alias.name.split(".")[0]
        for node in ast.walk(tree)
        if isinstance(node, ast.Import)
        for alias in node.names
    } | {
        node.module.split(".")[0]
        for node in ast.walk(tree)
        if isinstance(node, ast.ImportFrom) and node.module and not node.level
    }
    allowed = SCRATCH.get(path.name, set())
    assert not (imported & FILE_MODULES) - allowed, sorted(imported & FILE_MODULES)
    calls = {
        node.func.attr if isinstance(node.func, ast.Attribute) else node.func.id
        for node in ast.walk(tree)
        if isinstance(node, ast.Call)
        and isinstance(node.func, ast.Attribute | ast.Name)
    }
    assert not calls & FILE_CALLS, sorted(calls & FILE_CALLS)


def test_the_readme_lists_every_public_module():
    readme = (PACKAGE.parents[1] / "README.md").read_text()
    table = readme[readme.index("## The library") : readme.index("## Speed")]
    names = [
        "partmorph." + ".".join(p.relative_to(PACKAGE).with_suffix("").parts)
        for p in _modules()
        if not p.name.startswith("_")
    ]
    assert [name for name in names if f"| `{name}` |" not in table] == []
