"""The generated corridors of the scale benchmark are real KnowRob-style maps the pipeline plans in:
a robot must pass every door on the way, pressing each button."""

from __future__ import annotations

import pytest
from generated_worlds import generated_world, write_semantic_map

from planner.deliberation import Deliberation, Source
from tests.paper import AMIGO, COB, TASK


@pytest.mark.parametrize("robot", [AMIGO, COB])
def test_a_three_room_corridor_needs_two_button_presses(paper_sources, robot):
    smap = generated_world(12)
    world = Source("generated-world-12.owl", write_semantic_map(smap).encode(), None)
    sources = [s for s in paper_sources if not s.name.endswith("paper-world.owl")] + [world]
    result = Deliberation().instantiate(
        TASK, robot, smap.namespace + smap.map_name, sources, params={"toLocation": smap.namespace + "bed1-top"}
    )
    assert result.executable
    steps = [s for s in result.chosen_plan.steps if not s[0].startswith("!!")]
    assert [s[2] for s in steps if s[0] == "!press-button"] == ["button1", "button2"]
    assert steps[-2][0] == "!release" and steps[-2][2:] == ("drink1", "bed1-top")
    assert len(result.plans) == (2 if robot == AMIGO else 1)
