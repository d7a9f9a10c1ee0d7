import dataclasses

import numpy as np
import pytest
import yaml
from conftest import ROOT

from partmorph.errors import PartmorphError
from partmorph.query import (
    MAX_BLEND_WIDTH,
    MAX_CONTACT_ROUTES,
    MAX_SEAM_WIDTH,
    MAX_TAUBIN_PASSES,
    METHODS,
    PROGRESSES,
    STRETCHES,
    Query,
    QueryError,
    config_query,
    unused_settings,
)
from partmorph.segmentation import SEGMENTATION_SHAPES
from partmorph.workflow.pipeline import DEFAULT_PARTS

SCHEMA = yaml.safe_load((ROOT / "config" / "schema.yaml").read_text())


def test_the_schema_defaults_are_the_query_defaults():
    interpolate = SCHEMA["properties"]["interpolate"]["properties"]
    # The config runs several methods (interpolate.methods), the rest is one
    # query's.
    names = [f.name for f in dataclasses.fields(Query) if f.name != "method"]
    assert {name: interpolate[name]["default"] for name in names} == {
        name: getattr(Query(), name) for name in names
    }
    assert interpolate["methods"]["items"]["enum"] == list(METHODS)
    evaluate = SCHEMA["properties"]["evaluate"]["properties"]
    assert evaluate["methods"]["items"]["enum"] == list(METHODS)
    assert interpolate["stretch"]["enum"] == list(STRETCHES)
    assert interpolate["progress"]["enum"] == list(PROGRESSES)
    assert interpolate["contact_routes"]["maximum"] == MAX_CONTACT_ROUTES
    segment = SCHEMA["properties"]["segment"]["properties"]
    assert segment["parts"]["default"] == DEFAULT_PARTS
    assert segment["max_shapes"]["default"] == SEGMENTATION_SHAPES


@pytest.mark.parametrize(
    "field, cap",
    [("seam_width", MAX_SEAM_WIDTH), ("blend_width", MAX_BLEND_WIDTH),
     ("taubin_passes", MAX_TAUBIN_PASSES),
     ("contact_routes", MAX_CONTACT_ROUTES)],
)  # fmt: skip
def test_integer_parameters_are_refused_outside_zero_to_their_cap(field, cap):
    assert getattr(Query(**{field: cap}), field) == cap
    assert getattr(Query(**{field: 0}), field) == 0
    words = field.replace("_", " ")
    for bad in (-1, cap + 1):
        with pytest.raises(QueryError, match=f"{words} must be between 0 and {cap}"):
            Query(**{field: bad})
    for bad in (2.5, True, "2"):
        with pytest.raises(QueryError, match=f"^{words} must be an integer, got "):
            Query(**{field: bad})


def test_bad_parameters_are_named_by_whoever_asks():
    for factor in (0, -1, np.inf, np.nan, "1.5", True):
        with pytest.raises(PartmorphError, match="the prune factor must be a "):
            Query(prune_factor=factor)
    assert Query(prune_factor=np.float64(2.0)).prune_factor == 2.0
    with pytest.raises(
        QueryError, match="^avoid self intersecting must be True, False or None"
    ):
        Query(avoid_self_intersecting="no")
    with pytest.raises(QueryError) as error:
        Query(prune_factor=np.inf)
    assert error.value.field == "prune_factor"
    assert error.value.named("--prune-factor") == (
        "--prune-factor must be a positive finite number, got inf"
    )
    with pytest.raises(PartmorphError, match="unknown method 'magic'; choose one"):
        Query("magic")
    with pytest.raises(PartmorphError, match="unknown stretch 'wide'; choose one"):
        Query(stretch="wide")
    with pytest.raises(PartmorphError, match="unknown progress 'fast'; choose one"):
        Query(progress="fast")
    # The workflow's config names its key, and reads only the query's keys.
    with pytest.raises(PartmorphError) as error:
        config_query({"frames": 7, "seam_width": 2, "taubin_passes": -1})
    assert str(error.value) == (
        f"interpolate.taubin_passes must be between 0 and {MAX_TAUBIN_PASSES}, got -1"
    )
    assert config_query({"frames": 7, "stretch": "path"}) == Query(stretch="path")
    assert config_query({"progress": "index"}) == Query(progress="index")


@pytest.mark.parametrize(
    "method, asked, avoids",
    [("parts", None, True), ("paper", None, False), ("whole", None, False),
     ("paper", True, True), ("parts", False, False), ("linear", True, False),
     ("arap", True, False)],
)  # fmt: skip
def test_each_method_avoids_self_intersecting_shapes_as_documented(
    method, asked, avoids
):
    query = Query(method, avoid_self_intersecting=asked)
    assert query.avoids_self_intersecting is avoids


def test_a_query_names_the_options_its_method_does_not_use():
    assert Query().ignored() == () and Query("arap").ignored() == ()
    assert Query("arap", 2.0, stretch="ends", contact_routes=3).ignored() == (
        "prune_factor",
        "stretch",
        "contact_routes",
    )
    assert Query("parts", seam_width=7, avoid_self_intersecting=False).ignored() == (
        "seam_width",
    )
    assert Query("paper", blend_width=2, progress="index").ignored() == ("progress",)
    assert Query("linear", avoid_self_intersecting=True).ignored() == (
        "avoid_self_intersecting",
    )


def test_unused_settings_are_those_no_method_uses():
    query = Query("parts", seam_width=5, contact_routes=2)
    # seam_width is the method paper's; contact_routes the method parts'.
    assert unused_settings(query, ["parts", "linear"]) == {"seam_width": ("paper",)}
    assert unused_settings(query, ["paper", "parts"]) == {}
    assert unused_settings(query, ["arap"]) == {
        "contact_routes": ("parts",),
        "seam_width": ("paper",),
    }
    assert "avoid" in unused_settings(Query(), ["linear", "arap"], avoid=True)
    assert unused_settings(Query(), ["whole"], avoid=True) == {}
