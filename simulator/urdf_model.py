"""A URDF read as plain data (links, joints, the tree, Gazebo plugins), without PyBullet: the
URDF-to-SRDL converter works on the description, not on a simulation of it. Parsed with defusedxml,
since URDFs come from users, and checked to be a tree (one root, each link below exactly one joint)."""

from __future__ import annotations

import math
from collections import Counter, deque
from dataclasses import dataclass, field
from pathlib import Path
from xml.etree.ElementTree import Element

from defusedxml import DefusedXmlException
from defusedxml import ElementTree as SafeET

from .errors import RobotModelError

MOVABLE = ("revolute", "continuous", "prismatic", "planar", "floating")
JOINT_TYPES = (*MOVABLE, "fixed")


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
    """A robot's kinematic tree. Built by :func:`read_urdf`, which checks that it is a tree."""

    name: str
    source: str
    links: tuple[str, ...]
    joints: tuple[UrdfJoint, ...]
    plugins: tuple[str, ...] = ()
    # Derived once from ``joints`` at construction, never changed: the tree's two directions.
    _children: dict[str, tuple[UrdfJoint, ...]] = field(init=False, repr=False, compare=False)
    _parent: dict[str, UrdfJoint] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        children: dict[str, list[UrdfJoint]] = {}
        for j in self.joints:
            children.setdefault(j.parent, []).append(j)
        object.__setattr__(self, "_children", {link: tuple(js) for link, js in children.items()})
        object.__setattr__(self, "_parent", {j.child: j for j in self.joints})

    @property
    def root(self) -> str:
        return next(link for link in self.links if link not in self._parent)

    def children(self, link: str) -> tuple[UrdfJoint, ...]:
        return self._children.get(link, ())

    def joint_into(self, link: str) -> UrdfJoint | None:
        return self._parent.get(link)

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


def _attribute(element: Element | None, name: str, where: str) -> str:
    value = element.get(name) if element is not None else None
    if not value:
        raise RobotModelError(f'{where} has no {name}="..."')
    return value


def _limit(joint: Element, bound: str, where: str) -> float | None:
    limit = joint.find("limit")
    text = limit.get(bound) if limit is not None else None
    if text is None:
        return None
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise RobotModelError(f"{where}: <limit {bound}={text!r}> is not a number")
    return value


def read_urdf(path: str | Path) -> UrdfModel:
    p = Path(path)
    if not p.is_file():
        raise RobotModelError(f"{p}: URDF file not found")
    try:
        root = SafeET.parse(str(p)).getroot()
    except SafeET.ParseError as exc:
        raise RobotModelError(f"{p}, line {exc.position[0]}: not well-formed XML ({exc})") from None
    except DefusedXmlException as exc:
        raise RobotModelError(f"{p}: refused to parse ({exc}); a URDF needs no DTD or entities") from None
    except OSError as exc:
        raise RobotModelError(f"{p}: cannot read the URDF: {exc.strerror or exc}") from None
    if root.tag != "robot":
        raise RobotModelError(f"{p}: the root element is <{root.tag}>, a URDF has <robot>")
    links = tuple(_attribute(link, "name", f"{p}: a <link>") for link in root.findall("link"))
    if not links:
        raise RobotModelError(f"{p}: the URDF has no links")
    twice = sorted(link for link, n in Counter(links).items() if n > 1)
    if twice:
        raise RobotModelError(f"{p}: link {twice[0]!r} is defined more than once")
    joints = []
    for j in root.findall("joint"):
        name = _attribute(j, "name", f"{p}: a <joint>")
        where = f"{p}: joint {name!r}"
        kind = j.get("type", "fixed")
        if kind not in JOINT_TYPES:
            raise RobotModelError(f"{where} has type {kind!r}; URDF joint types are {', '.join(JOINT_TYPES)}")
        parent = _attribute(j.find("parent"), "link", f"{where}: <parent>")
        child = _attribute(j.find("child"), "link", f"{where}: <child>")
        joints.append(UrdfJoint(name, kind, parent, child, _limit(j, "lower", where), _limit(j, "upper", where)))
    _check_tree(p, links, joints)
    plugins = tuple(pl.get("filename", "") for pl in root.iter("plugin"))
    return UrdfModel(root.get("name") or p.stem, str(p), links, tuple(joints), plugins)


def _check_tree(p: Path, links: tuple[str, ...], joints: list[UrdfJoint]) -> None:
    """One root, every other link the child of exactly one joint, all of them reachable from the root."""
    known = set(links)
    parent: dict[str, str] = {}
    for j in joints:
        for link in (j.parent, j.child):
            if link not in known:
                raise RobotModelError(f"{p}: joint {j.name!r} names link {link!r}, which the URDF does not define")
        if j.child in parent:
            raise RobotModelError(
                f"{p}: link {j.child!r} is the child of two joints ({parent[j.child]!r} and {j.name!r}); "
                "a URDF is a tree"
            )
        parent[j.child] = j.name
    roots = [link for link in links if link not in parent]
    if len(roots) != 1:
        raise RobotModelError(
            f"{p}: a URDF has exactly one root link (one that no joint has as its child); found "
            f"{len(roots)}{': ' + ', '.join(roots[:5]) if roots else ' (the joints form a loop)'}"
        )
    below: dict[str, list[str]] = {}
    for j in joints:
        below.setdefault(j.parent, []).append(j.child)
    seen, queue = {roots[0]}, deque([roots[0]])
    while queue:
        for child in below.get(queue.popleft(), []):
            seen.add(child)
            queue.append(child)
    unreachable = [link for link in links if link not in seen]
    if unreachable:
        raise RobotModelError(
            f"{p}: links {', '.join(unreachable[:5])} are not connected to the root {roots[0]!r} "
            "(their joints form a loop)"
        )
