"""What the process modules need to know about each robot platform: which joints make each arm, where
its gripper's grasp point is, its parking configuration, the tray, the camera and the base's speed limits.

The symbols are the individuals of ``fixtures/robots/*.owl`` (lower-cased local names), so a plan made
from the SRDL runs on the model the SRDL was generated from."""

from __future__ import annotations

from dataclasses import dataclass, field

from .errors import RobotModelError
from .models import MODELS_DIR


@dataclass(frozen=True)
class ArmSpec:
    symbol: str
    joints: tuple[str, ...]
    tool_link: str
    finger_joints: tuple[str, ...]
    finger_open: float
    finger_closed: float
    park: tuple[float, ...]
    gripper_links: tuple[str, ...]
    lift_joint: str | None = None  # a torso the arm module may lower for low targets (Amigo)
    lift_range: tuple[float, float] = (0.0, 0.0)
    reach: float = 0.8  # shoulder to grasp point, at full stretch
    ready: tuple[float, ...] = ()  # a reaching posture: IK starts there and is pulled towards it
    # The grasp frame's axes (x: approach, y: the fingers' closing direction, z: up for a side grasp) in
    # the tool link's frame, rows of a rotation matrix; empty: the tool link's own axes are those.
    tool_axes: tuple[tuple[float, float, float], ...] = ()
    fingertip: float = 0.04  # m: how far the closed fingertips reach beyond the grasp point


@dataclass(frozen=True)
class TraySpec:
    symbol: str
    joint: str
    link: str
    configurations: dict[str, float]  # symbol -> joint value
    slot: tuple[float, float, float]  # where an object stands, in the tray link's frame (its top surface)


@dataclass(frozen=True)
class Platform:
    name: str
    robot_symbol: str
    robot_class: str
    urdf: str
    base_link: str
    arms: tuple[ArmSpec, ...]
    camera_link: str
    tray: TraySpec | None = None
    max_speed: float = 0.4  # m/s
    max_yaw_rate: float = 0.8  # rad/s
    acceleration: float = 0.5  # m/s^2: below mu*g for an unsecured drink on the tray
    head_posture: tuple[tuple[str, float], ...] = ()  # joint values set at start (a camera looking down)
    namespace: str = ""
    planar_base: bool = False  # the URDF has no base joints: the loader adds planar ones above its root
    aliases: dict[str, str] = field(default_factory=dict)  # other names plans may give its parts
    model: str = ""  # which model runs, for a person (the report's "model")
    min_effort: float = 50.0  # N or N m: no motor weaker (URDFs often give none, or a nominal one)
    efforts: dict[str, float] = field(default_factory=dict)  # joint -> motor effort, over the URDF's
    min_link_mass: float = 0.0  # kg, and min_link_inertia kg m^2 per axis, for every link (0: the URDF's)
    min_link_inertia: float = 0.0
    joint_tolerance: float = 0.02  # rad or m within which a joint motion counts as arrived
    finger_speed: float = 0.2  # m/s or rad/s a gripper opens and closes at
    inertia_from_file: bool = True  # False: PyBullet's inertia from the collision shapes (bad tensors)

    @property
    def model_description(self) -> str:
        return self.model or f"the project's {self.name} stand-in of boxes and cylinders ({self.urdf})"

    def arm(self, symbol: str) -> ArmSpec:
        for arm in self.arms:
            if arm.symbol == symbol:
                return arm
        raise KeyError(symbol)


def _amigo_arm(side: str) -> ArmSpec:
    s = f"_{side}"
    sign = 1.0 if side == "left" else -1.0
    joints = tuple(
        j + s
        for j in (
            "shoulder_yaw_joint",
            "shoulder_pitch_joint",
            "shoulder_roll_joint",
            "elbow_pitch_joint",
            "elbow_roll_joint",
            "wrist_pitch_joint",
            "wrist_yaw_joint",
        )
    )
    return ArmSpec(
        symbol=f"amigo-arm-{side}",
        joints=joints,
        tool_link="grippoint" + s,
        finger_joints=("finger1_joint" + s, "finger2_joint" + s),
        finger_open=0.05,
        finger_closed=0.0,
        park=(0.0, 1.3, 0.0, -2.2, 0.0, 0.9, 0.0),
        gripper_links=("hand" + s, "finger1" + s, "finger2" + s, "grippoint" + s),
        lift_joint="torso_joint",
        lift_range=(-0.35, 0.0),
        reach=0.83,
        # Elbow out to the side, forearm bending in: reaches over a cabinet top without touching its edge.
        ready=(sign * 0.5, 0.1, sign * 1.4, -1.2, 0.0, 0.0, 0.0),
    )


AMIGO = Platform(
    name="amigo",
    robot_symbol="amigo-robot1",
    robot_class="Amigo",
    urdf=str(MODELS_DIR / "amigo.urdf"),
    base_link="base",
    arms=(_amigo_arm("left"), _amigo_arm("right")),
    camera_link="top_kinect",
    head_posture=(("neck_tilt_joint", 0.35),),
    namespace="http://roboearth-deliberation.org/kb/amigo.owl#",
)

COB = Platform(
    name="cob3-4",
    robot_symbol="cob3-4-robot1",
    robot_class="Cob3-4",
    urdf=str(MODELS_DIR / "cob3-4.urdf"),
    base_link="base_link",
    arms=(
        ArmSpec(
            symbol="cobarm",
            joints=tuple(f"arm_{i}_joint" for i in range(1, 8)),
            tool_link="sdh_grasp_link",
            finger_joints=("sdh_finger_21_joint", "sdh_finger_11_joint"),
            finger_open=0.05,
            finger_closed=0.0,
            park=(-1.63, -1.66, -0.03, -1.84, 0.04, 1.73, 2.72),  # folded over the base, hand high
            gripper_links=("sdh_palm_link", "sdh_finger_21_link", "sdh_finger_11_link", "sdh_grasp_link"),
            reach=1.05,
            ready=(0.0, 0.8, 0.0, -1.2, 0.0, 0.6, 0.0),
        ),
    ),
    camera_link="head_cam_link",
    tray=TraySpec(
        symbol="cobtray",
        joint="tray_joint",
        link="tray_link",
        configurations={"tray-up": 0.0, "tray-down": 1.57},
        slot=(0.15, 0.0, 0.01),
    ),
    namespace="http://roboearth-deliberation.org/kb/cob3-4.owl#",
)

PLATFORMS = {p.name: p for p in (AMIGO, COB)}
_ALIASES = {
    "amigo": "amigo",
    "amigo-robot1": "amigo",
    "cob3-4": "cob3-4",
    "cob": "cob3-4",
    "cob3-4-robot1": "cob3-4",
    "care-o-bot": "cob3-4",
}


def platform_named(name: str) -> Platform:
    key = _ALIASES.get(name.lower())
    if key is None:
        raise RobotModelError(
            f"unknown robot {name!r}: use one of {', '.join(sorted(PLATFORMS))}, "
            "or an SRDL file generated from one of their URDFs (fixtures/robots/*.owl)"
        )
    return PLATFORMS[key]
