"""The vocabulary real files use: KnowRob's two namespace generations (http://ias.cs.tum.edu/kb/... and
http://knowrob.org/kb/...), robot parts found the way KnowRob's srdl2.pl finds components (sub_component:
subComponent and the kinematic chain) with core:Arm/core:Gripper equivalent to srdl2-comp's ArmComponent /
GripperComponent (fixtures/ontology/core.owl), and a clear message when an SRDL uses neither."""

from __future__ import annotations

from pathlib import Path

import pytest
from deliberation_data import DATA, FIXTURES, knowledge_paths
from rdflib import URIRef

from planner.deliberation.capabilities import RobotCapabilities, match, robots_in
from planner.deliberation.knowledge import Knowledge
from planner.deliberation.sources import GraphCache, Source, sources_from_paths
from planner.deliberation.world_state import build_initial_state, robot_model
from planner.owl.names import local_name
from tests.paper import AMIGO, TASK
from tests.paper import WORLD as WORLD_MAP

_GRAPHS = GraphCache()
CORPUS = FIXTURES / "corpus" / "owl"
SRDL2 = [CORPUS / f"knowrob_knowrob__mod_srdl_owl_{n}.owl" for n in ("srdl2-cap", "srdl2-comp", "srdl2-action")]
KNOWROB_ORG_AMIGO = DATA / "knowrob" / "amigo.owl"


def _kb(*paths: Path, extra: tuple[Source, ...] = ()) -> Knowledge:
    sources = [*sources_from_paths([*paths, *knowledge_paths()]), *extra]
    return Knowledge.merge([_GRAPHS.graph(s) for s in sources], [s.name for s in sources])


@pytest.fixture(scope="module")
def with_knowrob_org_amigo() -> Knowledge:
    return _kb(KNOWROB_ORG_AMIGO, *SRDL2)


def test_a_knowrob_org_srdl_is_read_with_the_ias_generation_ontologies(with_knowrob_org_amigo):
    kb = with_knowrob_org_amigo
    robot = URIRef("http://ias.cs.tum.edu/kb/amigo.owl#amigo_robot1")  # http://knowrob.org/kb/amigo.owl#...
    assert robot in robots_in(kb)
    rc = RobotCapabilities(kb, robot)
    assert {"move_base", "move_arm", "GraspingCapability", "PickingUpAnObjectCapability"} <= {
        local_name(c) for c in rc.asserted
    }
    assert {"LeftArmController", "amigo_object_recognition_model", "amigo_base_link"} <= {
        local_name(c) for c in rc.components
    }
    report = match(kb, URIRef(TASK), robot)
    # KnowRob's own answer: its arms are not linked to the robot (no subComponent, and their base link is
    # reached only from inside the compositions), its grippers are not described
    missing = tuple(sorted(local_name(m) for m in report.missing))
    assert missing == ("ArmComponent", "ManipulationEntity", "NavigationComponent", "gripper_action")
    assert report.note == ""


def test_knowrob_org_arms_are_found_without_project_vocabulary(with_knowrob_org_amigo):
    model = robot_model(with_knowrob_org_amigo, URIRef("http://ias.cs.tum.edu/kb/amigo.owl#amigo_robot1"))
    assert [local_name(a) for a in model.arms] == ["left_arm", "right_arm"]


def test_the_pr2s_arms_and_grippers_come_from_its_components_and_compositions():
    kb = _kb(*SRDL2, CORPUS / "knowrob_knowrob__mod_srdl_owl_PR2.owl")
    robot = URIRef("http://ias.cs.tum.edu/kb/PR2.owl#PR2Robot1")
    model = robot_model(kb, robot)
    assert [local_name(a) for a in model.arms] == ["pr2_left_arm", "pr2_right_arm"]
    assert [local_name(g) for g in model.grippers] == ["pr2_left_gripper", "pr2_right_gripper"]
    facts = build_initial_state(kb, robot, URIRef(WORLD_MAP)).facts
    # no core:gripperOfArm in PR2.owl: the gripper's base link lies on the arm's kinematic chain
    assert {f for f in facts if f[0] == "gripper-of-arm"} == {
        ("gripper-of-arm", "pr2_left_gripper", "pr2_left_arm"),
        ("gripper-of-arm", "pr2_right_gripper", "pr2_right_arm"),
    }
    assert ("arm", "pr2_left_arm") in facts and ("arm-of", "pr2_right_arm", "pr2robot1") in facts


def test_an_srdl_in_an_unknown_vocabulary_is_named_with_what_was_expected():
    text = (FIXTURES / "robots" / "amigo.owl").read_text()
    foreign = text.replace("http://ias.cs.tum.edu/kb/srdl2-cap.owl#", "http://example.org/robot-caps#").replace(
        "http://ias.cs.tum.edu/kb/srdl2-comp.owl#", "http://example.org/robot-parts#"
    )
    sources = [s for s in sources_from_paths(knowledge_paths()) if not s.name.endswith("/amigo.owl")]
    sources.append(Source("amigo-foreign.owl", foreign.encode(), "xml"))
    kb = Knowledge.merge([_GRAPHS.graph(s) for s in sources])
    report = match(kb, URIRef(TASK), URIRef(AMIGO))
    assert not report.executable
    assert "http://example.org/robot-parts#" in report.note and "http://example.org/robot-caps#" in report.note
    assert "http://ias.cs.tum.edu/kb/srdl2-cap.owl#" in report.note and "http://knowrob.org/kb/" in report.note
    assert report.explain().startswith(report.note)
    # a robot described in KnowRob's vocabulary gets no such note
    assert match(_kb(), URIRef(TASK), URIRef(AMIGO)).note == ""
