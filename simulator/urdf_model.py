"""A URDF read as plain data (links, joints, the tree, Gazebo plugins), without PyBullet: the
URDF-to-SRDL converter works on the description, not on a simulation of it. Parsed with defusedxml,
since URDFs come from users."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from defusedxml import ElementTree as SafeET

from .errors import RobotModelError

MOVABLE = ("revolute", "continuous", "prismatic", "planar", "floating")


@dataclass(frozen=True)
class UrdfJoint:
    name: str
    type: str
    parent: str
    child: str
    lower: float | None = None
    upper: float | None = None

    @property
    def movable(self) -> bool:
        return self.type in MOVABLE

    @property
    def rotational(self) -> bool:
        return self.type in ("revolute", "continuous")


@dataclass(frozen=True)
class UrdfModel:
    name: str
    source: str
    links: tuple[str, ...]
    joints: tuple[UrdfJoint, ...]
    plugins: tuple[str, ...] = ()

    @property
    def root(self) -> str:
        children = {j.child for j in self.joints}
        roots = [link for link in self.links if link not in children]
        return roots[0]

    def children(self, link: str) -> list[UrdfJoint]:
        return [j for j in self.joints if j.parent == link]

    def joint_into(self, link: str) -> UrdfJoint | None:
        return next((j for j in self.joints if j.child == link), None)

    def joint(self, name: str) -> UrdfJoint:
        for j in self.joints:
            if j.name == name:
                return j
        raise RobotModelError(f"{self.source}: no joint named {name!r}")

    def path(self, base: str, tip: str) -> list[UrdfJoint]:
        """The joints from link ``base`` down to link ``tip``."""
        chain = []
        link = tip
        while link != base:
            j = self.joint_into(link)
            if j is None:
                raise RobotModelError(f"{self.source}: link {tip!r} is not below {base!r} in the kinematic tree")
            chain.append(j)
            link = j.parent
        return chain[::-1]


def read_urdf(path: str | Path) -> UrdfModel:
    p = Path(path)
    if not p.is_file():
        raise RobotModelError(f"{p}: URDF file not found")
    try:
        root = SafeET.parse(str(p)).getroot()
    except SafeET.ParseError as exc:
        raise RobotModelError(f"{p}, line {exc.position[0]}: not well-formed XML ({exc})") from None
    except Exception as exc:  # defusedxml's DTD/entity refusals
        raise RobotModelError(f"{p}: refused to parse ({exc})") from None
    if root.tag != "robot":
        raise RobotModelError(f"{p}: the root element is <{root.tag}>, a URDF has <robot>")
    links = tuple(link.get("name") for link in root.findall("link"))
    joints = []
    for j in root.findall("joint"):
        parent, child = j.find("parent"), j.find("child")
        if parent is None or child is None:
            raise RobotModelError(f"{p}: joint {j.get('name')!r} lacks <parent> or <child>")
        limit = j.find("limit")
        lower = float(limit.get("lower")) if limit is not None and limit.get("lower") is not None else None
        upper = float(limit.get("upper")) if limit is not None and limit.get("upper") is not None else None
        joints.append(
            UrdfJoint(j.get("name"), j.get("type", "fixed"), parent.get("link"), child.get("link"), lower, upper)
        )
    known = set(links)
    for j in joints:
        for link in (j.parent, j.child):
            if link not in known:
                raise RobotModelError(f"{p}: joint {j.name!r} names link {link!r}, which the URDF does not define")
    plugins = tuple(pl.get("filename", "") for pl in root.iter("plugin"))
    model = UrdfModel(root.get("name", p.stem), str(p), links, tuple(joints), plugins)
    if not links:
        raise RobotModelError(f"{p}: the URDF has no links")
    return model
