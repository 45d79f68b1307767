"""Finds a robot's arms, grippers, tray and mobile base in its URDF: from a groups file (a MoveIt SRDF's
``<group>`` chains and ``<end_effector>``s) when there is one, otherwise inferred from the tree.

Inference: an arm is a serial chain of at least six rotational joints with no movable side branch,
ending at a link where two or more movable branches (fingers) start, or at a leaf; its gripper is that
link with those branches. A tray is a link named like one (``tray``) hanging off a movable joint. A mobile
base shows as planar/floating or x/y prismatic joints at the root, wheel or caster joints, or a Gazebo
base-controller plugin."""

from __future__ import annotations

import re
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from xml.etree.ElementTree import Element

from defusedxml import DefusedXmlException
from defusedxml import ElementTree as SafeET

from .errors import RobotModelError
from .urdf_model import UrdfJoint, UrdfModel

MIN_ARM_JOINTS = 6


@dataclass(frozen=True)
class ArmChain:
    name: str | None  # from the groups file; None when inferred
    base_link: str
    tip_link: str
    joints: tuple[str, ...]  # movable joints from base to tip
    finger_links: tuple[str, ...]  # first link of each finger branch below the tip
    gripper_name: str | None = None

    @property
    def side(self) -> str | None:
        for word in ("left", "right"):
            if re.search(rf"(^|[_\-]){word}([_\-]|$)", self.tip_link) or word in self.tip_link.split("_"):
                return word
        return None


@dataclass(frozen=True)
class TrayPart:
    name: str | None
    link: str
    parent_link: str
    joint: str | None


@dataclass(frozen=True)
class RobotStructure:
    arms: tuple[ArmChain, ...]
    trays: tuple[TrayPart, ...]
    mobile_base: bool
    base_link: str


def _moving_links(model: UrdfModel) -> frozenset[str]:
    """The links below which something moves (a movable joint anywhere in their subtree). Computed
    leaves first over a breadth-first order, so a chain thousands of links long needs no recursion."""
    order, queue = [], deque([model.root])
    while queue:
        link = queue.popleft()
        order.append(link)
        queue.extend(j.child for j in model.children(link))
    moving: set[str] = set()
    for link in reversed(order):
        if any(j.movable or j.child in moving for j in model.children(link)):
            moving.add(link)
    return frozenset(moving)


def _branches(model: UrdfModel, link: str, moving: frozenset[str]) -> list[UrdfJoint]:
    """Child joints of ``link`` whose subtree moves (the joint itself or anything below it)."""
    return [j for j in model.children(link) if j.movable or j.child in moving]


def _first_moving_link(model: UrdfModel, joint: UrdfJoint, moving: frozenset[str]) -> str:
    """Down a finger branch to the child of its first movable joint."""
    while not joint.movable:
        nxt = _branches(model, joint.child, moving)
        if not nxt:
            return joint.child
        joint = nxt[0]
    return joint.child


def _starts_chain(model: UrdfModel, joint: UrdfJoint, moving: frozenset[str]) -> bool:
    """Whether a serial chain of rotational joints begins at ``joint``: going up through fixed joints,
    the tree branches (a torso carrying two arms and a head) before another rotational joint comes."""
    link = joint.parent
    while len(_branches(model, link, moving)) == 1:
        above = model.joint_into(link)
        if above is None or (above.movable and not above.rotational):
            return True  # the root, or a prismatic/planar joint (a lift, a mobile base)
        if above.movable:
            return False  # the middle of a chain
        link = above.parent
    return True


def infer_arms(model: UrdfModel) -> list[ArmChain]:
    moving = _moving_links(model)
    arms = []
    for start in model.joints:
        if not start.rotational or not _starts_chain(model, start, moving):
            continue
        joints, j = [start.name], start
        tip = start.child
        while True:
            nxt = _branches(model, tip, moving)
            if len(nxt) != 1:
                break
            j = nxt[0]
            if j.movable and not j.rotational:
                break
            if j.movable:
                joints.append(j.name)
            tip = j.child
        if len(joints) >= MIN_ARM_JOINTS:
            fingers = tuple(_first_moving_link(model, b, moving) for b in _branches(model, tip, moving))
            if len(fingers) < 2:
                fingers = ()
            arms.append(ArmChain(None, start.parent, tip, tuple(joints), fingers))
    return arms


def infer_trays(model: UrdfModel) -> list[TrayPart]:
    """Links named like a tray; a movable one (it can be raised and stowed) is preferred."""
    trays = []
    for link in model.links:
        joint = model.joint_into(link)
        if "tray" in link.lower() and joint is not None:
            trays.append(TrayPart(None, link, joint.parent, joint.name if joint.movable else None))
    movable = [t for t in trays if t.joint is not None]
    return movable or trays[:1]


def has_mobile_base(model: UrdfModel) -> bool:
    if any(j.type in ("planar", "floating") for j in model.joints):
        return True
    if any(re.search(r"wheel|caster", j.name) for j in model.joints):
        return True
    if any(re.search(r"base.*controller|planar_move|diff_drive|omni", p, re.I) for p in model.plugins):
        return True
    near_root = [
        j
        for j in model.joints
        if j.type == "prismatic" and j.parent in (model.root,) + tuple(c.child for c in model.children(model.root))
    ]
    return len(near_root) >= 2


def read_groups(path: str | Path, model: UrdfModel) -> tuple[list[ArmChain], list[TrayPart]]:
    """Arms and trays from a MoveIt SRDF: ``<group name><chain base_link tip_link/></group>`` per arm,
    ``<end_effector name parent_link group/>`` for grippers, a group with ``tray`` in its name for a tray."""
    p = Path(path)
    if not p.is_file():
        raise RobotModelError(f"{p}: groups file not found")
    try:
        root = SafeET.parse(str(p)).getroot()
    except SafeET.ParseError as exc:
        raise RobotModelError(f"{p}, line {exc.position[0]}: not well-formed XML ({exc})") from None
    except DefusedXmlException as exc:
        raise RobotModelError(f"{p}: refused to parse ({exc}); a groups file needs no DTD or entities") from None
    moving = _moving_links(model)
    end_effectors = {ee.get("parent_link"): ee.get("name") for ee in root.findall("end_effector")}
    arms, trays = [], []
    for group in root.findall("group"):
        name = group.get("name") or ""
        chain = group.find("chain")
        if "tray" in name.lower():
            tray = _tray_group(p, model, name, group)
            if tray is not None:
                trays.append(tray)
            continue
        if chain is None:
            continue
        base, tip = chain.get("base_link"), chain.get("tip_link")
        if base is None or tip is None:
            raise RobotModelError(f"{p}: group {name!r}: a <chain> needs base_link=... and tip_link=...")
        for link in (base, tip):
            if link not in model.links:
                raise RobotModelError(f"{p}: group {name!r} names link {link!r}, which {model.source} lacks")
        joints = tuple(j.name for j in model.path(base, tip) if j.movable)
        fingers = tuple(_first_moving_link(model, b, moving) for b in _branches(model, tip, moving))
        arms.append(ArmChain(name, base, tip, joints, fingers if len(fingers) >= 2 else (), end_effectors.get(tip)))
    if not arms:
        raise RobotModelError(f"{p}: no <group> with a <chain base_link=... tip_link=...> (an arm)")
    return arms, trays


def _tray_group(p: Path, model: UrdfModel, name: str, group: Element) -> TrayPart | None:
    """A tray group: ``<joint name=.../>`` (the joint that moves the tray) or ``<link name=.../>``;
    None for a group with neither."""
    joint_el, link_el = group.find("joint"), group.find("link")
    if joint_el is not None:
        j = model.joint(joint_el.get("name") or "")
        return TrayPart(name, j.child, j.parent, j.name)
    if link_el is None:
        return None
    link = link_el.get("name")
    if link is None or link not in model.links:
        raise RobotModelError(f"{p}: tray group {name!r} names link {link!r}, which {model.source} lacks")
    above = model.joint_into(link)
    return TrayPart(name, link, above.parent if above else model.root, above.name if above else None)


def robot_structure(model: UrdfModel, groups: str | Path | None = None) -> RobotStructure:
    if groups is not None:
        arms, trays = read_groups(groups, model)
        if not trays:
            trays = infer_trays(model)
    else:
        arms, trays = infer_arms(model), infer_trays(model)
    return RobotStructure(tuple(arms), tuple(trays), has_mobile_base(model), model.root)
