"""Physical grasp and release: a grasp holds only when the gripper was open before and the fingers,
closing on their motors' bounded effort, touch the object on both sides with a bounded force (only then
does a constraint stabilise it); a release is done only when the object comes to rest supported, and the
step says by what."""

from __future__ import annotations

import pytest

from simulator.execution import run_plan
from simulator.process_modules.gripper import MAX_GRIP_FORCE

REACH = [
    ("!move-to", "amigo-robot1", "start-region", "cabinet1-reachable-space"),
    ("!move-arm-to", "amigo-arm-right", "coke1-pose"),
]


def run(steps, robot="amigo"):
    return run_plan("fixtures/environment/paper-world.owl", robot, steps, record=False, goal=("coke1", "cabinet1"))


@pytest.fixture(scope="module")
def repo_cwd(repo, monkeypatch_module):
    monkeypatch_module.chdir(repo)


@pytest.fixture(scope="module")
def monkeypatch_module():
    mp = pytest.MonkeyPatch()
    yield mp
    mp.undo()


def test_a_grasp_with_the_fingers_open_holds_with_contact_on_both_sides(repo_cwd):
    report = run([*REACH, ("!grasp", "amigo-arm-right", "coke1")])
    grasp = report.steps[-1]
    assert grasp.outcome == "done", grasp.reason
    assert "contacts on both sides" in grasp.reason
    force = float(grasp.reason.rsplit(", ", 1)[1].removesuffix(" N"))
    assert 0.5 <= force <= MAX_GRIP_FORCE


def test_a_grasp_with_the_gripper_closed_beforehand_fails(repo_cwd):
    report = run(
        [
            *REACH,
            ("!change-gripper-state", "amigo-arm-right", "object-state-closed"),
            ("!grasp", "amigo-arm-right", "coke1"),
        ]
    )
    grasp = report.steps[-1]
    assert grasp.step[0] == "!grasp" and grasp.outcome == "failed"
    assert "the gripper of amigo-arm-right is closed" in grasp.reason and "open before" in grasp.reason


def test_closing_on_nothing_is_no_grasp(repo_cwd):
    """The hand opened at the drink, then the drink is not between the fingers: refused up front."""
    report = run(
        [("!change-gripper-state", "amigo-arm-right", "object-state-open"), ("!grasp", "amigo-arm-right", "coke1")]
    )
    assert report.steps[-1].outcome == "failed" and "are not at coke1" in report.steps[-1].reason


def test_a_release_into_nothing_fails_saying_where_the_drink_came_to_rest(repo_cwd):
    """Holding the drink over the floor (the arm parked, the robot back at the start) and letting go
    where the plan claims the bed top is: the drink falls and the release fails, naming what it rests on."""
    report = run(
        [
            *REACH,
            ("!grasp", "amigo-arm-right", "coke1"),
            ("!park-arm", "amigo-arm-right"),
            ("!move-to", "amigo-robot1", "cabinet1-reachable-space", "start-region"),
            ("!release", "amigo-arm-right", "coke1", "bed1-top"),
        ]
    )
    release = report.steps[-1]
    assert release.step[0] == "!release" and release.outcome == "failed", release.reason
    assert (
        "did not stay on bed1" in release.reason
        or "rests on nothing" in release.reason
        or "did not come to rest" in release.reason
    )


def test_a_release_on_the_cabinet_reports_its_support(repo_cwd):
    report = run([*REACH, ("!grasp", "amigo-arm-right", "coke1"), ("!release", "amigo-arm-right", "coke1", "cabinet1")])
    release = report.steps[-1]
    assert release.outcome == "done", release.reason
    assert release.reason.startswith("coke1 came to rest on cabinet1")
