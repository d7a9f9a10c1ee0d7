import json
import subprocess

import numpy as np
import pytest
from conftest import ROOT, bent_tubes, required_tool

from partmorph.errors import PartmorphError
from partmorph.io.gltf import read_glb, write_glb

VALIDATOR = ROOT / "node_modules" / "gltf-validator"


def validate(path) -> dict:
    required_tool(VALIDATOR, "npm ci")
    result = subprocess.run(
        ["node", str(ROOT / "tests/js/validate_gltf.mjs"), str(path)],
        capture_output=True, text=True, check=True,
    )  # fmt: skip
    return json.loads(result.stdout)


def test_glb_passes_the_khronos_validator_and_round_trips(tmp_path):
    X, F, _ = bent_tubes(m=5, seed=2)
    X = X * 40.0 + 100.0  # away from the origin: offsets, not positions, are stored
    path = write_glb(tmp_path / "s.glb", X, F)
    report = validate(path)
    assert report["issues"]["numErrors"] == 0, report["issues"]["messages"]
    assert report["issues"]["numWarnings"] == 0, report["issues"]["messages"]
    info = report["info"]
    assert info["animationCount"] == 1 and info["hasMorphTargets"]
    frames, faces = read_glb(path)
    assert np.array_equal(faces, F)
    np.testing.assert_allclose(frames, X, rtol=0, atol=4 * np.spacing(np.float32(200)))


def test_glb_refuses_what_is_not_a_sequence(tmp_path):
    X, F, _ = bent_tubes(m=3, seed=0)
    with pytest.raises(PartmorphError, match="T >= 2"):
        write_glb(tmp_path / "one.glb", X[:1], F)
    bad = X.copy()
    bad[1, 4, 0] = np.nan
    with pytest.raises(PartmorphError, match="non-finite"):
        write_glb(tmp_path / "nan.glb", bad, F)
    assert not list(tmp_path.iterdir())
