"""Tests of what the parse knows of a generated family (partmorph.families)."""

from partmorph.families import shape_names


def test_generated_names_are_padded_to_the_familys_size():
    assert shape_names(1000)[:2] == ("pose_0000", "pose_0001")
    names = shape_names(10_000)
    assert names[1] == "pose_00001" and names[-1] == "pose_09999"
    assert sorted(names) == list(names)
