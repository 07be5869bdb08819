"""Registers the ``depth-geometry`` perceptor and the ``gaitstack perception`` commands."""

from __future__ import annotations

import gaitstack

from gaitstack_perception.depth_geometry import DepthGeometry, DepthGeometryParams
from gaitstack_perception.perceive_course import PerceiveCourse, PerceiveCourseParams
from gaitstack_perception.segmenter import Segmenter, SegmenterParams


@gaitstack.hookimpl
def gaitstack_perceptors():
    yield gaitstack.PerceptorSpec(
        "depth-geometry",
        "Terrain class, boundary, slope / step height and passable region from depth geometry (no learning)",
        DepthGeometry,
        DepthGeometryParams,
    )
    yield gaitstack.PerceptorSpec(
        "segmenter",
        "Instance masks of floor, slope, steps, shelf, hydrant, exit from RGB-D (small ONNX network)",
        Segmenter,
        SegmenterParams,
    )


@gaitstack.hookimpl
def gaitstack_tasks():
    yield gaitstack.TaskSpec(
        "perceive-course",
        "Long job: carry the head camera through a course, score the perceptor per frame against the truth",
        PerceiveCourse,
        PerceiveCourseParams,
    )


@gaitstack.hookimpl
def gaitstack_cli(app):
    from gaitstack_perception.perception_cli import add_perception_commands

    add_perception_commands(app)
