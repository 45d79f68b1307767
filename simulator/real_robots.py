"""Platforms for real robot descriptions: a URDF (with its meshes) becomes a :class:`Platform` whose arms
are the serial chains ``kinematic_chains`` finds in it, with their own joints for IK, their own finger
joints and grasp links, and the base moved through planar joints (``base_x_joint``, ``base_y_joint``,
``base_yaw_joint``) that :func:`planar_base_urdf` adds above the URDF's root when it has none.

The parts get the names ``python -m simulator urdf2srdl`` gives them (``cob3-4-arm``), so a plan made from
the robot's generated SRDL runs; for the corpus robots the names of the project's own SRDL
(``fixtures/robots/*.owl``: ``cobarm``, ``cobtray``) are accepted too, as aliases.

What the tree does not say (a posture to park in, where the fingers open, the camera, the tray's
positions) comes from :data:`KNOWN` for the corpus robots and from the joint limits otherwise."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

from .errors import RobotModelError
from .kinematic_chains import ArmChain, RobotStructure, robot_structure
from .platforms import PLATFORMS, ArmSpec, Platform, TraySpec
from .srdl import SrdlNames
from .urdf_model import UrdfModel, read_urdf

BASE_JOINTS = ("base_x_joint", "base_y_joint", "base_yaw_joint")
GRASP_LINK_WORDS = ("grippoint", "grasp", "tcp", "tool")
FINGER_EFFORT = 2.0  # N m: fingers close onto a can without flinging it


@dataclass(frozen=True)
class ArmFacts:
    """What a corpus robot's arm needs beyond its chain (keyed by the chain's side, or "" for one arm)."""

    park: tuple[float, ...]
    ready: tuple[float, ...] = ()
    finger_joints: tuple[str, ...] = ()  # when the first joint of each finger branch is not what closes it
    finger_open: float | None = None
    finger_closed: float | None = None
    reach: float = 0.8
    tool_axes: tuple[tuple[float, float, float], ...] = ()  # see ArmSpec.tool_axes
    fingertip: float = 0.04  # see ArmSpec.fingertip


# The Schunk hand's grasp link approaches along its z axis and its fingers close along its x axis (two
# fingers at +x, the thumb at -x, bending in the x-z plane): grasp x = link z, grasp y = link x, grasp
# z = link y.
SDH_AXES = ((0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (1.0, 0.0, 0.0))


@dataclass(frozen=True)
class RobotFacts:
    known_as: str  # the project's platform of the same robot (its SRDL's names become aliases)
    camera_link: str
    arms: dict[str, ArmFacts]
    lift_joint: str | None = None
    lift_range: tuple[float, float] = (0.0, 0.0)
    head_posture: tuple[tuple[str, float], ...] = ()
    tray_configurations: dict[str, float] = field(default_factory=dict)
    tray_slot: tuple[float, float, float] = (0.0, 0.0, 0.0)
    tray_frame: str | None = None  # a link level with the raised tray's top, for the slot (else the tray's)
    efforts: dict[str, float] = field(default_factory=dict)  # motors the URDF makes too weak


KNOWN: dict[str, RobotFacts] = {
    "amigo": RobotFacts(
        known_as="amigo",
        camera_link="top_kinect/openni_camera",
        lift_joint="torso_joint",
        lift_range=(0.09, 0.4),
        head_posture=(("neck_tilt_joint", 0.35),),
        efforts={"torso_joint": 3000.0},  # the URDF's 0.1 N cannot hold the upper body up
        arms={
            "left": ArmFacts(
                park=(0.0, -1.0, 0.0, 2.1, 0.0, 0.0, 0.0),
                ready=(-0.4, -0.3, 1.2, 1.2, 0.0, 0.0, 0.0),
                finger_open=1.0,
                finger_closed=0.2,
                reach=0.8,
            ),
            "right": ArmFacts(
                park=(0.0, -1.0, 0.0, 2.1, 0.0, 0.0, 0.0),
                ready=(-0.4, -0.3, -1.2, 1.2, 0.0, 0.0, 0.0),
                finger_open=1.0,
                finger_closed=0.2,
                reach=0.8,
            ),
        },
    ),
    "cob3-4": RobotFacts(
        known_as="cob3-4",
        camera_link="head_cam3d_link",
        head_posture=(),
        arms={
            "": ArmFacts(
                park=(-1.63, -1.66, -0.03, -1.84, 0.04, 1.73, 2.72),
                ready=(0.0, 0.8, 0.0, -1.2, 0.0, 0.6, 0.0),
                finger_joints=("sdh_finger_12_joint", "sdh_finger_22_joint", "sdh_thumb_2_joint"),
                finger_open=-0.6,
                finger_closed=0.0,
                reach=1.05,
                tool_axes=SDH_AXES,
                fingertip=0.07,  # sdh_tip_link lies 0.07 m beyond sdh_grasp_link
            )
        },
        tray_configurations={"tray-up": 0.0, "tray-down": -3.1},
        # tray_link turns about a 45-degree axis; tray_base_link is level when the tray is up, and the
        # top of its collision mesh lies 0.11 m above it, centred (0.26, -0.12) (found by casting rays)
        tray_frame="tray_base_link",
        tray_slot=(0.26, -0.12, 0.108),
    ),
}


def _arm_symbol(slug: str, arms: tuple[ArmChain, ...], k: int) -> str:
    """The arm's name as ``urdf2srdl`` writes it into the SRDL."""
    arm = arms[k]
    sides = [a.side for a in arms]
    if arm.name:
        return arm.name
    if len(arms) == 1:
        return f"{slug}-arm"
    if arm.side and sides.count(arm.side) == 1:
        return f"{slug}-arm-{arm.side}"
    return f"{slug}-arm-{k + 1}"


def _grasp_link(model: UrdfModel, tip: str) -> str:
    """A fixed child of the hand named like a grasp point (``grippoint_left``, ``sdh_grasp_link``), else
    the hand itself."""
    for joint in model.children(tip):
        if not joint.movable and any(w in joint.child.lower() for w in GRASP_LINK_WORDS):
            return joint.child
    return tip


def _finger_joints(model: UrdfModel, chain: ArmChain) -> tuple[str, ...]:
    """The first movable joint on each finger branch below the hand."""
    joints = []
    for link in chain.finger_links:
        joint = model.joint_into(link)
        queue = [joint] if joint is not None else []
        while queue:
            j = queue.pop(0)
            if j.movable:
                joints.append(j.name)
                break
            queue.extend(model.children(j.child))
    return tuple(joints)


def _hand_joints(model: UrdfModel, structure: RobotStructure) -> list[str]:
    """The movable joints below each arm's hand: fingers and their phalanges."""
    return [
        j.name
        for arm in structure.arms
        for link in _subtree(model, arm.tip_link)
        for j in model.children(link)
        if j.movable
    ]


def _subtree(model: UrdfModel, link: str) -> list[str]:
    out, queue = [], [link]
    while queue:
        here = queue.pop()
        out.append(here)
        queue.extend(j.child for j in model.children(here))
    return out


def platform_from_urdf(path: str | Path) -> Platform:
    """The platform of the robot the URDF at ``path`` describes (its arms, fingers, tray, camera)."""
    p = Path(path)
    model = read_urdf(p)
    structure = robot_structure(model)
    if not structure.arms:
        raise RobotModelError(
            f"{p}: {model.name} has no arm (no serial chain of six or more rotational joints ending at a "
            "gripper); the simulator's process modules need at least one arm to run a plan"
        )
    facts = KNOWN.get(model.name)
    names = SrdlNames.for_robot(model.name)
    slug = names.robot_individual.removesuffix("-robot1")
    known = PLATFORMS.get(facts.known_as) if facts else None
    arms, aliases = [], {}
    for k, chain in enumerate(structure.arms):
        symbol = _arm_symbol(slug, structure.arms, k)
        arm_facts = facts.arms.get(chain.side or "") if facts else None
        arms.append(_arm_spec(model, chain, symbol, arm_facts, facts))
        if known is not None:
            for known_arm in known.arms:
                if len(known.arms) == 1 or known_arm.symbol.endswith(chain.side or "\0"):
                    aliases[known_arm.symbol] = symbol
    tray = _tray(model, structure, slug, facts)
    if tray is not None and known is not None and known.tray is not None:
        aliases[known.tray.symbol] = tray.symbol
    camera = facts.camera_link if facts and facts.camera_link in model.links else _camera_link(model)
    return Platform(
        name=model.name,
        robot_symbol=names.robot_individual,
        robot_class=names.robot_class,
        urdf=str(p),
        base_link=structure.base_link,
        arms=tuple(arms),
        camera_link=camera,
        tray=tray,
        head_posture=facts.head_posture if facts else (),
        namespace=names.namespace,
        planar_base=not all(any(j.name == b for j in model.joints) for b in BASE_JOINTS),
        aliases=aliases,
        model=f"{model.name} from {p.name} (its own links and meshes)",
        min_effort=300.0,  # the corpus URDFs give nominal efforts (Amigo's shoulder: 0.2 N m)
        efforts={**{j: FINGER_EFFORT for j in _hand_joints(model, structure)}, **(facts.efforts if facts else {})},
        min_link_mass=0.1,  # 10 g links with 1e-6 kg m^2 (Amigo's fingers) shake apart at 1/120 s
        min_link_inertia=1e-3,
        finger_speed=3.0,  # rad/s: revolute fingers travel ~1 rad, where the stand-ins' slide 5 cm
        joint_tolerance=0.06,  # heavier arms on position motors sag a few hundredths of a radian
        inertia_from_file=False,  # Amigo's arm links have invalid inertia tensors
    )


def _arm_spec(
    model: UrdfModel, chain: ArmChain, symbol: str, arm: ArmFacts | None, facts: RobotFacts | None
) -> ArmSpec:
    fingers = arm.finger_joints if arm and arm.finger_joints else _finger_joints(model, chain)
    limits = [model.joint(j) for j in fingers]
    lo = max((j.lower for j in limits if j.lower is not None), default=0.0)
    hi = min((j.upper for j in limits if j.upper is not None), default=0.0)
    joints = [model.joint(j) for j in chain.joints]
    middle = tuple(
        0.0 if j.lower is None or j.upper is None or j.lower <= 0.0 <= j.upper else (j.lower + j.upper) / 2
        for j in joints
    )
    hand = chain.tip_link
    return ArmSpec(
        symbol=symbol,
        joints=chain.joints,
        tool_link=_grasp_link(model, hand),
        finger_joints=fingers,
        finger_open=arm.finger_open if arm and arm.finger_open is not None else hi,
        finger_closed=arm.finger_closed if arm and arm.finger_closed is not None else lo,
        park=arm.park if arm else middle,
        gripper_links=tuple(_subtree(model, hand)),
        lift_joint=facts.lift_joint if facts else None,
        lift_range=facts.lift_range if facts else (0.0, 0.0),
        reach=arm.reach if arm else 0.8,
        ready=arm.ready if arm else (),
        tool_axes=arm.tool_axes if arm else (),
        fingertip=arm.fingertip if arm else 0.04,
    )


def _tray(model: UrdfModel, structure: RobotStructure, slug: str, facts: RobotFacts | None) -> TraySpec | None:
    if not structure.trays or structure.trays[0].joint is None:
        return None
    part = structure.trays[0]
    joint = model.joint(part.joint or "")
    configurations = dict(facts.tray_configurations) if facts and facts.tray_configurations else {}
    if not configurations:
        configurations = {"tray-up": joint.upper or 0.0, "tray-down": joint.lower or 0.0}
    name = part.name or f"{slug}-tray"
    frame = facts.tray_frame if facts and facts.tray_frame in model.links else part.link
    return TraySpec(name, joint.name, frame or part.link, configurations, facts.tray_slot if facts else (0.0, 0.0, 0.0))


def _camera_link(model: UrdfModel) -> str:
    for link in model.links:
        if "camera" in link.lower() or "kinect" in link.lower() or "cam" in link.lower():
            return link
    return model.root


def planar_base_urdf(urdf: Path, text: str | None = None) -> str:
    """The URDF's text (or ``text``, a copy of it) with a planar base above its root: a world link, then
    ``base_x_joint`` and ``base_y_joint`` (prismatic) and ``base_yaw_joint`` (continuous) into the root,
    driven by their motors like the project's models' bases."""
    root = ET.fromstring(text) if text is not None else ET.parse(str(urdf)).getroot()
    links = {link.get("name") for link in root.findall("link")}
    children = {c.get("link") for c in root.findall("joint/child")}
    top = next((n for n in (link.get("name") for link in root.findall("link")) if n not in children), None)
    if top is None:
        raise RobotModelError(f"{urdf}: no root link")
    inertial = (
        '<inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="{m}"/>'
        '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>'
    )
    names = ["sim_odom", "sim_base_x_link", "sim_base_y_link"]
    for n in names:
        if n in links:
            raise RobotModelError(f"{urdf}: already has a link named {n}")
    parts = [f'<link name="{names[0]}">{inertial.format(m=0.001)}</link>']
    parts += [f'<link name="{n}">{inertial.format(m=1)}</link>' for n in names[1:]]
    chain = [
        (BASE_JOINTS[0], "prismatic", names[0], names[1], "1 0 0"),
        (BASE_JOINTS[1], "prismatic", names[1], names[2], "0 1 0"),
    ]
    chain.append((BASE_JOINTS[2], "continuous", names[2], top, "0 0 1"))
    for name, kind, parent, child, axis in chain:
        limit = 'lower="-1000" upper="1000" ' if kind == "prismatic" else ""
        parts.append(
            f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="{axis}"/><limit {limit}effort="5000" velocity="1.5"/></joint>'
        )
    for k, part in enumerate(parts):
        root.insert(k, ET.fromstring(part))
    return ET.tostring(root, encoding="unicode")
