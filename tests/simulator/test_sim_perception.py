"""Passive perception reports things where they are (issue 13): the door is a leaf on a prismatic joint,
so the jointed body's base stays at the closed pose while the leaf slides; the door is seen, and
reported, where its leaf is."""

from __future__ import annotations

import math

import numpy as np
import pytest

from simulator.geometry import Pose
from simulator.perception import PassivePerception
from simulator.platforms import AMIGO
from simulator.robot import Robot
from simulator.semantic_map import read_semantic_map
from simulator.world import World


@pytest.fixture
def world(paper_world):
    w = World(read_semantic_map(paper_world))
    yield w
    w.close()


def _look(world: World, perception: PassivePerception, seen: list) -> dict:
    seen.clear()
    perception.next_time = 0.0
    perception(world)
    return {d.object: d for d in seen}


def test_the_door_is_seen_where_its_leaf_is_not_where_its_frame_is(world):
    door = world.doors["door1"]
    closed = door.closed.copy()
    robot = Robot(world.bullet, AMIGO)
    # 3 m in front of the door, facing it.
    world.attach_robot(robot, Pose((closed[0] - 3.0, closed[1], 0.0), (0.0, 0.0, 0.0, 1.0)))
    world.step(30)
    seen: list = []
    perception = PassivePerception(robot, seen.append, half_angle=math.radians(40))

    shut = _look(world, perception, seen)
    assert "door1" in shut
    assert shut["door1"].pose.position == pytest.approx(tuple(closed), abs=0.01)

    door.press(world.time)  # a third of the way open: the leaf still covers the frame's centre
    while door.opening < 1 / 3:
        world.step()
    leaf = door.leaf_position(world.bullet)
    assert np.linalg.norm(leaf - closed) > 0.4
    base, _ = world.bullet.getBasePositionAndOrientation(door.body)
    assert base == pytest.approx(tuple(closed), abs=1e-6)  # the body's base did not move
    moving = _look(world, perception, seen)
    assert "door1" in moving
    assert moving["door1"].pose.position == pytest.approx(tuple(leaf), abs=0.01)
    assert moving["door1"].pose.position == pytest.approx(world.object_pose("door1").position, abs=1e-6)

    while door.state != "open":
        world.step()
    opened = _look(world, perception, seen)
    if "door1" in opened:  # seen through its doorway edge, then where the leaf is: open
        assert opened["door1"].pose.position == pytest.approx(tuple(door.leaf_position(world.bullet)), abs=0.01)
    assert all(
        np.linalg.norm(np.array(d.pose.position) - closed) > 1.0 for d in seen if d.object == "door1"
    )  # never reported shut when it is open
