"""The real Care-O-bot (fixtures/corpus/robots/cob3-4/cob3-4.urdf, meshes and all) executes its paper
plan: its Schunk hand approaches along its grasp link's z axis (``tool_axes``), grasps the drink between
its three fingers, sets it on the raised tray (physically resting on ``tray_link``), presses the button
with its fingertips (7 cm beyond the grasp point), takes the drink off the tray with its arm going round
it, puts it on the bed and stows the tray, backing away from the bed it would hit.

(The Amigo's two-arm plan needs two arms and the Care-O-bot's plan a tray: each corpus robot runs its own
paper plan, the other's is beyond its kinematics.)"""

from __future__ import annotations

import pytest

from simulator.execution import run_plan
from simulator.plan_input import read_plan
from tests.simulator.conftest import DATA


@pytest.fixture(scope="module")
def cob_report(corpus, paper_world):
    return run_plan(
        paper_world, corpus / "robots" / "cob3-4" / "cob3-4.urdf", read_plan(DATA / "cob-paper-plan.shop"), record=False
    )


def test_the_real_care_o_bot_executes_its_paper_plan_to_success(cob_report):
    assert cob_report.success, [s.to_dict() for s in cob_report.steps if s.outcome != "done"]
    assert cob_report.model.startswith("cob3-4 from cob3-4.urdf")
    assert cob_report.checks["drink_at_drop_off"]["ok"]


def test_its_grasp_is_physical_and_its_release_names_the_bed(cob_report):
    steps = {s.step[0]: s for s in cob_report.steps}
    assert "contacts on both sides" in steps["!grasp"].reason and "sdh_thumb" in steps["!grasp"].reason
    assert steps["!release"].reason.startswith("coke1 came to rest on bed1")


def test_the_other_robots_plan_is_refused_for_the_parts_it_lacks(corpus, paper_world):
    from simulator.errors import UnknownSymbolError

    with pytest.raises(UnknownSymbolError):
        run_plan(
            paper_world,
            corpus / "robots" / "cob3-4" / "cob3-4.urdf",
            read_plan(DATA / "amigo-paper-plan.json"),
            record=False,
        )
    with pytest.raises(UnknownSymbolError):
        run_plan(
            paper_world,
            corpus / "robots" / "amigo" / "amigo.urdf",
            read_plan(DATA / "cob-paper-plan.shop"),
            record=False,
        )
