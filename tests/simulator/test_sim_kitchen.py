"""The IAS kitchen of the corpus in the simulator (issue 13 item 6): the real KnowRob map builds whole
(every object with a pose and a size is a body), and a pick-and-place planned there by the deliberation
layer, on the regions, adjacency and symbolic poses it derives from the map's geometry
(planner/deliberation/map_geometry.py), runs to success with the Care-O-bot box model.

The kitchen has nothing to pick up: as the deliberation test of the same plan does
(tests/deliberation/test_delib_map_geometry.py), one drink is added the way perception adds an object to
a KnowRob map (tests/deliberation/data/maps/ias-kitchen-drink.ttl: on the dishwasher)."""

from __future__ import annotations

import numpy as np
import pytest
from rdflib import Graph, Namespace

from planner.deliberation import Deliberation, sources_from_paths
from planner.deliberation.knowledge import Knowledge
from planner.deliberation.map_geometry import derive_map_facts
from simulator.execution import run_plan
from simulator.semantic_map import semantic_map_from_graph, uses_knowrob_axes
from simulator.world import World, solid_size
from tests.deliberation.deliberation_data import DATA, FIXTURES, robot_files
from tests.paper import COB, TASK

IAS_FILE = FIXTURES / "corpus" / "owl" / "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl"
DRINK_FILE = DATA / "maps" / "ias-kitchen-drink.ttl"
IAS = Namespace("http://ias.cs.tum.edu/kb/ias_semantic_map.owl#")
KITCHEN = IAS["F360-Containers-revised-walls"]


@pytest.fixture(scope="module")
def deliberation():
    return Deliberation()


@pytest.fixture(scope="module")
def sources():
    paths = [FIXTURES / "ontology", FIXTURES / "recipes", FIXTURES / "annotations", *robot_files()]
    return [*sources_from_paths(paths), *sources_from_paths([IAS_FILE, DRINK_FILE])]


@pytest.fixture(scope="module")
def kitchen(deliberation, sources):
    """The simulator's map: the kitchen document, the perceived drink and the facts derived for them.
    Sizes follow KnowRob (depth along x) as the kitchen document does; the derived facts' ``core:``
    terms do not change that."""
    graphs = {s.name: deliberation.graphs.graph(s) for s in sources}
    kb = Knowledge.merge(list(graphs.values()), list(graphs))
    derived = derive_map_facts(kb, KITCHEN)
    (map_name,) = [n for n in graphs if n.endswith(IAS_FILE.name)]
    (drink_name,) = [n for n in graphs if n.endswith(DRINK_FILE.name)]
    graph = Graph()
    for part in (graphs[map_name], graphs[drink_name], derived.graph):
        graph += part
    axes = uses_knowrob_axes(graphs[map_name])
    assert axes  # the kitchen's own document has no core: term
    return semantic_map_from_graph(graph, "IAS kitchen + drink1 + derived facts", knowrob_axes=axes)


def test_the_kitchen_builds_every_object_with_a_pose_and_a_size(kitchen):
    placed = {n for n, o in kitchen.objects.items() if o.pose is not None and o.size is not None}
    assert len(placed) >= 70  # of the map's 90 individuals with a pose or a size
    world = World(kitchen)
    try:
        assert placed <= set(world.bodies), f"not built: {sorted(placed - set(world.bodies))}"
        b = world.bullet
        # Built where and as large as the map says: each box's extents, turned by its pose, match.
        for name in placed:
            obj = kitchen.objects[name]
            if world.info[world.bodies[name]].kind in ("floor", "part"):
                continue
            lo, hi = (np.array(v) for v in b.getAABB(world.bodies[name], 0 if name in world.doors else -1))
            rot = obj.pose.matrix()[:3, :3]
            expected = abs(rot) @ solid_size(obj)
            assert hi - lo == pytest.approx(expected, abs=0.02), name
        # The walls stand along the room's edges (KnowRob's depth along x): none crosses the room.
        walls = [n for n in placed if "WallOfAConstruction" in kitchen.objects[n].types]
        assert len(walls) == 4
        for name in walls:
            lo, hi = b.getAABB(world.bodies[name])
            assert min(hi[0] - lo[0], hi[1] - lo[1]) == pytest.approx(0.1, abs=0.01)  # thin walls thickened
            for region in kitchen.regions.values():
                x, y, _ = region.pose.position
                inside = lo[0] - 0.2 < x < hi[0] + 0.2 and lo[1] - 0.2 < y < hi[1] + 0.2
                assert not inside, f"wall {name} stands across {region.name}"
        assert world.info[world.bodies["drink1"]].kind == "dynamic"
    finally:
        world.close()


def test_a_pick_and_place_planned_on_the_derived_regions_runs_in_the_kitchen(deliberation, sources, kitchen):
    params = {"knowrob:objectActedOn": str(IAS.drink1), "knowrob:toLocation": str(IAS["cupboard9-top"])}
    result = deliberation.instantiate(TASK, COB, str(KITCHEN), sources, params=params)
    assert result.executable
    plan = result.plans[result.chosen]
    steps = [tuple(map(str, s)) for s in plan.steps]
    assert {r for s in steps if s[0] == "!move-to" for r in s[2:]} <= set(kitchen.regions)  # derived regions
    report = run_plan(kitchen, "cob3-4", steps, record=False)
    _assert_carried_to_cupboard9(report)
    assert not [s.reason for s in report.steps if s.step[0] == "!move-to" and s.reason]  # onto every pose


def test_a_region_pose_too_close_for_amigo_s_parked_arms_is_stood_back_from(deliberation, sources, kitchen):
    """The derived regions stand 0.45 m in front of the furniture; the Amigo box model's parked hands
    reach 0.6 m forward, so at cupboard3's pose they would be in its door. The base stands back from the
    pose (as a navigation stack takes the nearest free pose to a goal) and the step says so; the
    Care-O-bot, whose arm parks over its base, drives onto the pose."""
    from tests.paper import AMIGO

    params = {"knowrob:objectActedOn": str(IAS.drink1), "knowrob:toLocation": str(IAS["cupboard9-top"])}
    result = deliberation.instantiate(TASK, AMIGO, str(KITCHEN), sources, params=params)
    steps = [tuple(map(str, s)) for s in result.plans[result.chosen].steps]
    moves = [s for s in steps if s[0] == "!move-to"]
    upto = next(k for k, s in enumerate(moves) if s[3] == "cupboard3-reachable-space")
    report = run_plan(kitchen, "amigo", moves[: upto + 1], record=False, goal=("drink1", "dishwasher0"))
    assert all(s.outcome == "done" for s in report.steps), [(s.step, s.reason) for s in report.steps]
    note = report.steps[-1].reason
    assert note.startswith("amigo-robot1 stood 0.") and "back from cupboard3-reachable-space's pose" in note, note
    assert "there it would touch door9" in note
    back = float(note.split("stood ")[1].split(" m")[0])
    assert 0.05 <= back <= 0.3


def _assert_carried_to_cupboard9(report) -> None:
    """The run succeeded with a physical grasp (both sides) and the drink at rest on cupboard9."""
    failed = report.failed_step
    assert report.success, f"{' '.join(failed.step)}: {failed.reason}" if failed else report.checks
    grasp = next(s for s in report.steps if s.step[0] == "!grasp")
    assert "contacts on both sides" in grasp.reason
    release = next(s for s in report.steps if s.step[0] == "!release")
    assert "came to rest on cupboard9" in release.reason
    assert report.checks["drink_at_drop_off"]["ok"]


def _amigo_steps(deliberation, sources):
    from tests.paper import AMIGO

    params = {"knowrob:objectActedOn": str(IAS.drink1), "knowrob:toLocation": str(IAS["cupboard9-top"])}
    result = deliberation.instantiate(TASK, AMIGO, str(KITCHEN), sources, params=params)
    return [tuple(map(str, s)) for s in result.plans[result.chosen].steps]


REAL_AMIGO = FIXTURES / "corpus" / "robots" / "amigo" / "amigo.urdf"


def test_the_real_amigo_picks_the_drink_by_a_path_round_the_dishwasher_s_front(deliberation, sources, kitchen):
    """The real Amigo (its URDF, meshes and all) reaching from cupboard1's region for the drink in the
    middle of the dishwasher's top (0.28 m behind its front): the straight way and every clear posture
    sweep the hand into the dishwasher's front (door11), so the arm takes a path searched in joint space
    (OMPL's RRT-Connect); the drink is grasped and put on cupboard9."""
    steps = _amigo_steps(deliberation, sources)
    _assert_carried_to_cupboard9(run_plan(kitchen, REAL_AMIGO, steps, record=False))


def test_an_arm_stopped_by_furniture_names_what_stopped_it(deliberation, sources, kitchen, monkeypatch):
    """The same reach with the path search given no checks to make: the arm goes the straight way, the
    motors meet the dishwasher's front, and the step names it, with the link and the force."""
    import simulator.process_modules.arm_paths as arm_paths

    monkeypatch.setattr(arm_paths, "CHECKS", 0)
    steps = _amigo_steps(deliberation, sources)
    reach = next(k for k, s in enumerate(steps) if s[0] == "!move-arm-to")
    report = run_plan(kitchen, REAL_AMIGO, steps[: reach + 1], record=False, goal=("drink1", "dishwasher0"))
    failed = report.failed_step
    assert failed is not None and failed.step == steps[reach]
    assert failed.reason.startswith("amigo-arm-left was stopped on its way to drink1-pose"), failed.reason
    assert " by door11 (hand_left, " in failed.reason and failed.reason.endswith(" N)"), failed.reason
