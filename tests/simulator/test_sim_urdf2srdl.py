"""URDF to SRDL: the real Amigo and Care-O-bot URDFs of the corpus load in PyBullet and convert (two arms;
one arm and the tray), the result compares with KnowRob's own amigo.owl by structure, and the committed
SRDL fixtures are what the converter makes of the project's URDFs."""

from __future__ import annotations

import warnings

import pytest
import rdflib
from pybullet_utils import bullet_client
from rdflib import RDF, RDFS

from planner.owl.names import local_name
from simulator.errors import RobotModelError
from simulator.kinematic_chains import robot_structure
from simulator.native_output import native_stdout_to_stderr
from simulator.robot import MeshWarning, load_urdf
from simulator.srdl import COMP, CORE, Software, SrdlNames, capabilities, srdl_text, urdf_to_srdl
from simulator.urdf_model import read_urdf

CAP_HAS = rdflib.URIRef("http://ias.cs.tum.edu/kb/srdl2-cap.owl#hasCapability")


def convert(path, groups=None, name=None):
    model = read_urdf(path)
    structure = robot_structure(model, groups)
    names = SrdlNames.for_robot(name or model.name)
    graph = rdflib.Graph().parse(data=srdl_text(urdf_to_srdl(model, structure, names)), format="xml")
    return model, structure, graph


def class_capabilities(graph) -> set[str]:
    caps = set()
    for r in graph.subjects(rdflib.OWL.onProperty, CAP_HAS):
        for c in graph.objects(r, rdflib.OWL.someValuesFrom):
            caps.add(local_name(c))
    return caps


def urdf_names(graph, node) -> set[str]:
    return {str(o) for o in graph.objects(node, COMP.urdfName)}


def test_real_urdfs_load_in_pybullet(corpus):
    with native_stdout_to_stderr():
        client = bullet_client.BulletClient(connection_mode=bullet_client.pybullet.DIRECT)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", MeshWarning)
            amigo = load_urdf(client, corpus / "robots" / "amigo" / "amigo.urdf")
            cob = load_urdf(client, corpus / "robots" / "cob3-4" / "cob3-4.urdf")
        assert client.getNumJoints(amigo) == 76
        assert client.getNumJoints(cob) == 54
    finally:
        client.disconnect()


def test_a_missing_mesh_warns_and_the_robot_still_loads(tmp_path):
    urdf = tmp_path / "bot.urdf"
    urdf.write_text("""<robot name="bot">
  <link name="base"><visual><geometry><mesh filename="package://bot_description/meshes/gone.dae"/></geometry></visual>
    <inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="top">
    <inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="top"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>""")
    with native_stdout_to_stderr():
        client = bullet_client.BulletClient(connection_mode=bullet_client.pybullet.DIRECT)
    try:
        with pytest.warns(MeshWarning, match="gone.dae is missing"):
            body = load_urdf(client, urdf)
        assert client.getNumJoints(body) == 1
    finally:
        client.disconnect()


def test_real_amigo_converts_to_two_arms_with_grippers(corpus):
    model, structure, g = convert(corpus / "robots" / "amigo" / "amigo.urdf")
    assert len(structure.arms) == 2 and not structure.trays
    arms = set(g.subjects(RDF.type, CORE.Arm))
    assert {local_name(a) for a in arms} == {"amigo-arm-left", "amigo-arm-right"}
    for arm in arms:
        side = local_name(arm).rsplit("-", 1)[1]
        base = next(g.objects(arm, COMP.baseLinkOfComposition))
        ends = set(g.objects(arm, COMP.endLinkOfComposition))
        assert urdf_names(g, base) == {f"shoulder_mount_{side}"}
        assert {n for e in ends for n in urdf_names(g, e)} == {f"finger1_{side}", f"finger2_{side}"}
        gripper = next(g.subjects(CORE.gripperOfArm, arm))
        assert (gripper, RDF.type, CORE.Gripper) in g
    assert len(set(g.subjects(RDF.type, COMP.UrdfLink))) == len(model.links) == 77
    assert len(set(g.subjects(COMP.urdfName, None))) == 77 + 76


def test_real_amigo_matches_knowrobs_amigo_owl_by_structure(corpus):
    _, _, ours = convert(corpus / "robots" / "amigo" / "amigo.urdf")
    theirs = rdflib.Graph().parse(corpus / "owl" / "flavoi_roboearth__re_ontology_owl_amigo.owl", format="xml")
    assert (
        class_capabilities(ours)
        == class_capabilities(theirs)
        == {"GraspingCapability", "gripper_action", "move_arm", "move_base"}
    )

    # KnowRob's arms end at the same finger links (by urdfName) as ours.
    def arm_end_names(g):
        result = set()
        for arm in g.subjects(COMP.endLinkOfComposition, None):
            if "Gripper" in local_name(arm):
                continue
            names = frozenset(
                n
                for e in g.objects(arm, COMP.endLinkOfComposition)
                for n in (urdf_names(g, e) or {local_name(e).replace("amigo_", "")})
            )
            result.add(names)
        return result

    assert arm_end_names(ours) >= {
        frozenset({"finger1_left", "finger2_left"}),
        frozenset({"finger1_right", "finger2_right"}),
    }
    assert arm_end_names(theirs) >= {
        frozenset({"finger1_left", "finger2_left"}),
        frozenset({"finger1_right", "finger2_right"}),
    }

    # KnowRob's file is of an older Amigo (omni-wheel spheres, a spindle); the arms' joints are the same
    # joints, named by urdfName and linked to their links with succeedingLink in both.
    def joint_names(g):
        return {str(n) for j in g.subjects(COMP.succeedingLink, None) for n in g.objects(j, COMP.urdfName)}

    arm_joints = {n for n in joint_names(theirs) if n.startswith(("shoulder_", "elbow_", "wrist_", "finger"))}
    assert len(arm_joints) == 18
    assert arm_joints <= joint_names(ours)


def test_real_care_o_bot_converts_to_one_arm_and_the_tray(corpus):
    _, structure, g = convert(corpus / "robots" / "cob3-4" / "cob3-4.urdf")
    assert len(structure.arms) == 1
    (arm,) = g.subjects(RDF.type, CORE.Arm)
    assert urdf_names(g, next(g.objects(arm, COMP.baseLinkOfComposition))) == {"arm_0_link"}
    (tray,) = g.subjects(RDF.type, CORE.Tray)
    assert urdf_names(g, next(g.objects(tray, COMP.endLinkOfComposition))) == {"tray_link"}
    assert capabilities(structure) == ["move_base", "move_arm", "gripper_action", "GraspingCapability"]
    # The SDH's three fingers are the arm's end links.
    ends = {n for e in g.objects(arm, COMP.endLinkOfComposition) for n in urdf_names(g, e)}
    assert ends == {"sdh_finger_11_link", "sdh_finger_21_link", "sdh_thumb_2_link"}


@pytest.mark.parametrize("robot", ["amigo", "cob3-4"])
def test_committed_srdl_fixtures_are_the_converters_output(robot, repo):
    models = repo / "simulator" / "models"
    model = read_urdf(models / f"{robot}.urdf")
    structure = robot_structure(model, models / f"{robot}.srdf")
    software = Software(object_recognition=True)  # both paper robots recognise objects
    text = srdl_text(urdf_to_srdl(model, structure, SrdlNames.for_robot(robot), software))
    committed = (repo / "fixtures" / "robots" / f"{robot}.owl").read_text()
    assert text == committed, (
        f"regenerate: python -m simulator urdf2srdl simulator/models/{robot}.urdf "
        f"--groups simulator/models/{robot}.srdf --object-recognition -o fixtures/robots/{robot}.owl"
    )


def test_software_components_a_urdf_cannot_show_follow_the_structure_and_the_flag(corpus):
    model = read_urdf(corpus / "robots" / "cob3-4" / "cob3-4.urdf")
    structure = robot_structure(model, None)
    plain = urdf_to_srdl(model, structure, SrdlNames.for_robot("cob3-4"))
    controllers = set(plain.subjects(RDF.type, COMP.ArmMotionController))
    assert len(controllers) == len(set(plain.subjects(RDF.type, COMP.ArmComponent))) >= 1
    assert set(plain.subjects(RDF.type, COMP.NavigationComponent)) and not set(
        plain.subjects(RDF.type, COMP.ObjectRecognitionComponent)
    )
    names = SrdlNames.for_robot("cob3-4")
    seeing = urdf_to_srdl(model, structure, names, Software(object_recognition=True))
    robot = rdflib.URIRef(names.namespace + names.robot_individual)
    recognition = set(seeing.subjects(RDF.type, COMP.ObjectRecognitionComponent))
    assert len(recognition) == 1
    assert set(seeing.subjects(COMP.subComponent, next(iter(recognition)))) == {robot}
    assert set(plain.objects(robot, COMP.subComponent)) < set(seeing.objects(robot, COMP.subComponent))


def test_fixture_names_follow_the_contract(repo):
    amigo = rdflib.Graph().parse(repo / "fixtures" / "robots" / "amigo.owl", format="xml")
    cob = rdflib.Graph().parse(repo / "fixtures" / "robots" / "cob3-4.owl", format="xml")
    a = rdflib.Namespace("http://roboearth-deliberation.org/kb/amigo.owl#")
    c = rdflib.Namespace("http://roboearth-deliberation.org/kb/cob3-4.owl#")
    assert (a["amigo-robot1"], RDF.type, a["Amigo"]) in amigo
    assert {a["amigo-arm-left"], a["amigo-arm-right"]} == set(amigo.subjects(RDF.type, CORE.Arm))
    assert (c["cob3-4-robot1"], RDF.type, c["Cob3-4"]) in cob
    assert set(cob.subjects(RDF.type, CORE.Arm)) == {c["cobarm"]}
    assert set(cob.subjects(RDF.type, CORE.Tray)) == {c["cobtray"]}
    assert (c["Cob3-4"], RDFS.subClassOf, rdflib.URIRef("http://ias.cs.tum.edu/kb/knowrob.owl#Robot")) in cob
    assert class_capabilities(cob) == {"GraspingCapability", "gripper_action", "move_arm", "move_base"}


def test_groups_file_naming_a_missing_link_is_an_error(tmp_path, repo):
    srdf = tmp_path / "bad.srdf"
    srdf.write_text(
        '<robot name="amigo"><group name="arm"><chain base_link="nope" tip_link="hand_left"/></group></robot>'
    )
    with pytest.raises(RobotModelError, match="names link 'nope'"):
        robot_structure(read_urdf(repo / "simulator" / "models" / "amigo.urdf"), srdf)


def test_malformed_urdf_is_an_error_with_the_line(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text('<robot name="x">\n<link name="a">\n</robot>')
    with pytest.raises(RobotModelError, match=r"bad.urdf, line 3"):
        read_urdf(bad)


@pytest.mark.parametrize(
    "urdf, arms, caps",
    [
        ("kuka_iiwa/model.urdf", [("lbr_iiwa_link_0", "lbr_iiwa_link_7", 7, ())], ["move_arm"]),
        (
            "franka_panda/panda.urdf",
            [("panda_link0", "panda_hand", 7, ("panda_leftfinger", "panda_rightfinger"))],
            ["move_arm", "gripper_action", "GraspingCapability"],
        ),
        ("husky/husky.urdf", [], ["move_base"]),
    ],
)
def test_arms_grippers_and_bases_are_inferred_from_any_tree(urdf, arms, caps):
    import pybullet_data

    structure = robot_structure(read_urdf(f"{pybullet_data.getDataPath()}/{urdf}"))
    assert [(a.base_link, a.tip_link, len(a.joints), a.finger_links) for a in structure.arms] == arms
    assert capabilities(structure) == caps
