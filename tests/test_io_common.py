"""Helpers shared by the readers."""

from __future__ import annotations

from eigenmotion.io._common import merge_point_map


def test_merge_point_map_keeps_the_defaults_an_override_does_not_name():
    default = {"l_wrist": "LeftHand", "l_elbow": "LeftForeArm"}
    merged = merge_point_map(default, {"l_wrist": "LeftWrist", "r_wrist": "RightHand"})
    assert merged == {"l_wrist": "LeftWrist", "l_elbow": "LeftForeArm", "r_wrist": "RightHand"}
    assert merge_point_map(default, None) == default
    assert merge_point_map(default, {}) == default
    assert default == {"l_wrist": "LeftHand", "l_elbow": "LeftForeArm"}  # not modified
