"""Real KnowRob semantic maps made plannable from their geometry (planner/deliberation/map_geometry.py):
regions in front of furniture and doors, adjacency from free space, supports, symbolic poses and the
start region, in the project's map vocabulary; a map that states them keeps its own; problems of the
geometry are named warnings; the paper's outcomes do not change."""

from __future__ import annotations

import json
import subprocess
import sys
import time

import pytest
from deliberation_data import DATA, FIXTURES, REPO, robot_files
from rdflib import Graph, Literal, Namespace, URIRef
from rdflib.namespace import OWL, RDF

from planner.deliberation import Deliberation, Source
from planner.deliberation.errors import DeliberationError, MapGeometryError, ParameterError
from planner.deliberation.knowledge import Knowledge
from planner.deliberation.map_geometry import derive_map_facts, knowledge_with
from planner.deliberation.namespaces import CORE, KNOWROB
from planner.deliberation.sources import GraphCache, sources_from_paths
from planner.owl.names import symbol
from tests.paper import AMIGO, COB, TASK, WORLD

CORPUS = FIXTURES / "corpus" / "owl"
IAS_FILE = CORPUS / "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl"
HOSPITAL_FILE = CORPUS / "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl"
IAS_HOSPITAL_FILE = CORPUS / "flavoi_roboearth__re_ontology_owl_ias_hospital_room.owl"
DRINK_FILE = DATA / "maps" / "ias-kitchen-drink.ttl"
IAS = Namespace("http://ias.cs.tum.edu/kb/ias_semantic_map.owl#")
KITCHEN = IAS["F360-Containers-revised-walls"]
HOSPITAL = Namespace("http://www.roboearth.org/kb/map_hospital_room.owl#")
HOSPITAL_MAP = HOSPITAL.MapHospitalRoom
IAS_HOSPITAL_MAP = URIRef("http://ias.cs.tum.edu/kb/ias_hospital_room.owl#SemanticEnvironmentMap7635")

_GRAPHS = GraphCache()
DOUBLE = URIRef("http://www.w3.org/2001/XMLSchema#double")


def _sources(*extra) -> list[Source]:
    """The project's ontology, recipes, annotations and robots (no map) and ``extra`` files or sources."""
    paths = [FIXTURES / "ontology", FIXTURES / "recipes", FIXTURES / "annotations", *robot_files()]
    out = list(sources_from_paths(paths))
    for e in extra:
        out += [e] if isinstance(e, Source) else list(sources_from_paths([e]))
    return out


def _kb(sources) -> Knowledge:
    return Knowledge.merge([_GRAPHS.graph(s) for s in sources], [s.name for s in sources])


@pytest.fixture(scope="module")
def deliberation():
    return Deliberation()


@pytest.fixture(scope="module")
def kitchen_sources():
    return _sources(IAS_FILE, DRINK_FILE)


@pytest.fixture(scope="module")
def kitchen(kitchen_sources):
    return derive_map_facts(_kb(kitchen_sources), KITCHEN)


def _bottle_recipe() -> Source:
    """The fixture recipe (pick up, carry, put down) for a knowrob:DrinkingBottle instead of a Drink: the
    hospital rooms' object is a bottle (a DrinkingVessel in KnowRob, not a Drink)."""
    g = Graph().parse(FIXTURES / "recipes" / "transport-drink.owl", format="xml")
    for s, p, o in list(g):
        if o == KNOWROB.Drink:
            g.remove((s, p, o))
            g.add((s, p, KNOWROB.DrinkingBottle))
    return Source("transport-bottle.ttl", g.serialize(format="turtle").encode(), "turtle")


def _hospital_sources(*extra):
    return [s for s in _sources(HOSPITAL_FILE, *extra) if not s.name.endswith("transport-drink.owl")] + [
        _bottle_recipe()
    ]


# -------------------------------------------------------------------------------------- the kitchen


def test_the_ias_kitchen_gets_regions_in_front_of_its_furniture_merged_per_stack(kitchen):
    reach = {r.name: {symbol(t) for t in r.in_reach_of} for r in kitchen.regions}
    assert reach["cupboard4-reachable-space"] == {"cupboard4", "cupboard5", "cupboard6"}  # one stack
    assert reach["drawer4-reachable-space"] == {"drawer4", "drawer5", "drawer6"}
    assert reach["cupboard9-reachable-space"] == {"cupboard9", "drawer7"}
    assert {"dishwasher0", "oven0", "closet0", "drawer1"} <= set().union(*reach.values())
    # the wall cupboards are reached from the floor in front of the counter below them
    assert "cupboard0" in reach["cupboard0-reachable-space"] and "cupboard7" in reach["cupboard0-reachable-space"]
    regions = {r.name: r for r in kitchen.regions}
    closet = regions["closet0-reachable-space"]  # the closet's doors face -y (its +x): the region is south of it
    assert closet.x == pytest.approx(5.714, abs=0.01) and closet.y < 4.405
    assert closet.yaw == pytest.approx(1.5708, abs=0.01)  # facing the closet


def test_the_kitchen_adjacency_is_a_spanning_tree_of_free_space(kitchen):
    names = {r.name for r in kitchen.regions}
    assert len(kitchen.adjacency) == len(names) - 1  # one way between two regions: the planner stays small
    parent = {n: n for n in names}

    def find(n):
        while parent[n] != n:
            n = parent[n]
        return n

    for a, b in kitchen.adjacency:
        parent[find(a)] = find(b)
    assert len({find(n) for n in names}) == 1
    assert not [w for w in kitchen.warnings if w.code == "unreachable"]


def test_the_kitchen_geometry_problems_are_named_warnings(kitchen):
    codes = [(w.code, w.subject.rsplit("#", 1)[1]) for w in kitchen.warnings]
    walls = sorted(s for c, s in codes if c == "zero-thickness-wall")
    assert walls == ["max_X_0", "max_Y_0", "min_X_0", "min_Y_0"]
    assert ("no-floor", "F360-Containers-revised-walls") in codes
    assert ("start-assumed", "F360-Containers-revised-walls") in codes
    text = kitchen.to_text()
    assert "[zero-thickness-wall] max_X_0: depthOfObject 0 m: treated as 0.1 m thick" in text


def test_the_kitchen_gets_supports_and_symbolic_poses(kitchen):
    assert ("drink1", "on-Physical", "dishwasher0") in kitchen.supports
    poses = {p: (rel, of) for p, rel, of, _ in kitchen.poses}
    assert poses["drink1-pose"] == ("inCenterOf", "drink1")
    assert poses["cupboard9-top"] == ("onTopOf", "cupboard9")
    assert "drawer7-top" not in poses  # cupboard9 stands on it
    assert "cupboard0-top" not in poses  # a wall cupboard's top is out of reach
    g = kitchen.graph
    assert (IAS["cupboard9-top"], RDF.type, CORE.SymbolicPose) in g
    assert (IAS["cupboard9-reachable-space"], CORE.inReachOf, IAS.cupboard9) in g
    assert (KITCHEN, CORE.robotStartRegion, IAS["start-region"]) in g
    # the derived Turtle reads back to the same triples
    assert len(Graph().parse(data=kitchen.to_turtle(), format="turtle")) == len(g)


def test_the_fixture_amigo_transports_a_drink_in_the_ias_kitchen_without_hand_written_facts(
    deliberation, kitchen_sources
):
    params = {"knowrob:objectActedOn": str(IAS.drink1), "knowrob:toLocation": str(IAS["cupboard9-top"])}
    result = deliberation.instantiate(TASK, AMIGO, str(KITCHEN), kitchen_sources, params=params)
    assert result.executable and len(result.plans) == 2  # one per arm, as in the paper world
    assert [p.actions for p in result.plans] == [15, 15]
    arms = set()
    for plan in result.plans:
        steps = [s for s in plan.steps if not str(s[0]).startswith("!!")]
        names = [s[0] for s in steps]
        assert names.index("!grasp") < names.index("!release")
        grasp = steps[names.index("!grasp")]
        arms.add(grasp[1])
        assert grasp[2] == "drink1"
        assert steps[names.index("!release")][2:] == ("drink1", "cupboard9-top")
        moves = [s[2:] for s in steps if s[0] == "!move-to"]
        assert moves[0][0] == "start-region"
        assert moves[-1][1] == "cupboard9-reachable-space"
        assert steps[names.index("!grasp") - 1] == ("!move-arm-to", grasp[1], "drink1-pose")
    assert arms == {"amigo-arm-left", "amigo-arm-right"}
    assert "(name cupboard9-top)" in result.cpl and "(origin 2.995925 0.652458 0.772235)" in result.cpl


def test_a_start_parameter_chooses_where_the_robot_starts(deliberation, kitchen_sources):
    params = {
        "knowrob:objectActedOn": str(IAS.drink1),
        "knowrob:toLocation": str(IAS["cupboard9-top"]),
        "core:robotStartRegion": "dishwasher0",  # a map object: the region in reach of it
    }
    result = deliberation.instantiate(TASK, AMIGO, str(KITCHEN), kitchen_sources, params=params)
    plan = result.plans[result.chosen]
    assert plan.steps[0][0] != "!move-to"  # the drink is in reach already: it is grasped first
    first_move = next(s for s in plan.steps if s[0] == "!move-to")
    assert first_move[2] == "cupboard1-reachable-space"
    with pytest.raises(ParameterError) as err:
        deliberation.instantiate(
            TASK, AMIGO, str(KITCHEN), kitchen_sources, params={**params, "core:robotStartRegion": "nowhere"}
        )
    assert "start region 'nowhere'" in str(err.value) and "cupboard9-reachable-space" in str(err.value)


# -------------------------------------------------------------------------------------- hospital rooms


def test_the_hospital_room_serves_a_pick_and_place_for_both_fixture_robots(deliberation):
    sources = _hospital_sources()
    params = {"knowrob:objectActedOn": str(HOSPITAL.bottle1), "knowrob:toLocation": str(HOSPITAL["bed1-top"])}
    amigo = deliberation.instantiate(TASK, AMIGO, str(HOSPITAL_MAP), sources, params=params)
    assert amigo.executable and len(amigo.plans) == 2
    chosen = amigo.plans[amigo.chosen]
    assert ("!release", chosen.steps[-2][1], "bottle1", "bed1-top") in chosen.steps
    cob = deliberation.instantiate(TASK, COB, str(HOSPITAL_MAP), sources, params=params)
    assert cob.executable and len(cob.plans) == 1  # no door to open: the one arm carries the bottle
    assert ("!release", "cobarm", "bottle1", "bed1-top") in cob.plans[0].steps


def test_a_hospital_room_without_floor_or_sizes_gets_named_warnings():
    room = derive_map_facts(_kb(_sources(HOSPITAL_FILE)), HOSPITAL_MAP)
    assert ("bottle1", "on-Physical", "cabinet1") in room.supports  # on top: its bottom at the cabinet's top
    assert [w.code for w in room.warnings if w.code == "no-floor"] == ["no-floor"]
    assert "objects' bounding box grown by 1 m" in room.to_text()
    other = derive_map_facts(_kb(_sources(IAS_HOSPITAL_FILE)), IAS_HOSPITAL_MAP)
    assert ("bottle1", "in-ContGeneric", "cabinet1") in other.supports  # inside the shelf
    assert ("bottle1", "on-Physical", "cabinet1") in other.supports  # resting on one of its boards
    assert any(w.code == "no-size" and w.subject.endswith("#bottle1") for w in other.warnings)
    assert not [w for w in other.warnings if w.code == "no-floor"]  # the room has a pose and a size


# -------------------------------------------------------------------------------------- what a map states


def test_the_paper_world_states_everything_and_gets_nothing_derived(paper_kb):
    derivation = derive_map_facts(paper_kb, URIRef(WORLD))
    assert derivation.empty and not derivation.regions
    assert knowledge_with(paper_kb, derivation.graph) is paper_kb  # the pipeline reads the map as before
    assert any("own topology" in k for k in derivation.kept)


def test_a_saved_overlay_takes_precedence_over_derivation(deliberation):
    derived = derive_map_facts(_kb(_hospital_sources()), HOSPITAL_MAP)
    overlay = Graph().parse(data=derived.to_turtle(), format="turtle")
    overlay.remove((HOSPITAL_MAP, CORE.robotStartRegion, None))  # a person corrects the start
    overlay.add((HOSPITAL_MAP, CORE.robotStartRegion, HOSPITAL["cabinet1-reachable-space"]))
    source = Source("overlay.ttl", overlay.serialize(format="turtle").encode(), "turtle")
    sources = _hospital_sources(source)
    again = derive_map_facts(_kb(sources), HOSPITAL_MAP)
    assert again.empty  # the overlay's topology is the map's now
    params = {"knowrob:objectActedOn": str(HOSPITAL.bottle1), "knowrob:toLocation": str(HOSPITAL["bed1-top"])}
    result = deliberation.instantiate(TASK, AMIGO, str(HOSPITAL_MAP), sources, params=params)
    first_move = next(s for s in result.plans[result.chosen].steps if s[0] == "!move-to")
    assert first_move[2] == "cabinet1-reachable-space"  # it starts where the overlay says, at the bottle


def test_a_map_without_any_geometry_is_one_clear_error(deliberation):
    g = Graph()
    env = URIRef("http://example.org/bare.owl#bare-map")
    g.add((env, RDF.type, KNOWROB.SemanticEnvironmentMap))
    for name, cls in (("table1", KNOWROB.Table), ("cup1", KNOWROB.Drink)):
        g.add((URIRef(f"http://example.org/bare.owl#{name}"), RDF.type, cls))
        g.add((URIRef(f"http://example.org/bare.owl#{name}"), KNOWROB.describedInMap, env))
    source = Source("bare.ttl", g.serialize(format="turtle").encode(), "turtle")
    with pytest.raises(MapGeometryError) as err:
        derive_map_facts(_kb(_sources(source)), env)
    msg = str(err.value)
    assert "cup1, table1" in msg and "has a pose" in msg and "core:Region" in msg
    with pytest.raises(DeliberationError) as err2:  # through the pipeline: the same error, the verdict kept
        deliberation.instantiate(TASK, AMIGO, str(env), _sources(source), params={})
    assert isinstance(err2.value, MapGeometryError) and err2.value.report is not None


# -------------------------------------------------------------------------------------- cost


class _MapBuilder:
    """A generated semantic map the way KnowRob writes one: objects with a SemanticMapPerception pose
    (a RotationMatrix3D) and sizes (depth along x, width along y, height)."""

    def __init__(self, name: str) -> None:
        self.ns = Namespace(f"http://example.org/{name}.owl#")
        self.env = self.ns[f"{name}-map"]
        self.g = Graph()
        self.g.add((self.env, RDF.type, KNOWROB.SemanticEnvironmentMap))

    def obj(self, name, cls, x, y, z, d, w, h):
        node = self.ns[name]
        g = self.g
        g.add((node, RDF.type, OWL.NamedIndividual))
        g.add((node, RDF.type, cls))
        g.add((node, KNOWROB.describedInMap, self.env))
        for prop, v in ((KNOWROB.depthOfObject, d), (KNOWROB.widthOfObject, w), (KNOWROB.heightOfObject, h)):
            g.add((node, prop, Literal(v, datatype=DOUBLE)))
        perception, matrix = self.ns[name + "-perception"], self.ns[name + "-matrix"]
        g.add((perception, RDF.type, KNOWROB.SemanticMapPerception))
        g.add((perception, KNOWROB.objectActedOn, node))
        g.add((perception, KNOWROB.eventOccursAt, matrix))
        for i in range(4):
            for j in range(4):
                v = {(0, 3): x, (1, 3): y, (2, 3): z}.get((i, j), 1.0 if i == j else 0.0)
                g.add((matrix, KNOWROB[f"m{i}{j}"], Literal(v, datatype=DOUBLE)))
        return node

    def source(self) -> Source:
        return Source(f"{self.env}.ttl", self.g.serialize(format="turtle").encode(), "turtle")


def _generated_map(n: int) -> tuple[Graph, URIRef]:
    """A room of ``n`` objects: tables in rows (each with a cup on it) and four zero-thickness walls."""
    m = _MapBuilder("generated")
    tables = n // 2 - 2
    cols = 16
    rows = -(-tables // cols)
    for t in range(tables):
        x, y = 1.5 + (t % cols) * 2.0, 1.5 + (t // cols) * 2.5
        m.obj(f"table{t}", KNOWROB.Table, x, y, 0.4, 0.8, 0.8, 0.8)
        m.obj(f"cup{t}", KNOWROB.Cup, x, y, 0.86, 0.08, 0.08, 0.12)
    width, depth = cols * 2.0 + 1.0, rows * 2.5 + 1.0
    for name, x, y, d, w in (  # depth is along x, width along y (KnowRob's maps)
        ("wall-s", width / 2, 0.0, width, 0.0),
        ("wall-n", width / 2, depth, width, 0.0),
        ("wall-w", 0.0, depth / 2, 0.0, depth),
        ("wall-e", width, depth / 2, 0.0, depth),
    ):
        m.obj(name, KNOWROB.WallOfAConstruction, x, y, 1.5, d, w, 3.0)
    return m.g, m.env


def _two_rooms() -> _MapBuilder:
    """Two 4 x 4 m rooms side by side, a wall between them at x = 4 with a door in its gap; a table
    with a drink in the west room, a bed in the east one."""
    m = _MapBuilder("two-rooms")
    m.obj("room-west", KNOWROB.RoomInAConstruction, 2.0, 2.0, 1.5, 4.0, 4.0, 3.0)
    m.obj("room-east", KNOWROB.RoomInAConstruction, 6.0, 2.0, 1.5, 4.0, 4.0, 3.0)
    m.obj("wall-south-part", KNOWROB.WallOfAConstruction, 4.0, 0.75, 1.5, 0.1, 1.5, 3.0)
    m.obj("wall-north-part", KNOWROB.WallOfAConstruction, 4.0, 3.25, 1.5, 0.1, 1.5, 3.0)
    m.obj("door1", KNOWROB.Door, 4.0, 2.0, 1.0, 0.05, 1.0, 2.0)
    m.obj("table1", KNOWROB.Table, 1.0, 1.0, 0.4, 0.8, 0.8, 0.8)
    m.obj("drink1", KNOWROB.Drink, 1.0, 1.0, 0.86, 0.066, 0.066, 0.12)
    m.obj("bed1", KNOWROB["Bed-PieceOfFurniture"], 6.5, 3.0, 0.3, 1.0, 2.0, 0.6)
    return m


def test_a_door_gets_a_region_on_either_side_and_a_passage_each_way():
    m = _two_rooms()
    derivation = derive_map_facts(_kb([m.source()]), m.env)
    sides = [r for r in derivation.regions if r.why == "door"]
    assert sorted(r.name for r in sides) == ["door1-side-a-space", "door1-side-b-space"]
    assert sorted(r.x < 4.0 for r in sides) == [False, True]  # one in each room
    assert sorted((a, b) for _, a, b in derivation.passages) == [
        ("door1-side-a-space", "door1-side-b-space"),
        ("door1-side-b-space", "door1-side-a-space"),
    ]
    assert (m.ns.door1, CORE.doorState, CORE["object-state-open"]) in derivation.graph
    assert [w.code for w in derivation.warnings if w.subject == str(m.ns.door1)] == ["door-state-assumed"]
    assert not [w for w in derivation.warnings if w.code in ("unreachable", "no-floor")]
    west, east = sorted(sides, key=lambda r: r.x)
    assert {(a, b) for a, b in derivation.adjacency if west.name in (a, b)} == {
        ("door1-side-b-space", "start-region"),
        ("door1-side-b-space", "table1-reachable-space"),
    }
    assert [(a, b) for a, b in derivation.adjacency if east.name in (a, b)] == [
        ("bed1-reachable-space", "door1-side-a-space")
    ]  # the east room is reached through the door only


def test_a_generated_500_object_map_is_derived_under_a_cpu_time_guard():
    g, env = _generated_map(500)
    kb = Knowledge.merge([g])
    assert len(set(kb.graph.subjects(KNOWROB.describedInMap, env))) == 500
    started = time.process_time()
    derivation = derive_map_facts(kb, env)
    spent = time.process_time() - started
    assert spent < 8.0, f"{spent:.2f} s CPU for 500 objects"
    assert len(derivation.regions) == 248 + 1  # one per table, and the start
    assert len(derivation.adjacency) == len(derivation.regions) - 1
    assert len([s for s in derivation.supports if s[1] == "on-Physical"]) == 248
    assert not [w for w in derivation.warnings if w.code == "unreachable"]


# -------------------------------------------------------------------------------------- command line


def _planner(*args):
    return subprocess.run(
        [sys.executable, "-m", "planner", *args], capture_output=True, text=True, cwd=REPO, timeout=120
    )


def test_explain_map_prints_the_derived_facts_as_text_turtle_and_json():
    base = ("instantiate", "--explain-map", "--environment", str(KITCHEN), "--kb", str(FIXTURES / "ontology"))
    text = _planner(*base, str(IAS_FILE))
    assert text.returncode == 0, text.stderr
    assert "derived facts for F360-Containers-revised-walls" in text.stdout
    assert "cupboard4-reachable-space (1.06, 1.38, 180): cupboard4, cupboard5, cupboard6" in text.stdout
    assert "[zero-thickness-wall] min_Y_0" in text.stdout
    turtle = _planner(*base, str(IAS_FILE), "--turtle")
    assert turtle.returncode == 0
    g = Graph().parse(data=turtle.stdout, format="turtle")
    assert (IAS["cupboard4-reachable-space"], RDF.type, CORE.Region) in g
    as_json = json.loads(_planner(*base, str(IAS_FILE), "--json", "--start", "oven0").stdout)
    assert as_json["start"] == "cupboard3-reachable-space"  # the region in reach of the oven
    missing = _planner("instantiate", "--explain-map", "--kb", str(IAS_FILE))
    assert missing.returncode == 3 and "--explain-map needs --environment" in missing.stderr


def test_a_map_with_its_own_regions_but_no_start_takes_the_start_parameter(deliberation, paper_sources):
    world = Graph().parse(FIXTURES / "environment" / "paper-world.owl", format="xml")
    world.remove((URIRef(WORLD), CORE.robotStartRegion, None))
    no_start = Source("paper-world-no-start.ttl", world.serialize(format="turtle").encode(), "turtle")
    sources = [s for s in paper_sources if not s.name.endswith("paper-world.owl")] + [no_start]
    params = {"knowrob:objectActedOn": "world:coke1", "knowrob:toLocation": "world:bed1-top"}
    with pytest.raises(DeliberationError) as err:
        deliberation.instantiate(TASK, AMIGO, WORLD, sources, params=params)
    assert "does not say where the robot starts" in str(err.value) and "--start REGION" in str(err.value)
    result = deliberation.instantiate(
        TASK, AMIGO, WORLD, sources, params={**params, "core:robotStartRegion": "world:cabinet1-reachable-space"}
    )
    assert [p.actions for p in result.plans] == [13, 13]  # the paper's plans without the first move
    assert result.plans[0].steps[0][0] != "!move-to"
    with pytest.raises(ParameterError) as wrong:
        deliberation.instantiate(TASK, AMIGO, WORLD, sources, params={**params, "core:robotStartRegion": "coke1"})
    assert "not a region of paper-world-map" in str(wrong.value) and "start-region" in str(wrong.value)
