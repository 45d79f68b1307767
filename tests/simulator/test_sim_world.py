"""The world builder: the paper's map becomes walls, furniture, a door that a touch of its button opens
for 45 s of simulated time, and a drink that physics moves; the real IAS kitchen map becomes a plausible
world of boxes."""

from __future__ import annotations

import numpy as np
import pytest

from simulator.errors import SemanticMapError
from simulator.platforms import AMIGO
from simulator.robot import Robot
from simulator.semantic_map import read_semantic_map
from simulator.world import World


@pytest.fixture
def paper_map(paper_world):
    return read_semantic_map(paper_world)


def test_paper_map_is_read_as_the_fixture_contract_says(paper_map):
    m = paper_map
    assert {"wall1", "wall2", "door1", "button1", "cabinet1", "coke1", "bed1"} <= set(m.objects)
    assert m.object("cabinet1").size == pytest.approx((0.6, 0.5, 0.9))
    assert m.object("coke1").on == "cabinet1" and m.object("coke1").manipulable
    assert m.regions["cabinet1-reachable-space"].pose.yaw == pytest.approx(-np.pi / 2, abs=1e-6)
    assert m.doors["door1"].button == "button1" and m.doors["door1"].stays_open_for == 45.0
    assert not m.doors["door1"].initially_open
    assert m.passage_between("button1-reachable-space", "door1-east-space").door == "door1"
    assert m.connected("start-region", "cabinet1-reachable-space")
    assert not m.connected("start-region", "bed1-reachable-space")
    assert m.start_region == "start-region"
    assert m.symbolic_poses["bed1-top"].relation == "on-top-of"


def test_world_has_static_furniture_a_door_and_a_dynamic_drink(paper_map):
    world = World(paper_map)
    try:
        b = world.bullet
        kinds = {world.info[body].name: world.info[body].kind for body in world.info}
        assert kinds["coke1"] == "dynamic" and kinds["door1"] == "door" and kinds["button1"] == "button"
        assert kinds["cabinet1"] == "static" and kinds["wall1"] == "static"
        lo, hi = b.getAABB(world.bodies["cabinet1"])
        assert np.allclose(lo, (0.7, 0.75, 0.0)) and np.allclose(hi, (1.3, 1.25, 0.9))
        world.step(120)
        # The drink settles on the cabinet top, upright, and stays there.
        z = world.object_pose("coke1").position[2]
        assert z == pytest.approx(0.9 + 0.06, abs=0.01)
        assert b.getBaseVelocity(world.bodies["coke1"])[0][2] == pytest.approx(0.0, abs=1e-2)
    finally:
        world.close()


def test_door_opens_when_touched_and_closes_45_simulated_seconds_later(paper_map):
    world = World(paper_map)
    try:
        robot = Robot(world.bullet, AMIGO)
        world.attach_robot(robot, paper_map.regions["start-region"].pose)
        door = world.doors["door1"]
        closed_y = world.object_pose("door1").position[1]
        # Bring the button to the left fingers for one step (the arm test is the executor's): the world
        # must see an end effector touching it and open the door.
        button = world.bodies["button1"]
        before = world.time
        pos, _ = world.bullet.getBasePositionAndOrientation(button)
        finger = robot.link_pose(robot.link_index["finger1_left"])[0]
        world.bullet.resetBasePositionAndOrientation(button, list(finger), [0, 0, 0, 1])
        world.step(1)
        assert door.pressed_at is not None and door.pressed_at - before < 0.05
        world.bullet.resetBasePositionAndOrientation(button, list(pos), [0, 0, 0, 1])
        world.step(int(4.0 / world.dt))
        assert door.state == "open"
        opened_y = world.object_pose("door1").position[1]
        assert abs(opened_y - closed_y) == pytest.approx(1.5, abs=0.01)  # slid into wall1
        world.step(int(40.0 / world.dt))
        assert door.state == "open"  # 44 s after the touch: still open
        world.step(int(5.0 / world.dt))
        assert door.state == "closed"
        assert [e for _, e in door.events] == ["pressed", "open", "closed"]
    finally:
        world.close()


def test_ias_kitchen_map_builds_a_plausible_world_of_boxes(corpus):
    m = read_semantic_map(corpus / "owl" / "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl")
    world = World(m)
    try:
        statics = [i for i in world.info.values() if i.kind == "static"]
        assert len(statics) >= 20
        assert any("Cupboard" in i.types for i in statics) and any("Oven" in i.types for i in statics)
        # Everything stands in a kitchen-sized region, nothing below the floor.
        for body, info in world.info.items():
            if info.kind == "static":
                lo, hi = world.bullet.getAABB(body)
                assert lo[2] > -0.05 and hi[2] < 3.5
                assert -1 < lo[0] < 12 and -1 < lo[1] < 12
        world.step(10)
    finally:
        world.close()


def test_missing_map_and_unparsable_map_are_reported(tmp_path):
    with pytest.raises(SemanticMapError, match="not found"):
        read_semantic_map(tmp_path / "nope.owl")
    bad = tmp_path / "bad.owl"
    bad.write_text("<rdf:RDF xmlns:rdf='http://www.w3.org/1999/02/22-rdf-syntax-ns#'><unclosed></rdf:RDF>")
    with pytest.raises(SemanticMapError, match=r"bad.owl:1:\d+: cannot read the semantic map .*: malformed XML"):
        read_semantic_map(bad)


def test_a_region_without_a_pose_is_an_error_that_names_it(tmp_path):
    ttl = tmp_path / "map.ttl"
    ttl.write_text("""@prefix core: <http://roboearth-deliberation.org/kb/core.owl#> .
@prefix w: <http://example.org/w#> .
w:hall a core:Region ; core:adjacentTo w:kitchen .
""")
    with pytest.raises(SemanticMapError, match="region hall .* has no pose"):
        read_semantic_map(ttl)


def test_passive_perception_sees_what_is_in_view_and_not_what_is_hidden(paper_map):
    from simulator.perception import PassivePerception

    world = World(paper_map)
    try:
        robot = Robot(world.bullet, AMIGO)
        world.attach_robot(robot, paper_map.regions["cabinet1-reachable-space"].pose)
        seen = []
        perception = PassivePerception(robot, seen.append)
        world.step(60)
        perception(world)
        assert "coke1" in {d.object for d in seen}
        coke = next(d for d in seen if d.object == "coke1")
        assert coke.type == "Drink" and coke.pose.position[2] == pytest.approx(0.96, abs=0.01)
        # Behind the cabinet, low down: inside the camera's cone, but the cabinet blocks the ray.
        world.bullet.resetBasePositionAndOrientation(world.bodies["coke1"], [1.0, 0.5, 0.5], [0, 0, 0, 1])
        seen.clear()
        perception.next_time = 0.0
        perception(world)
        assert "coke1" not in {d.object for d in seen} and "cabinet1" in {d.object for d in seen}
    finally:
        world.close()


def test_a_closing_door_waits_for_what_stands_in_the_doorway(paper_map):
    world = World(paper_map)
    try:
        door = world.doors["door1"]
        door.press(world.time)
        world.step(int(4.0 / world.dt))
        assert door.state == "open"
        b = world.bullet
        box = b.createMultiBody(
            5.0, b.createCollisionShape(b.GEOM_BOX, halfExtents=[0.2, 0.2, 0.2]), -1, [6.5, 4.0, 0.2]
        )
        world.register("crate", box, "dynamic")
        world.step(int(50.0 / world.dt))
        assert door.state == "moving" and 0.0 < door.opening < 1.0
        world.forget(box)
        b.removeBody(box)
        world.step(int(4.0 / world.dt))
        assert door.state == "closed"
    finally:
        world.close()


def test_ias_kitchen_builds_every_object_with_a_pose_and_a_size_on_a_floor(corpus):
    from simulator.world import MIN_THICKNESS, MIN_WALL_THICKNESS

    m = read_semantic_map(corpus / "owl" / "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl")
    placed = {o.name for o in m.objects.values() if o.pose is not None and o.size is not None}
    assert len(placed) == 74  # of the map's 89 objects; the others have no pose or no size
    world = World(m)
    try:
        b = world.bullet
        assert placed <= set(world.bodies), sorted(placed - set(world.bodies))
        # The four room walls are planes in the map (depth 0): built with a wall's thickness.
        walls = [n for n in placed if "WallOfAConstruction" in m.objects[n].types]
        assert len(walls) == 4 and all(min(m.objects[n].size) == 0 for n in walls)
        for name in walls:
            lo, hi = b.getAABB(world.bodies[name])
            assert min(h - lo_ for lo_, h in zip(lo, hi)) >= MIN_WALL_THICKNESS - 1e-6
            assert world.info[world.bodies[name]].kind == "static"  # it collides
        # KnowRob's axes (depth along x, width along y): the walls close the room, the furniture stands
        # inside it (with width along x the wall-hung cupboards would stick 10 cm through the wall).
        boxes = [b.getAABB(world.bodies[n]) for n in walls]
        x0, y0 = min(lo[0] for lo, _ in boxes), min(lo[1] for lo, _ in boxes)
        x1, y1 = max(hi[0] for _, hi in boxes), max(hi[1] for _, hi in boxes)
        assert x1 - x0 == pytest.approx(7.42, abs=0.05) and y1 - y0 == pytest.approx(4.99, abs=0.05)
        for name in placed - set(walls):
            lo, hi = b.getAABB(world.bodies[name])
            assert x0 - 0.01 <= lo[0] and hi[0] <= x1 + 0.01 and y0 - 0.01 <= lo[1] and hi[1] <= y1 + 0.01, name
        # Door fronts (zero depth) are there and solid, handles and knobs are there to see.
        fronts = [n for n in placed if m.objects[n].types == ("Door",)]
        assert len(fronts) == 22
        for name in fronts:
            lo, hi = b.getAABB(world.bodies[name])
            assert min(h - lo_ for lo_, h in zip(lo, hi)) >= MIN_THICKNESS - 1e-6
        assert {world.info[world.bodies[n]].kind for n in placed if m.objects[n].is_a("Handle", "ControlKnob")} == {
            "part"
        }
        # The floor slab lies under every body the map placed.
        floor = world.bodies["floor"]
        ((_, _, _, (fw, fd, _), _, local, _, _),) = b.getVisualShapeData(floor)
        (fx, fy, _), _ = b.getBasePositionAndOrientation(floor)
        assert local[2] < 0
        for name in placed:
            lo, hi = b.getAABB(world.bodies[name])
            assert fx - fw / 2 <= lo[0] and hi[0] <= fx + fw / 2 and fy - fd / 2 <= lo[1] and hi[1] <= fy + fd / 2
        world.step(10)
    finally:
        world.close()
