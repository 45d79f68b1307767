"""The door's button needs a press: the hand must push on it (contact force summed over the gripper's
links) at least ``PRESS_FORCE``; a touch below that is no press, the door stays shut and the step says
how hard the hand pushed. The door is a leaf on a prismatic joint driven by its force-limited motor, and
stays open for the map's ``core:staysOpenFor``."""

from __future__ import annotations

import numpy as np
import pytest

import simulator.world as world_module
from simulator.execution import run_plan
from simulator.semantic_map import read_semantic_map


def load_world(path):
    return world_module.World(read_semantic_map(path))


PRESS = [
    ("!move-to", "amigo-robot1", "start-region", "button1-reachable-space"),
    ("!press-button", "amigo-arm-left", "button1"),
]


def test_a_firm_press_opens_the_door_and_reports_its_force(paper_world):
    report = run_plan(paper_world, "amigo", PRESS, record=False, goal=("coke1", "bed1-top"))
    press = report.steps[-1]
    assert press.outcome == "done", press.reason
    force = float(press.reason.split(" with ")[1].split(" N")[0])
    assert force >= world_module.PRESS_FORCE
    assert [e["event"] for e in report.door_events][:1] == ["pressed"]


def test_a_weak_press_does_not_open_the_door(paper_world, monkeypatch):
    """The same press against a button that needs 10 kN: the hand touches it, the door stays closed."""
    monkeypatch.setattr(world_module, "PRESS_FORCE", 10_000.0)
    report = run_plan(paper_world, "amigo", PRESS, record=False, goal=("coke1", "bed1-top"))
    press = report.steps[-1]
    assert press.outcome == "failed"
    assert "touched button1 but pushed with" in press.reason and "below the" in press.reason
    assert not report.door_events


def _paper_world_with_window(paper_world, tmp_path, seconds: float):
    from rdflib import Graph, Literal, URIRef
    from rdflib.namespace import XSD

    from planner.deliberation.namespaces import CORE

    g = Graph().parse(paper_world)
    (door,) = [s for s in g.subjects(CORE.staysOpenFor, None)]
    g.set((URIRef(door), CORE.staysOpenFor, Literal(seconds, datatype=XSD.double)))
    path = tmp_path / "paper-world-variant.ttl"
    g.serialize(path, format="turtle")
    return path


def _events(report, name):
    return [(e["event"], e["time"]) for e in report.door_events if e["door"] == name]


@pytest.mark.parametrize("window", [8.0, 20.0])
def test_the_door_stays_open_for_the_window_the_map_gives(paper_world, tmp_path, window):
    """The map's core:staysOpenFor, changed to 8 s and 20 s: the door closes that long after the press
    (plus the leaf's travel back), not after a constant."""
    world = load_world(_paper_world_with_window(paper_world, tmp_path, window))
    try:
        door = world.doors["door1"]
        assert door.stays_open_for == window
        door.press(0.0)
        world.step(int((window + 5.0) / world.dt))
        events = [e for _, e in door.events]
        assert events == ["pressed", "open", "closed"]
        times = dict((e, t) for t, e in door.events)
        travel_time = door.travel / world_module.DOOR_SPEED
        assert times["open"] == pytest.approx(travel_time, abs=0.05)
        assert times["closed"] == pytest.approx(window + travel_time, abs=0.05)
    finally:
        world.close()


def test_the_door_is_a_leaf_on_a_prismatic_joint_driven_by_its_motor(paper_world):
    """The door is a jointed body: its leaf (link 0) slides on a prismatic joint, moved only by the
    velocity motor (force-limited); the base stays where the closed door is."""
    world = load_world(paper_world)
    try:
        b = world.bullet
        door = world.doors["door1"]
        assert b.getNumJoints(door.body) == 1
        assert b.getJointInfo(door.body, 0)[2] == b.JOINT_PRISMATIC
        base_before = b.getBasePositionAndOrientation(door.body)[0]
        leaf_closed = door.leaf_position(b)
        door.press(0.0)
        world.step(int(0.5 / world.dt))
        moving = door.leaf_position(b)
        assert door.state == "moving"
        moved = float(np.linalg.norm(moving - leaf_closed))
        assert moved == pytest.approx(0.5 * world_module.DOOR_SPEED, abs=0.02)
        assert b.getJointState(door.body, 0)[3] <= world_module.DOOR_FORCE + 1e-6  # the motor's force, bounded
        assert b.getBasePositionAndOrientation(door.body)[0] == pytest.approx(base_before)
        world.step(int(3.0 / world.dt))
        assert door.state == "open"
        assert float(np.linalg.norm(door.leaf_position(b) - door.opened)) < 0.01
    finally:
        world.close()


def test_the_motor_cannot_push_past_its_force_limit(paper_world, monkeypatch):
    """A motor limited to 1 N cannot get the 10 kg leaf up to speed against the joint's friction-free
    inertia in the same time: the door opens measurably later (the leaf is moved by force, not placed)."""
    monkeypatch.setattr(world_module, "DOOR_FORCE", 1.0)
    world = load_world(paper_world)
    try:
        door = world.doors["door1"]
        door.press(0.0)
        world.step(int(1.0 / world.dt))
        # 1 N on 10 kg: 0.1 m/s^2, so 5 cm in a second, not the 0.5 m a full-force motor drives.
        assert door.opening * door.travel == pytest.approx(0.05, abs=0.01)
    finally:
        world.close()
