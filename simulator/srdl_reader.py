"""Finds which simulated platform an SRDL description is for, and checks that the arms and tray it
names are the ones the platform's process modules drive (a plan made from the SRDL uses those names)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from rdflib import RDF, RDFS, Graph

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


def platform_from_srdl(path: str | Path) -> Platform:
    """The simulated platform the SRDL file at ``path`` describes, with every arm its modules drive."""
    p = Path(path)
    if not p.is_file():
        raise RobotModelError(f"{p}: SRDL file not found")
    found = srdl_components(read_owl_file(p, what="SRDL description", error=RobotModelError))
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
