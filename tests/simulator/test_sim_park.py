"""Parking is checked like every arm motion (issue 13): the straight way to the parking configuration
goes through ``path_obstacle`` and what the arm touches on the way is watched; the Amigo's forearm
brushing the cabinet while it parks after the grasp is named in the step's report, the parks that touch
nothing say nothing."""

from __future__ import annotations

import re


def test_the_amigo_forearm_brushing_the_cabinet_while_parking_is_flagged(plan_runs):
    report = plan_runs.run("amigo", "amigo-paper-plan.json")
    assert report.success
    parks = [s for s in report.steps if s.step[0] == "!park-arm"]
    assert len(parks) == 3
    after_grasp = parks[0]
    assert after_grasp.step == ("!park-arm", "amigo-arm-right")
    m = re.fullmatch(
        r"amigo-arm-right brushed cabinet1 \((\w+), (\d+) N\) on its way to its parking configuration"
        r" \(the path check found the straight way blocked by cabinet1\)",
        after_grasp.reason,
    )
    assert m, after_grasp.reason
    assert m.group(1).startswith(("fore_arm", "upper_arm", "hand", "finger"))
    assert int(m.group(2)) >= 1
    assert [p.reason for p in parks[1:]] == ["", ""]  # nothing touched: nothing said


def test_a_park_through_free_space_is_not_flagged(plan_runs):
    report = plan_runs.run("cob3-4", "cob-paper-plan.shop")
    parks = [s for s in report.steps if s.step[0] == "!park-arm"]
    assert parks and all(p.outcome == "done" and p.reason == "" for p in parks)
