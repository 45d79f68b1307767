"""A robot model loaded into a PyBullet world: joints and links by name, motor commands, forward and
inverse kinematics of its arms.

IK is our own damped-least-squares iteration on PyBullet's Jacobian, restricted to the arm's joints (a
torso, where the platform has one, is set beforehand so that the shoulder stands above the target), with
joint limits and a pull towards the arm's reaching posture in the null space. PyBullet's own
``calculateInverseKinematics`` on the whole body would also move the base and the other arm, and its
single-shot answer stalls at the iiwa's upright singularity."""

from __future__ import annotations

import math
import tempfile
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
from defusedxml import ElementTree as SafeET

from .bullet import BulletClient, BulletError
from .errors import RobotModelError
from .geometry import FloatArray, rotation_from_quaternion
from .native_output import native_stdout_to_stderr
from .platforms import ArmSpec, Platform


@dataclass(frozen=True)
class IkResult:
    joints: tuple[float, ...]
    lift: float | None
    position_error: float
    orientation_error: float
    collides_with: int | None = None  # a body the arm would be in contact with at the solution

    def ok(self, position_tolerance: float = 0.01, orientation_tolerance: float = 0.08) -> bool:
        return self.position_error <= position_tolerance and self.orientation_error <= orientation_tolerance


class MeshWarning(UserWarning):
    """A URDF references a mesh that is not on disk; the link loads without that shape."""


def _mesh_candidates(urdf: Path, name: str) -> list[Path]:
    rel = name[len("package://") :] if name.startswith("package://") else name
    candidates = [urdf.parent / rel]
    if name.startswith("package://"):
        candidates.append(urdf.parent / rel.split("/", 1)[-1])
    elif name.startswith("file://"):
        candidates = [Path(name[len("file://") :])]
    return candidates


def missing_meshes(urdf: Path) -> list[str]:
    """The mesh files a URDF's ``<mesh>`` elements name (``package://NAME/...`` resolved against the
    URDF's folder, as the corpus lays packages out) that do not exist. Commented-out meshes don't count."""
    try:
        root = SafeET.parse(str(urdf)).getroot()
    except Exception:  # noqa: BLE001 - unreadable or refused XML: the URDF reader or PyBullet's loader reports it
        return []
    names = sorted({m.get("filename", "") for m in root.iter("mesh")} - {""})
    return [n for n in names if not any(c.exists() for c in _mesh_candidates(urdf, n))]


def _without_missing_meshes(urdf: Path, missing: set[str]) -> str:
    """The URDF's text with each visual/collision whose mesh is missing removed (PyBullet refuses the
    whole robot otherwise) and relative mesh paths made absolute, so the copy loads from anywhere."""
    tree = SafeET.parse(str(urdf))
    for link in tree.getroot().iter("link"):
        for part in list(link):
            if part.tag not in ("visual", "collision"):
                continue
            mesh = part.find("./geometry/mesh")
            if mesh is None:
                continue
            name = mesh.get("filename", "")
            if name in missing:
                link.remove(part)
            elif not name.startswith(("file://", "/")):  # relative or package://: absolute in the copy
                found = next((c for c in _mesh_candidates(urdf, name) if c.exists()), None)
                if found is not None:
                    mesh.set("filename", str(found.resolve()))
    return ET.tostring(tree.getroot(), encoding="unicode")


def load_urdf(
    bullet: BulletClient,
    urdf: str | Path,
    *,
    base_position: tuple[float, float, float] = (0.0, 0.0, 0.0),
    fixed_base: bool = True,
    planar_base: bool = False,
    inertia_from_file: bool = True,
) -> int:
    """Load any URDF; warns (``MeshWarning``) for each missing mesh and loads the robot without it.
    ``planar_base`` puts the robot on planar base joints (``real_robots.planar_base_urdf``)."""
    path = Path(urdf)
    if not path.is_file():
        raise RobotModelError(f"{path}: URDF file not found")
    missing = missing_meshes(path)
    for name in missing:
        warnings.warn(f"{path}: mesh {name} is missing; the link loads without it", MeshWarning, stacklevel=2)
    bullet.setAdditionalSearchPath(str(path.parent))
    target, temporary = str(path), None
    if missing or planar_base:
        text = _without_missing_meshes(path, set(missing))
        if planar_base:
            from .real_robots import planar_base_urdf

            text = planar_base_urdf(path, text)
        with tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False) as copy:
            copy.write(text)
        target = temporary = copy.name
    try:
        with native_stdout_to_stderr():
            body: int = bullet.loadURDF(
                target,
                base_position,
                useFixedBase=fixed_base,
                flags=bullet.URDF_USE_INERTIA_FROM_FILE if inertia_from_file else 0,
            )
        return body
    except BulletError as exc:  # "Cannot load URDF file."
        raise RobotModelError(
            f"{path}: PyBullet cannot load this URDF ({exc}); check that it is valid XML with one root link"
        ) from exc
    finally:
        if temporary is not None:
            Path(temporary).unlink(missing_ok=True)


class Robot:
    def __init__(self, bullet: BulletClient, platform: Platform) -> None:
        self.bullet = bullet
        self.platform = platform
        self.body = load_urdf(
            bullet, platform.urdf, planar_base=platform.planar_base, inertia_from_file=platform.inertia_from_file
        )
        self.joint_index: dict[str, int] = {}
        self.link_index: dict[str, int] = {}
        self.movable: list[int] = []
        self.limits: dict[int, tuple[float, float]] = {}
        for i in range(bullet.getNumJoints(self.body)):
            info = bullet.getJointInfo(self.body, i)
            self.joint_index[info[1].decode()] = i
            self.link_index[info[12].decode()] = i
            if info[2] != bullet.JOINT_FIXED:
                self.movable.append(i)
                lo, hi = info[8], info[9]
                self.limits[i] = (lo, hi) if hi > lo else (-math.pi, math.pi)
        self.base_link = self.link_index[platform.base_link]
        if platform.min_link_mass > 0 or platform.min_link_inertia > 0:
            # Links of 10 g with inertias of 1e-6 kg m^2 (Amigo's fingers) under position motors make a
            # system too stiff for Bullet's solver at 1/120 s: the hand shakes beyond its joint limits.
            for link in range(bullet.getNumJoints(self.body)):
                mass, _, inertia = bullet.getDynamicsInfo(self.body, link)[:3]
                bullet.changeDynamics(
                    self.body,
                    link,
                    mass=max(mass, platform.min_link_mass),
                    localInertiaDiagonal=[max(i, platform.min_link_inertia) for i in inertia],
                )
        self.dof_column = {j: k for k, j in enumerate(self.movable)}
        # Each joint's motor effort, read once: ``set_joints`` runs at every physics step of a motion.
        self.efforts: dict[int, float] = {j: self._effort(j) for j in self.movable}
        for arm in platform.arms:
            self.set_joints(dict(zip(arm.joints, arm.park)), reset=True)
            self.set_joints({f: arm.finger_closed for f in arm.finger_joints}, reset=True)
        if platform.tray:
            self.set_joints({platform.tray.joint: platform.tray.configurations["tray-down"]}, reset=True)
        self.set_joints(dict(platform.head_posture), reset=True)
        # A joint whose zero lies outside its limits (Amigo's finger tips: -0.6 .. -0.2) starts at the
        # nearer limit: a motor holding it beyond the limit would fight the limit and shake the hand.
        for j in self.movable:
            lo, hi = self.limits[j]
            now = float(self.bullet.getJointState(self.body, j)[0])
            if not lo <= now <= hi:
                self.bullet.resetJointState(self.body, j, min(max(now, lo), hi))
        # Joints with no command hold still against gravity.
        for j in self.movable:
            self.bullet.setJointMotorControl2(
                self.body,
                j,
                bullet.POSITION_CONTROL,
                targetPosition=self.bullet.getJointState(self.body, j)[0],
                force=self.efforts[j],
            )

    # --- joints -------------------------------------------------------------------------------------

    def _effort(self, j: int) -> float:
        info = self.bullet.getJointInfo(self.body, j)
        given = self.platform.efforts.get(info[1].decode())
        return given if given is not None else max(float(info[10]), self.platform.min_effort)

    def _force(self, j: int) -> float:
        force = self.efforts.get(j)
        return force if force is not None else self._effort(j)

    def joint(self, name: str) -> int:
        try:
            return self.joint_index[name]
        except KeyError:
            raise RobotModelError(f"{self.platform.urdf}: no joint named {name!r}") from None

    def positions(self, names: Iterable[str]) -> tuple[float, ...]:
        joints = [self.joint(n) for n in names]
        if not joints:
            return ()
        return tuple(float(s[0]) for s in self.bullet.getJointStates(self.body, joints))

    def set_joints(self, targets: dict[str, float], *, reset: bool = False, max_velocity: float | None = None) -> None:
        if not reset and not max_velocity:
            # The common case, at every physics step of a motion: one call for all the joints, with the
            # same command ``setJointMotorControl2`` gives (its default gains, target velocity 0).
            joints = [self.joint(n) for n in targets]
            if joints:
                n = len(joints)
                self.bullet.setJointMotorControlArray(
                    self.body,
                    joints,
                    self.bullet.POSITION_CONTROL,
                    targetPositions=[float(v) for v in targets.values()],
                    targetVelocities=[0.0] * n,
                    forces=[self._force(j) for j in joints],
                    positionGains=[0.1] * n,
                    velocityGains=[1.0] * n,
                )
            return
        for name, value in targets.items():
            j = self.joint(name)
            if reset:
                self.bullet.resetJointState(self.body, j, value)
            kwargs = {"maxVelocity": max_velocity} if max_velocity else {}
            self.bullet.setJointMotorControl2(
                self.body, j, self.bullet.POSITION_CONTROL, targetPosition=value, force=self._force(j), **kwargs
            )

    def reset_joints(self, joints: Sequence[int], values: Iterable[float]) -> None:
        """Put the joints (indices) at ``values`` at once, at rest, not through physics (one PyBullet call,
        where ``resetJointState`` per joint costs a round trip each)."""
        if joints:
            zero = [[0.0]] * len(joints)  # at rest, as ``resetJointState`` leaves a joint
            self.bullet.resetJointStatesMultiDof(self.body, list(joints), [[float(v)] for v in values], zero)

    def all_positions(self) -> list[float]:
        return [float(s[0]) for s in self.bullet.getJointStates(self.body, self.movable)]

    # --- frames -------------------------------------------------------------------------------------

    def link_pose(self, link: str | int) -> tuple[FloatArray, FloatArray]:
        """Position and rotation matrix of a link's frame in the world."""
        index = self.link_index[link] if isinstance(link, str) else link
        state = self.bullet.getLinkState(self.body, index, computeForwardKinematics=True)
        return np.array(state[4]), rotation_from_quaternion(state[5])

    def tool_pose(self, arm: ArmSpec) -> tuple[FloatArray, FloatArray]:
        """Position and rotation of the arm's grasp frame (its tool link with ``arm.tool_axes`` applied)."""
        p, r = self.link_pose(arm.tool_link)
        if arm.tool_axes:
            r = r @ np.array(arm.tool_axes, dtype=float)
        return p, r

    def base_pose(self) -> tuple[float, float, float]:
        x, y, yaw = self.positions(("base_x_joint", "base_y_joint", "base_yaw_joint"))
        return x, y, yaw

    def link_name(self, index: int) -> str:
        return next((n for n, i in self.link_index.items() if i == index), str(index))

    def links_of(self, names: Iterable[str]) -> set[int]:
        return {self.link_index[n] for n in names if n in self.link_index}

    # --- inverse kinematics ---------------------------------------------------------------------------

    def solve_ik(
        self,
        arm: ArmSpec,
        position: npt.ArrayLike,
        rotation: npt.ArrayLike | None = None,
        *,
        iterations: int = 150,
        use_lift: bool = True,
        seed: Sequence[float] | None = None,
        collision_bodies: Iterable[int] | None = None,
    ) -> IkResult:
        """Damped least squares on position (and orientation if given), within joint limits."""
        chain = [self.joint(n) for n in arm.joints]
        target_p = np.asarray(position, dtype=float)
        target_r = None if rotation is None else np.asarray(rotation, dtype=float)
        lift = self.joint(arm.lift_joint) if (arm.lift_joint and use_lift) else None
        lift_value = None
        if lift is not None:
            # The torso is not an IK joint: it puts the shoulder ~0.3 m above the target, so the
            # elbow stays high over furniture tops; then the arm's seven joints do the rest.
            current = self.bullet.getJointState(self.body, lift)[0]
            shoulder_z = self.bullet.getLinkState(self.body, chain[0], computeForwardKinematics=True)[4][2]
            lo, hi = arm.lift_range
            lift_value = float(np.clip(current + (float(target_p[2]) + 0.3 - shoulder_z), lo, hi))
        dofs = chain
        cols = [self.dof_column[j] for j in dofs]
        saved = {
            j: float(self.bullet.getJointState(self.body, j)[0]) for j in dofs + ([lift] if lift is not None else [])
        }
        if lift is not None:
            self.bullet.resetJointState(self.body, lift, lift_value)
        tool = self.link_index[arm.tool_link]
        offset = np.array(arm.tool_axes, dtype=float) if arm.tool_axes else None
        lower = np.array([self.limits[j][0] for j in dofs])
        upper = np.array([self.limits[j][1] for j in dofs])
        posture = arm.ready or arm.park
        rest = np.array(list(posture))
        q = np.array([saved[j] for j in dofs])
        if seed is not None:
            q[: len(chain)] = seed
        best_q, best_err, best_score = q.copy(), (math.inf, math.inf), math.inf
        clash = None
        stalled = 0
        q_all = self.all_positions()  # only the chain's joints change below: kept up to date here
        try:
            for _ in range(iterations):
                self.reset_joints(dofs, q)
                for c, v in zip(cols, q):
                    q_all[c] = float(v)
                p, r = self.link_pose(tool)
                if offset is not None:
                    r = r @ offset
                e_p = target_p - p
                e_r = np.zeros(3) if target_r is None else _rotation_error(r, target_r)
                err = (float(np.linalg.norm(e_p)), float(np.linalg.norm(e_r)))
                score = err[0] + 0.2 * err[1]
                if score < best_score - 1e-5:
                    best_q, best_err, best_score, stalled = q.copy(), err, score, 0
                else:
                    stalled += 1
                if (err[0] < 0.002 and err[1] < 0.01) or stalled > 20:
                    break
                zero = [0.0] * len(q_all)
                lin, ang = self.bullet.calculateJacobian(self.body, tool, [0, 0, 0], q_all, zero, zero)
                jl = np.array(lin)[:, cols]
                if target_r is None:
                    jac, err_vec = jl, e_p
                else:
                    jac = np.vstack([jl, 0.3 * np.array(ang)[:, cols]])
                    err_vec = np.concatenate([e_p, 0.3 * e_r])
                step = np.clip(err_vec, -0.1, 0.1)
                # Active set: a joint at its limit that the step would push further takes no part.
                free = np.ones(len(dofs))
                for _attempt in range(3):
                    jf = jac * free
                    jjt = jf @ jf.T + 0.02**2 * np.eye(jac.shape[0])
                    pinv = jf.T @ np.linalg.inv(jjt)
                    dq = pinv @ step
                    null = (np.eye(len(dofs)) - pinv @ jf) * free
                    dq += null @ (0.05 * (rest - q) * free)
                    pushing = ((q >= upper - 1e-6) & (dq > 0)) | ((q <= lower + 1e-6) & (dq < 0))
                    if not np.any(pushing & (free > 0)):
                        break
                    free[pushing] = 0.0
                q = np.clip(q + np.clip(dq, -0.3, 0.3), lower, upper)
            if collision_bodies is not None:
                self.reset_joints(dofs, best_q)
                links = self.links_of(arm.gripper_links) | {self.joint(n) for n in arm.joints}
                clash = self.collisions(links, collision_bodies)
        finally:
            self.reset_joints(list(saved), saved.values())
        return IkResult(tuple(float(v) for v in best_q[: len(chain)]), lift_value, *best_err, clash)

    def collisions(self, links: set[int], bodies: Iterable[int], margin: float = 0.005) -> int | None:
        """The first of ``bodies`` (ascending) that any of ``links`` touches (within ``margin``), or None.
        Only bodies whose broad-phase boxes overlap those of the links are measured."""
        wanted = set(bodies)
        near = self.near_links(links, margin)
        for body in sorted(o for o in near if o in wanted):
            if self.link_points(near[body], body, margin):
                return body
        return None

    def near_links(self, links: Iterable[int], distance: float) -> dict[int, list[tuple[int, int]]]:
        """For each other body whose broad-phase boxes come within ``distance`` of one of ``links``: the
        (robot link, body link) pairs whose boxes do. The robot's boxes are read after any joint reset
        (``getAABB``), the other bodies' from PyBullet's broad phase, so the cost follows what is near
        the links, not how many bodies and links there are."""
        b = self.bullet
        pairs: dict[int, set[tuple[int, int]]] = {}
        for link in links:
            lo, hi = b.getAABB(self.body, link)
            found = b.getOverlappingObjects([v - distance for v in lo], [v + distance for v in hi]) or ()
            for body, other in found:
                if body != self.body:
                    pairs.setdefault(int(body), set()).add((link, int(other)))
        return {body: sorted(p) for body, p in pairs.items()}

    def link_points(self, pairs: Iterable[tuple[int, int]], body: int, distance: float) -> list[tuple[Any, ...]]:
        """PyBullet's closest points within ``distance`` between robot links and ``body``'s links, pair by
        pair (``pairs`` of (robot link, body link), as :meth:`near_links` gives them): the same points as
        ``getClosestPoints(robot, body)`` has for those pairs, without measuring every other link."""
        b = self.bullet
        points: list[tuple[Any, ...]] = []
        for link, other in pairs:
            points.extend(b.getClosestPoints(self.body, body, distance, linkIndexA=link, linkIndexB=other))
        return points

    def self_points(self, links: Iterable[int], others: Iterable[int], distance: float) -> list[tuple[Any, ...]]:
        """Closest points within ``distance`` between ``links`` and the robot's own ``others``, measured only
        for the pairs whose boxes come that close."""
        b = self.bullet
        boxes = {link: b.getAABB(self.body, link) for link in {*links, *others}}
        points: list[tuple[Any, ...]] = []
        for link in links:
            (alo, ahi) = boxes[link]
            for other in others:
                if other == link:
                    continue
                (blo, bhi) = boxes[other]
                if all(alo[i] - distance <= bhi[i] and blo[i] - distance <= ahi[i] for i in range(3)):
                    points.extend(b.getClosestPoints(self.body, self.body, distance, linkIndexA=link, linkIndexB=other))
        return points


def _rotation_error(current: FloatArray, target: FloatArray) -> FloatArray:
    """Small-angle axis-angle (world frame) that turns ``current`` towards ``target``: vee of the
    skew part of target * current^T."""
    m = target @ current.T
    return 0.5 * np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]])
