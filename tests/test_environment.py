"""The rules' conda environment installs what the package depends on."""

import re
import tomllib
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]


def _pins(requirements):
    """name -> version of `name==version` requirements, names normalised
    (PEP 503: case and runs of -, _ and . do not matter)."""
    pins = {}
    for requirement in requirements:
        name, version = re.fullmatch(
            r"\s*([\w.-]+)\s*==\s*(\S+)\s*", requirement
        ).groups()
        pins[re.sub(r"[-_.]+", "-", name).lower()] = version
    return pins


def test_the_conda_environment_pins_the_packages_runtime_dependencies():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    # The scripts run under snakemake: the `workflow` extra is a runtime need.
    wanted = _pins(
        project["dependencies"] + project["optional-dependencies"]["workflow"]
    )
    env = yaml.safe_load((ROOT / "envs/partmorph.yaml").read_text())
    (pip,) = [d["pip"] for d in env["dependencies"] if isinstance(d, dict)]
    pinned = _pins(pip)
    missing = {k: v for k, v in wanted.items() if pinned.get(k) != v}
    extra = {k: v for k, v in pinned.items() if wanted.get(k) != v}
    assert not missing and not extra, (
        f"envs/partmorph.yaml lacks or pins otherwise {missing}; "
        f"pins beyond pyproject.toml {extra}"
    )
    python = re.fullmatch(r">=\s*(\d+\.\d+)", project["requires-python"])[1]
    assert f"python={python}" in env["dependencies"]
