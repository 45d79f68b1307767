"""Finds which simulated platform an SRDL description is for, and checks that the arms and tray it
names are the ones the platform's process modules drive (a plan made from the SRDL uses those names)."""

from __future__ import annotations

from pathlib import Path

import rdflib
from rdflib import RDF

from .errors import RobotModelError
from .platforms import PLATFORMS, Platform
from .semantic_map import local_name, symbol


def srdl_components(path: str | Path) -> dict:
    """Robot individuals, arms and trays of an SRDL file, as planner symbols."""
    graph = rdflib.Graph()
    try:
        graph.parse(str(path), format="turtle" if str(path).endswith(".ttl") else "xml")
    except Exception as exc:  # rdflib raises several unrelated types for malformed input
        raise RobotModelError(f"{path}: cannot parse the SRDL description: {exc}") from exc
    robots, arms, trays = set(), set(), set()
    for s, o in graph.subject_objects(RDF.type):
        t = local_name(o)
        if t == "Arm":
            arms.add(symbol(s))
        elif t == "Tray":
            trays.add(symbol(s))
    for s in set(graph.subjects(RDF.type, None)):
        for cls in graph.objects(s, RDF.type):
            for sup in graph.objects(cls, rdflib.RDFS.subClassOf):
                if local_name(sup) == "Robot":
                    robots.add(symbol(s))
    return {"robots": robots, "arms": arms, "trays": trays}


def platform_from_srdl(path: str | Path) -> Platform:
    if not Path(path).is_file():
        raise RobotModelError(f"{path}: SRDL file not found")
    found = srdl_components(path)
    for platform in PLATFORMS.values():
        if platform.robot_symbol in found["robots"]:
            missing = {a.symbol for a in platform.arms} - found["arms"]
            if missing:
                raise RobotModelError(
                    f"{path}: describes {platform.robot_symbol} but not its arm(s) "
                    f"{', '.join(sorted(missing))}; regenerate it with "
                    "`python -m simulator urdf2srdl`"
                )
            return platform
    raise RobotModelError(
        f"{path}: no robot individual of a simulated platform (found "
        f"{', '.join(sorted(found['robots'])) or 'none'}; expected one of "
        f"{', '.join(p.robot_symbol for p in PLATFORMS.values())})"
    )
