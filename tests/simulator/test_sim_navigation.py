"""Navigation plans collision-free paths on an occupancy grid of the map's static bodies (grown by the
base's radius) and follows them: an obstacle between two regions is driven around, a passage nothing gets
through is a failure that names the obstacle, and a leg the grid has free is driven straight as before."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from simulator.execution import run_plan
from simulator.geometry import Pose
from simulator.navigation import build_grid, plan_path
from simulator.platforms import platform_named
from simulator.semantic_map import MapObject, read_semantic_map
from simulator.world import World

START, CABINET = (3.0, 3.0), (1.0, 1.75)  # start-region and cabinet1-reachable-space of the paper world


def with_objects(paper_world, *boxes):
    m = read_semantic_map(paper_world)
    objects = dict(m.objects)
    for name, position, size in boxes:
        objects[name] = MapObject(name, f"urn:test:{name}", ("Box",), Pose(position), size)
    return dataclasses.replace(m, objects=objects, source=f"{m.source} + {len(boxes)} boxes")


def drive(semantic_map, robot="amigo"):
    poses = []
    report = run_plan(
        semantic_map,
        robot,
        [("!move-to", f"{robot}-robot1", "start-region", "cabinet1-reachable-space")],
        record=False,
        frame_callback=lambda f: poses.append(f["poses"]),
        frame_rate=20.0,
        goal=("coke1", "cabinet1-top"),
    )
    return report, poses


def test_a_grid_path_goes_round_a_box_and_is_none_when_walled_in(paper_world):
    m = with_objects(paper_world, ("crate", (2.0, 2.375, 0.4), (0.6, 0.6, 0.8)))
    world = World(m)
    try:
        grid = build_grid(world, 0.3)
        assert grid.blocked_along(START, CABINET, clear=0.3) == "crate"
        path = plan_path(grid, START, CABINET)
        assert path is not None and len(path) >= 2 and np.allclose(path[-1], CABINET)
        here = np.array(START)
        for point in path:  # every leg clear of the crate grown by the radius
            assert grid.blocked_along(here, point, clear=0.3) is None
            here = point
    finally:
        world.close()


@pytest.mark.parametrize("robot", ["amigo", "cob3-4"])
def test_an_obstacle_between_two_regions_is_driven_around(paper_world, robot):
    crate = (2.0, 2.375)
    report, poses = drive(with_objects(paper_world, ("crate", (*crate, 0.4), (0.6, 0.6, 0.8))), robot)
    assert report.steps[0].outcome == "done", report.steps[0].reason
    base = f"{robot}/{platform_named(robot).base_link}"
    closest = min(math.dist(p[base][:2], crate) for p in poses)
    assert closest > 0.3 + 0.3, closest  # the crate's half-width plus the base's radius, at least


def test_a_passage_nothing_gets_through_fails_naming_the_obstacle(paper_world):
    x, y = START
    ring = [
        ("fence-n", (x, y + 0.9, 0.5), (2.0, 0.2, 1.0)),
        ("fence-s", (x, y - 0.9, 0.5), (2.0, 0.2, 1.0)),
        ("fence-e", (x + 0.9, y, 0.5), (0.2, 2.0, 1.0)),
        ("fence-w", (x - 0.9, y, 0.5), (0.2, 2.0, 1.0)),
    ]
    report, _ = drive(with_objects(paper_world, *ring))
    step = report.steps[0]
    assert step.outcome == "failed"
    assert "the passage is blocked by fence-" in step.reason and "no path round it" in step.reason


def test_a_free_leg_is_driven_straight_as_before(paper_world):
    """Without the crate the route is the straight waypoint line: same simulated duration as the
    trapezoid of its length (the planner's expected times depend on it)."""
    report, poses = drive(read_semantic_map(paper_world))
    assert report.steps[0].outcome == "done"
    base = f"amigo/{platform_named('amigo').base_link}"
    a, b = np.array(START), np.array(CABINET)
    d = (b - a) / np.linalg.norm(b - a)
    off_line = max(abs(float(d[0] * (p[base][1] - a[1]) - d[1] * (p[base][0] - a[0]))) for p in poses)
    assert off_line < 0.05
