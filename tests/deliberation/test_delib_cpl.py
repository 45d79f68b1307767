"""The CPL writer: Figure 8's shape, valid Common Lisp (checked by SBCL's reader and by running it
against stand-ins for CRAM's macros), designators in dependency order, unused ones omitted."""

from __future__ import annotations

from collections import namedtuple

import pytest
from cpl_checks import defined_before_use, designator_values, sbcl_read_forms, sbcl_run_plan
from generated_worlds import generated_world, write_semantic_map
from rdflib import URIRef

from planner.deliberation import Deliberation, Source
from planner.deliberation.cpl import designators_for, write_cpl
from planner.deliberation.errors import MapGeometryError, UnknownIdentifierError
from planner.deliberation.world_state import build_initial_state
from tests.paper import AMIGO, COB, PARAMS, TASK
from tests.paper import WORLD as WORLD_MAP

Step = namedtuple("Step", "name args")

# the start of the Care-O-bot plan of the paper's Figure 8, written by hand
STEPS = (
    Step("!move-to", ("cob3-4-robot1", "start-region", "cabinet1-reachable-space")),
    Step("!change-gripper-state", ("cobarm", "object-state-open")),
    Step("!move-arm-to", ("cobarm", "coke1-pose")),
    Step("!grasp", ("cobarm", "coke1")),
    Step("!!visit", ("start-region",)),
    Step("!move-tray", ("cobtray", "tray-up")),
    Step("!put-on-tray", ("cobarm", "coke1", "cobtray")),
    Step("!release", ("cobarm", "coke1", "bed1-top")),
)


@pytest.fixture(scope="module")
def cob_state(paper_kb):
    return build_initial_state(paper_kb, URIRef(COB), URIRef(WORLD_MAP))


def test_designators_are_those_the_plan_uses_and_what_they_depend_on(cob_state):
    names = [
        d.name
        for d in designators_for([s for s in STEPS if not s.name.startswith("!!")], cob_state.facts, cob_state.symbols)
    ]
    assert {
        "cob3-4-robot1",
        "cobarm",
        "cobtray",
        "coke1",
        "coke1-pose",
        "bed1-top",
        "bed1",
        "cabinet1-reachable-space",
        "object-state-open",
        "tray-up",
    } <= set(names)
    # unused ones are omitted: the door, the button and the other regions play no part here
    assert not {"door1", "button1", "door1-east-space", "bed1-reachable-space", "tray-down"} & set(names)
    # a location comes after the objects it is described by
    assert names.index("coke1") < names.index("coke1-pose")
    assert names.index("bed1") < names.index("bed1-top")
    assert names.index("cabinet1") < names.index("cabinet1-reachable-space")


def test_cpl_has_figure_8_forms(cob_state):
    text = write_cpl(STEPS, cob_state.facts, cob_state.symbols)
    assert text.startswith("(def-cram-function generated-plan ()\n  (with-designators")
    assert (
        "(coke1-pose\n        (location `((in-center-of ,coke1) (name coke1-pose)"
        ' (pose ((frame "map") (origin 1.0 1.0 0.96) (orientation 0.0 0.0 0.0 1.0))))))' in text
    )
    assert "(coke1\n        (object '((name coke1) (type drink))))" in text
    assert "(achieve-operator `(!move-to ,cob3-4-robot1 ,start-region ,cabinet1-reachable-space))" in text
    assert "!!visit" not in text  # internal operators move nothing
    assert defined_before_use(text) == []


def test_sbcl_reads_the_plan_and_runs_it_with_every_designator_bound(cob_state):
    text = write_cpl(STEPS, cob_state.facts, cob_state.symbols)
    read = sbcl_read_forms(text)
    assert read.returncode == 0, read.stderr
    run = sbcl_run_plan(text)
    assert run.returncode == 0, run.stdout + run.stderr
    steps = [line for line in run.stdout.splitlines() if line.startswith("STEP ")]
    assert len(steps) == 7
    assert steps[0].startswith("STEP (!MOVE-TO (:OBJECT ((NAME COB3-4-ROBOT1)")
    assert "(:LOCATION ((IN-CENTER-OF (:OBJECT ((NAME COKE1) (TYPE DRINK)))) (NAME COKE1-POSE)" in steps[2]


def test_the_checks_catch_a_designator_used_before_its_definition(cob_state):
    text = write_cpl(STEPS, cob_state.facts, cob_state.symbols)
    # move coke1's definition below coke1-pose's: exactly the mistake the topological sort prevents
    coke = "      (coke1\n        (object '((name coke1) (type drink))))\n"
    form = text.split("      (coke1-pose\n", 1)[1].split("\n", 1)[0]
    pose = "      (coke1-pose\n" + form + "\n"
    assert coke in text and pose in text
    broken = text.replace(coke, "").replace(pose, pose + coke)
    assert defined_before_use(broken) != []
    run = sbcl_run_plan(broken)
    assert run.returncode != 0 and "COKE1" in (run.stdout + run.stderr).upper()
    assert "undefined variable" in (run.stdout + run.stderr).lower()
    # and a comma outside a backquote is refused by the reader itself
    assert sbcl_read_forms(text.replace("(location `(", "(location '(", 1)).returncode != 0


def test_a_step_argument_without_a_designator_stays_data_and_binds_nothing(cob_state):
    # an annotation's operator may pass a constant that names no individual of the map or robot
    # (here a tray configuration the fixtures do not define) or a number; splicing it with a comma
    # made SBCL fail on an undefined variable
    steps = (Step("!move-tray", ("cobtray", "tray-halfway")), Step("!grasp", ("cobarm", "coke1")))
    text = write_cpl(steps, cob_state.facts, cob_state.symbols)
    assert "(achieve-operator `(!move-tray ,cobtray tray-halfway))" in text
    assert defined_before_use(text) == []
    run = sbcl_run_plan(text)
    assert run.returncode == 0, run.stdout + run.stderr
    steps_run = [line for line in run.stdout.splitlines() if line.startswith("STEP ")]
    assert steps_run[0] == "STEP (!MOVE-TRAY (:OBJECT ((NAME COBTRAY) (TYPE TRAY))) TRAY-HALFWAY)"


def _location_values(values: dict[str, str]) -> dict[str, str]:
    return {name: v for name, v in values.items() if v.startswith("(:LOCATION")}


@pytest.mark.parametrize("robot", [AMIGO, COB])
def test_every_location_of_the_paper_plan_is_its_own_designator_with_the_maps_pose(paper_sources, robot):
    result = Deliberation().instantiate(TASK, robot, WORLD_MAP, paper_sources, params=PARAMS)
    run = sbcl_run_plan(result.cpl)
    assert run.returncode == 0, run.stdout + run.stderr
    locations = _location_values(designator_values(run))
    assert {"START-REGION", "CABINET1-REACHABLE-SPACE", "DOOR1-EAST-SPACE", "BED1-TOP", "COKE1-POSE"} <= set(locations)
    assert len(set(locations.values())) == len(locations)  # no two locations are the same designator
    for name, value in locations.items():
        assert f"(NAME {name})" in value
        assert '(POSE ((FRAME "paper-world-map") (ORIGIN ' in value  # every location of the fixture map has one
    # the poses are the map's (fixtures/README.md): base poses facing the furniture, yaw -pi/2 as a quaternion
    assert "(ORIGIN 3.0 3.0 0.0) (ORIENTATION 0.0 0.0 0.0 1.0)" in locations["START-REGION"]
    assert "(ORIGIN 1.0 1.75 0.0) (ORIENTATION 0.0 0.0 -0.707107 0.707107)" in locations["CABINET1-REACHABLE-SPACE"]
    assert "(ORIGIN 11.0 1.5 0.66)" in locations["BED1-TOP"]


def test_two_regions_of_one_room_get_distinct_designators(paper_sources):
    # in the generated corridor, room2-west and room2-hub are related to nothing but their room: without
    # name and pose both were (location `((in-area ,area2)))
    smap = generated_world(12)
    world = Source("generated-world-12.owl", write_semantic_map(smap).encode(), None)
    sources = [s for s in paper_sources if not s.name.endswith("paper-world.owl")] + [world]
    result = Deliberation().instantiate(
        TASK, COB, smap.namespace + smap.map_name, sources, params={"toLocation": smap.namespace + "bed1-top"}
    )
    run = sbcl_run_plan(result.cpl)
    assert run.returncode == 0, run.stdout + run.stderr
    locations = _location_values(designator_values(run))
    west, hub = locations["ROOM2-WEST"], locations["ROOM2-HUB"]
    assert west != hub
    assert "(ORIGIN 8.0 3.0 0.0)" in west and "(ORIGIN 10.0 3.0 0.0)" in hub
    assert len(set(locations.values())) == len(locations)
    # a symbolic pose the map gives no pose for is still told apart by its name
    assert locations["DRINK1-POSE"].endswith("(NAME DRINK1-POSE)))")


_EXTRA = """@prefix knowrob: <http://ias.cs.tum.edu/kb/knowrob.owl#> .
@prefix core: <http://roboearth-deliberation.org/kb/core.owl#> .
@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .
"""


def test_two_map_individuals_with_one_symbol_are_refused_naming_both(paper_sources):
    other = _EXTRA + (
        "<http://other-lab.org/map.owl#Start-Region> a core:Region ;\n"
        "    knowrob:describedInMap <http://roboearth-deliberation.org/kb/paper-world.owl#paper-world-map> .\n"
    )
    sources = [*paper_sources, Source("other.ttl", other.encode(), "turtle")]
    with pytest.raises(UnknownIdentifierError) as err:
        Deliberation().instantiate(TASK, COB, WORLD_MAP, sources, params=PARAMS)
    message = str(err.value)
    assert "http://other-lab.org/map.owl#Start-Region" in message
    assert "paper-world.owl#start-region" in message and "'start-region'" in message


def test_a_pose_matrix_entry_that_is_no_number_is_refused_naming_the_pose(paper_sources):
    bad = _EXTRA + (
        "<urn:x:later> a knowrob:SemanticMapPerception ;\n"
        "    knowrob:objectActedOn <http://roboearth-deliberation.org/kb/paper-world.owl#bed1-top> ;\n"
        "    knowrob:startTime <http://other-lab.org/t#timepoint_99> ;  # the latest: it wins\n"
        "    knowrob:eventOccursAt <urn:x:matrix> .\n"
        '<urn:x:matrix> knowrob:m03 "east of the bed" .\n'
    )
    sources = [*paper_sources, Source("bad-pose.ttl", bad.encode(), "turtle")]
    with pytest.raises(MapGeometryError) as err:
        Deliberation().instantiate(TASK, COB, WORLD_MAP, sources, params=PARAMS)
    assert "bed1-top" in str(err.value) and "m03" in str(err.value) and "east of the bed" in str(err.value)
