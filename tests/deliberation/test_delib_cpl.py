"""The CPL writer: Figure 8's shape, valid Common Lisp (checked by SBCL's reader and by running it
against stand-ins for CRAM's macros), designators in dependency order, unused ones omitted."""

from __future__ import annotations

from collections import namedtuple

import pytest
from cpl_checks import defined_before_use, sbcl_read_forms, sbcl_run_plan
from rdflib import URIRef

from planner.deliberation.cpl import designators_for, write_cpl
from planner.deliberation.world_state import build_initial_state
from tests.paper import COB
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
    assert "(coke1-pose\n        (location `((in-center-of ,coke1))))" in text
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
    assert "(:LOCATION ((IN-CENTER-OF (:OBJECT ((NAME COKE1) (TYPE DRINK))))))" in steps[2]


def test_the_checks_catch_a_designator_used_before_its_definition(cob_state):
    text = write_cpl(STEPS, cob_state.facts, cob_state.symbols)
    # move coke1's definition below coke1-pose's: exactly the mistake the topological sort prevents
    coke = "      (coke1\n        (object '((name coke1) (type drink))))\n"
    pose = "      (coke1-pose\n        (location `((in-center-of ,coke1))))\n"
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
