"""The real corpus URDFs as robots of the executor (``--robot PATH.urdf``): their own arm chains, finger
joints, grasp links and tray, a planar base added above their root, the project SRDL's part names
accepted as aliases, and the report saying which model ran. Bad robot input is refused before anything
is simulated."""

from __future__ import annotations

import warnings
from pathlib import Path

import pytest

from simulator.cli import EXIT_BAD_INPUT, main
from simulator.errors import RobotModelError, UnknownSymbolError
from simulator.execution import run_plan
from simulator.real_robots import BASE_JOINTS, platform_from_urdf
from simulator.robot import MeshWarning

NO_ARM = """<robot name="cart">
  <link name="base"><collision><geometry><box size="0.5 0.5 0.2"/></geometry></collision></link>
  <link name="wheel"/>
  <joint name="wheel_joint" type="continuous"><parent link="base"/><child link="wheel"/></joint>
</robot>
"""


@pytest.fixture(scope="session")
def real(corpus):
    return {
        "amigo": corpus / "robots" / "amigo" / "amigo.urdf",
        "cob3-4": corpus / "robots" / "cob3-4" / "cob3-4.urdf",
    }


def test_the_real_amigo_is_its_own_two_arms_fingers_and_grasp_points(real):
    p = platform_from_urdf(real["amigo"])
    assert p.planar_base and p.robot_symbol == "amigo-robot1"
    assert {a.symbol for a in p.arms} == {"amigo-arm-left", "amigo-arm-right"}
    left = p.arm("amigo-arm-left")
    assert left.joints[0] == "shoulder_yaw_joint_left" and len(left.joints) == 7
    assert left.tool_link == "grippoint_left"
    assert left.finger_joints == ("finger1_joint_left", "finger2_joint_left")
    assert left.lift_joint == "torso_joint" and left.lift_range == (0.09, 0.4)
    assert "amigo.urdf" in p.model_description and p.tray is None


def test_the_real_care_o_bot_is_its_arm_hand_and_tray_with_the_project_names_as_aliases(real):
    p = platform_from_urdf(real["cob3-4"])
    (arm,) = p.arms
    assert arm.symbol == "cob3-4-arm" and arm.joints == tuple(f"arm_{i}_joint" for i in range(1, 8))
    assert arm.tool_link == "sdh_grasp_link" and "sdh_thumb_2_joint" in arm.finger_joints
    assert p.tray is not None and p.tray.joint == "tray_joint" and p.tray.symbol == "cob3-4-tray"
    assert p.aliases == {"cobarm": "cob3-4-arm", "cobtray": "cob3-4-tray"}


@pytest.mark.parametrize("robot", ["amigo", "cob3-4"])
def test_a_real_robot_drives_on_its_added_planar_base_and_the_report_names_its_model(real, paper_world, robot):
    report = run_plan(
        paper_world,
        real[robot],
        [("!move-to", f"{robot}-robot1", "start-region", "cabinet1-reachable-space")],
        record=False,
        goal=("coke1", "cabinet1-top"),
    )
    assert report.steps[0].outcome == "done", report.steps[0].reason
    assert report.to_dict()["model"] == f"{robot} from {real[robot].name} (its own links and meshes)"


def test_the_real_amigo_loads_with_its_meshes_on_planar_base_joints(real):
    """Its three kinect meshes are commented out in the URDF, so nothing is missing (a missing mesh warns
    and the robot loads without it: test_sim_urdf2srdl)."""
    from simulator.bullet import direct_client
    from simulator.robot import load_urdf

    bullet = direct_client()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", MeshWarning)
            body = load_urdf(bullet, real["amigo"], planar_base=True)
        meshes = [v for v in bullet.getVisualShapeData(body) if v[2] == bullet.GEOM_MESH]
        assert len(meshes) >= 10 and all(b"amigo_description/media/meshes" in v[4] for v in meshes)
        names = {bullet.getJointInfo(body, j)[1].decode() for j in range(bullet.getNumJoints(body))}
        assert set(BASE_JOINTS) <= names
    finally:
        bullet.disconnect()


def test_a_urdf_without_an_arm_is_refused_with_exit_3(tmp_path, paper_world, capsys):
    urdf = tmp_path / "cart.urdf"
    urdf.write_text(NO_ARM)
    with pytest.raises(RobotModelError, match="cart has no arm"):
        platform_from_urdf(urdf)
    plan = tmp_path / "plan.shop"
    plan.write_text("((!move-to cart-robot1 start-region cabinet1-reachable-space) 1.0)")
    code = main(["run", "--environment", str(paper_world), "--robot", str(urdf), "--plan", str(plan)])
    _, err = capsys.readouterr()
    assert code == EXIT_BAD_INPUT and "cart has no arm" in err


def test_a_plan_naming_a_part_the_real_robot_lacks_is_refused(real, paper_world):
    with pytest.raises(UnknownSymbolError, match="'amigo-arm-left' is not an arm of cob3-4"):
        run_plan(paper_world, real["cob3-4"], [("!park-arm", "amigo-arm-left")], record=False)


def test_the_real_amigo_executes_its_paper_plan_to_success(real, paper_world):
    """Meshes, its own 7-joint arm chains for IK, its revolute fingers, its torso, the planar base: the
    whole two-arm plan, the drink ending on the bed (the real Care-O-bot's: test_sim_real_cob)."""
    from simulator.plan_input import read_plan
    from tests.simulator.conftest import DATA

    report = run_plan(paper_world, real["amigo"], read_plan(DATA / "amigo-paper-plan.json"), record=False)
    assert report.success, [s.to_dict() for s in report.steps if s.outcome != "done"]
    assert report.model.startswith("amigo from amigo.urdf")
    assert report.checks["drink_at_drop_off"]["ok"] and "press-button" in " ".join(s.step[0] for s in report.steps)


def test_a_real_robot_s_replay_and_live_frames_have_a_base_node_the_camera_follows(real, paper_world):
    """A real URDF's root link may have no visual shape (the Care-O-bot's base_footprint): the frame its
    planar base joints move is recorded as ``<robot>/base`` all the same, so the replay's and the live
    viewer's follow camera have the robot to follow."""
    from simulator.replay import robot_node, write_replay_html

    frames: list[dict] = []
    report = run_plan(
        paper_world,
        real["cob3-4"],
        [("!move-to", "cob3-4-robot1", "start-region", "cabinet1-reachable-space")],
        goal=("coke1", "cabinet1-top"),
        frame_callback=frames.append,
    )
    assert report.steps[0].outcome == "done", report.steps[0].reason
    recording = report.recording
    assert robot_node(recording) == "cob3-4/base"
    first, last = recording.frames[0]["cob3-4/base"], recording.frames[-1]["cob3-4/base"]
    assert ((last[0] - first[0]) ** 2 + (last[1] - first[1]) ** 2) ** 0.5 > 0.5  # it moved with the robot
    body = recording.frames[-1]["cob3-4/base_link"]  # the link just above it, with the base's meshes
    assert ((body[0] - last[0]) ** 2 + (body[1] - last[1]) ** 2) ** 0.5 < 0.2
    page = write_replay_html(recording)
    assert '"view":"follow"' in page.replace(" ", "") and '"robot":["cob3-4","base"]' in page.replace(" ", "")
    assert frames and all("cob3-4/base" in f["poses"] for f in frames)


def test_an_srdl_naming_its_urdf_runs_on_it_where_it_lies(real, tmp_path, corpus, repo):
    """``urdf2srdl`` writes the URDF's file name into the SRDL (``core:urdfModel``); ``--robot SRDL``
    then runs the robot on that URDF when it lies beside the SRDL (or in a folder named after it, as the
    corpus keeps one beside its meshes), and on the stand-in model otherwise or with ``--box-model``."""
    import shutil

    from simulator.srdl_reader import find_urdf, platform_from_srdl, srdl_urdf_model

    out = tmp_path / "cob.owl"
    assert main(["urdf2srdl", str(real["cob3-4"]), "-o", str(out)]) == 0
    from rdflib import Graph

    assert srdl_urdf_model(Graph().parse(out)) == "cob3-4.urdf"
    with pytest.raises(RobotModelError, match="it names its URDF cob3-4.urdf, which was not found"):
        platform_from_srdl(out)  # the real robot's SRDL, its URDF not beside it: said, not mapped to a stand-in
    shutil.copytree(real["cob3-4"].parent, tmp_path / "cob3-4")  # the URDF and its meshes, beside the SRDL
    platform = platform_from_srdl(out)
    assert platform.planar_base and Path(platform.urdf) == tmp_path / "cob3-4" / "cob3-4.urdf"
    # the project's own SRDL (made from the stand-in's URDF) on the stand-in when asked
    assert not platform_from_srdl(repo / "fixtures" / "robots" / "amigo.owl", box_model=True).planar_base
    # the committed SRDL fixtures name their URDF; the corpus has the real ones
    assert platform_from_srdl(repo / "fixtures" / "robots" / "amigo.owl", urdf_folders=[corpus / "robots"]).planar_base
    # only names below the folders searched
    for name in ("../cob3-4/cob3-4.urdf", "/etc/passwd.urdf", "cob3-4.txt", ""):
        assert find_urdf(name, [corpus / "robots"]) is None, name
    assert find_urdf("cob3-4.urdf", [corpus / "robots"]) == corpus / "robots" / "cob3-4" / "cob3-4.urdf"
