"""Finds which simulated platform an SRDL description is for, and checks that the arms and tray it
names are the ones the platform's process modules drive (a plan made from the SRDL uses those names)."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

from rdflib import RDF, RDFS, Graph, Literal, URIRef

from planner.owl.names import local_name, symbol

from .errors import RobotModelError
from .owl_files import read_owl_file
from .platforms import PLATFORMS, Platform


@dataclass(frozen=True)
class SrdlComponents:
    """Robot individuals, arms and trays of an SRDL description, as planner symbols."""

    robots: frozenset[str]
    arms: frozenset[str]
    trays: frozenset[str]


def srdl_components(graph: Graph) -> SrdlComponents:
    robots: set[str] = set()
    arms: set[str] = set()
    trays: set[str] = set()
    for s, o in graph.subject_objects(RDF.type):
        t = local_name(o)
        if t == "Arm":
            arms.add(symbol(s))
        elif t == "Tray":
            trays.add(symbol(s))
    for s in set(graph.subjects(RDF.type, None)):
        for cls in graph.objects(s, RDF.type):
            for sup in graph.objects(cls, RDFS.subClassOf):
                if local_name(sup) == "Robot":
                    robots.add(symbol(s))
    return SrdlComponents(frozenset(robots), frozenset(arms), frozenset(trays))


URDF_MODEL = URIRef("http://roboearth-deliberation.org/kb/core.owl#urdfModel")
"""The URDF a robot's SRDL was made from (``core:urdfModel``, a file name, as ``urdf2srdl`` writes it)."""


def srdl_urdf_model(graph: Graph) -> str | None:
    """The URDF file name the SRDL description names for its robot (the first, by name), if any."""
    names = sorted(str(o) for o in graph.objects(None, URDF_MODEL) if isinstance(o, Literal))
    return names[0] if names else None


def find_urdf(name: str, folders: Iterable[Path]) -> Path | None:
    """``name`` (a file name such as ``amigo.urdf``, or a relative path below a folder; never ``..`` or
    absolute) in the first of ``folders`` that has it, directly or in a folder named after its stem
    (``robots/amigo/amigo.urdf``, as the corpus keeps a URDF beside its meshes)."""
    rel = PurePosixPath(name.replace("\\", "/"))
    if not name or rel.is_absolute() or ".." in rel.parts or rel.suffix.lower() != ".urdf":
        return None
    for folder in folders:
        for candidate in (Path(folder) / rel, Path(folder) / rel.stem / rel):
            if candidate.is_file():
                return candidate
    return None


def platform_from_srdl(path: str | Path, *, urdf_folders: Iterable[Path] = (), box_model: bool = False) -> Platform:
    """The simulated platform the SRDL file at ``path`` describes, with every arm its modules drive. An
    SRDL that names its URDF (``core:urdfModel``) runs on that URDF when it is found beside the SRDL or
    in ``urdf_folders`` (unless ``box_model``); otherwise on the project's stand-in model of that robot,
    and the run's report says which model ran."""
    p = Path(path)
    if not p.is_file():
        raise RobotModelError(f"{p}: SRDL file not found")
    graph = read_owl_file(p, what="SRDL description", error=RobotModelError)
    name = None if box_model else srdl_urdf_model(graph)
    urdf = find_urdf(name, [p.parent, *urdf_folders]) if name else None
    if urdf is not None:
        from .real_robots import platform_from_urdf

        return platform_from_urdf(urdf)
    found = srdl_components(graph)
    try:
        return _stand_in(p, found)
    except RobotModelError as exc:
        if name and not box_model:
            looked = ", ".join(str(f) for f in [p.parent, *urdf_folders])
            raise RobotModelError(
                f"{exc}; it names its URDF {name}, which was not found (looked in {looked}, and in a "
                f"folder named after it there): put the URDF with its meshes there, or pass --robot PATH.urdf"
            ) from None
        raise


def _stand_in(p: Path, found: SrdlComponents) -> Platform:
    """The project's stand-in platform whose robot the SRDL describes, with the arms its modules drive."""
    for platform in PLATFORMS.values():
        if platform.robot_symbol in found.robots:
            missing = {a.symbol for a in platform.arms} - found.arms
            if missing:
                raise RobotModelError(
                    f"{p}: describes {platform.robot_symbol} but not its arm(s) "
                    f"{', '.join(sorted(missing))} (no core:Arm individual of that name); regenerate it with "
                    "`python -m simulator urdf2srdl`"
                )
            return platform
    raise RobotModelError(
        f"{p}: no robot individual of a simulated platform (found "
        f"{', '.join(sorted(found.robots)) or 'none'}; expected one of "
        f"{', '.join(known.robot_symbol for known in PLATFORMS.values())})"
    )
