"""The door's button needs a press: the hand must push on it (contact force summed over the gripper's
links) at least ``PRESS_FORCE``; a touch below that is no press, the door stays shut and the step says
how hard the hand pushed."""

from __future__ import annotations

import simulator.world as world_module
from simulator.execution import run_plan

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
