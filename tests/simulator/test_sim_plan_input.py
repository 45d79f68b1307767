"""Plans to execute come as the planner's JSON, a bare list of steps, or a SHOP plan file."""

from __future__ import annotations

import pytest

from simulator.errors import PlanFormatError
from simulator.plan_input import read_plan, steps_from_data, steps_from_text


def test_planner_json_uses_the_chosen_plan():
    data = {
        "plans": [
            {"steps": [["!park-arm", "cobarm"]], "cost": 1},
            {"steps": [["!MOVE-TRAY", "CobTray", "tray-up"]], "cost": 1},
        ],
        "chosen": 1,
    }
    assert steps_from_data(data) == [("!move-tray", "cobtray", "tray-up")]


def test_shop_plan_file_with_costs_and_comments(tmp_path, repo):
    steps = read_plan(repo / "tests" / "simulator" / "data" / "cob-paper-plan.shop")
    assert steps[0] == ("!move-to", "cob3-4-robot1", "start-region", "cabinet1-reachable-space")
    assert len(steps) == 17 and steps[-1] == ("!move-tray", "cobtray", "tray-down")


def test_iris_in_steps_become_the_planners_symbols():
    step = [
        "!grasp",
        "http://roboearth-deliberation.org/kb/cob3-4.owl#cobarm",
        "http://roboearth-deliberation.org/kb/paper-world.owl#coke1",
    ]
    assert steps_from_data([step]) == [("!grasp", "cobarm", "coke1")]
    # a slash namespace names the individual as the semantic map does (planner.owl.names.symbol)
    slash = ["!grasp", "http://example.org/robots/CobArm", "http://example.org/world/Coke1"]
    assert steps_from_data([slash]) == [("!grasp", "cobarm", "coke1")]


def test_bare_list_and_errors_name_the_step():
    assert steps_from_text('[["!grasp", "cobarm", "coke1"]]') == [("!grasp", "cobarm", "coke1")]
    with pytest.raises(PlanFormatError, match="step 2"):
        steps_from_data([["!grasp", "cobarm", "coke1"], [{"x": 1}]])
    with pytest.raises(PlanFormatError, match="unbalanced"):
        steps_from_text("((!grasp cobarm coke1) 1.0")
