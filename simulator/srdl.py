"""URDF to SRDL, as the paper's conversion tool: links and joints as ``srdl2-comp:UrdfLink`` /
``UrdfJoint`` individuals with ``urdfName`` and the tree (``succeedingJoint``/``succeedingLink``), one
``ComponentComposition`` per arm (also ``core:Arm``) with its base and end links, a gripper per arm
(``core:Gripper``, ``core:gripperOfArm``), a tray (``core:Tray``), and the robot class with a
``srdl2-cap:hasCapability some C`` axiom for each capability the hardware supports. The structure
follows KnowRob's own ``amigo.owl``."""

from __future__ import annotations

import re
from dataclasses import dataclass

from rdflib import OWL, RDF, RDFS, BNode, Graph, Literal, Namespace, URIRef
from rdflib.collection import Collection
from rdflib.term import Node

from planner.owl.names import local_name

from .kinematic_chains import RobotStructure
from .urdf_model import UrdfModel

CORE = Namespace("http://roboearth-deliberation.org/kb/core.owl#")
KNOWROB = Namespace("http://ias.cs.tum.edu/kb/knowrob.owl#")
COMP = Namespace("http://ias.cs.tum.edu/kb/srdl2-comp.owl#")
CAP = Namespace("http://ias.cs.tum.edu/kb/srdl2-cap.owl#")
JOINT_CLASSES = {
    "revolute": "RevoluteUrdfJoint",
    "continuous": "ContinuousUrdfJoint",
    "prismatic": "PrismaticUrdfJoint",
    "fixed": "FixedUrdfJoint",
    "planar": "PlanarUrdfJoint",
    "floating": "FloatingUrdfJoint",
}


@dataclass(frozen=True)
class SrdlNames:
    namespace: str
    robot_class: str
    robot_individual: str

    @classmethod
    def for_robot(cls, robot_name: str, namespace: str | None = None) -> SrdlNames:
        slug = _slug(robot_name)
        ns = namespace or f"http://roboearth-deliberation.org/kb/{slug}.owl#"
        return cls(ns, slug[:1].upper() + slug[1:], f"{slug}-robot1")


def _slug(name: str) -> str:
    return re.sub(r"[^a-z0-9\-]+", "-", name.lower().replace("_", "-")).strip("-") or "robot"


def capabilities(structure: RobotStructure) -> list[str]:
    caps = []
    if structure.mobile_base:
        caps.append("move_base")
    if structure.arms:
        caps.append("move_arm")
    if any(a.finger_links for a in structure.arms):
        caps += ["gripper_action", "GraspingCapability"]
    return caps


@dataclass(frozen=True)
class Software:
    """The software components a robot runs, which its URDF cannot show but real SRDL lists (KnowRob's
    PR2.owl and amigo.owl): a motion controller per arm, navigation and localization on a mobile base,
    and object recognition when the robot has it (``urdf2srdl --object-recognition``). KnowRob's
    capability rules (``cap_available_on_robot``) find capabilities through these components."""

    arm_controllers: bool = True
    base_navigation: bool = True
    object_recognition: bool = False


def urdf_to_srdl(
    model: UrdfModel,
    structure: RobotStructure,
    names: SrdlNames | None = None,
    software: Software | None = None,
) -> Graph:
    names = names or SrdlNames.for_robot(model.name)
    ns = Namespace(names.namespace)
    slug = _slug(model.name)
    g = Graph()
    for prefix, n in (
        ("core", CORE),
        ("knowrob", KNOWROB),
        ("srdl2-comp", COMP),
        ("srdl2-cap", CAP),
        ("owl", OWL),
        (slug, ns),
    ):
        g.bind(prefix, n)
    onto = URIRef(names.namespace.rstrip("#"))
    g.add((onto, RDF.type, OWL.Ontology))
    g.add(
        (
            onto,
            RDFS.comment,
            Literal(
                f"SRDL of {model.name}, generated from {model.source.rsplit('/', 1)[-1]} "
                "by `python -m simulator urdf2srdl`."
            ),
        )
    )

    link_names = set(model.links)
    link_slugs = {_slug(name) for name in link_names}

    def link_iri(link: str) -> URIRef:
        return ns[f"{slug}-{_slug(link)}"]

    def joint_iri(joint: str) -> URIRef:
        local = f"{slug}-{_slug(joint)}"
        return ns[local + "-joint"] if joint in link_names or _slug(joint) in link_slugs else ns[local]

    # Robot class with its capabilities, as an intersection of someValuesFrom restrictions.
    robot_class = ns[names.robot_class]
    g.add((robot_class, RDF.type, OWL.Class))
    g.add((robot_class, RDFS.subClassOf, KNOWROB.Robot))
    restrictions: list[Node] = []
    for cap in capabilities(structure):
        r = BNode()
        g.add((r, RDF.type, OWL.Restriction))
        g.add((r, OWL.onProperty, CAP.hasCapability))
        g.add((r, OWL.someValuesFrom, CAP[cap]))
        restrictions.append(r)
    if restrictions:
        inter, head = BNode(), BNode()
        g.add((inter, RDF.type, OWL.Class))
        Collection(g, head, restrictions)
        g.add((inter, OWL.intersectionOf, head))
        g.add((robot_class, RDFS.subClassOf, inter))

    robot = ns[names.robot_individual]
    g.add((robot, RDF.type, OWL.NamedIndividual))
    g.add((robot, RDF.type, robot_class))
    g.add((robot, COMP.succeedingLink, link_iri(model.root)))
    # the URDF it was made from, by file name: the simulator runs the robot on it where it is found
    # (simulator.srdl_reader.platform_from_srdl; the site looks in the corpus' robots folder)
    g.add((robot, CORE.urdfModel, Literal(model.source.replace("\\", "/").rsplit("/", 1)[-1])))

    for link in model.links:
        iri = link_iri(link)
        g.add((iri, RDF.type, OWL.NamedIndividual))
        g.add((iri, RDF.type, COMP.UrdfLink))
        g.add((iri, COMP.urdfName, Literal(link)))
        for j in model.children(link):
            g.add((iri, COMP.succeedingJoint, joint_iri(j.name)))
    if structure.mobile_base:
        g.add((link_iri(model.root), RDF.type, COMP.MobileBase))
    for j in model.joints:
        iri = joint_iri(j.name)
        g.add((iri, RDF.type, OWL.NamedIndividual))
        g.add((iri, RDF.type, COMP[JOINT_CLASSES.get(j.type, "UrdfJoint")]))
        g.add((iri, COMP.urdfName, Literal(j.name)))
        g.add((iri, COMP.succeedingLink, link_iri(j.child)))

    sides = [a.side for a in structure.arms]
    for k, arm in enumerate(structure.arms):
        if arm.name:
            arm_name = arm.name
        elif len(structure.arms) == 1:
            arm_name = f"{slug}-arm"
        elif arm.side and sides.count(arm.side) == 1:
            arm_name = f"{slug}-arm-{arm.side}"
        else:
            arm_name = f"{slug}-arm-{k + 1}"
        a = ns[_slug(arm_name)]
        for t in (OWL.NamedIndividual, COMP.ComponentComposition, COMP.ArmComponent, CORE.Arm):
            g.add((a, RDF.type, t))
        g.add((a, COMP.baseLinkOfComposition, link_iri(arm.base_link)))
        for end in arm.finger_links or (arm.tip_link,):
            g.add((a, COMP.endLinkOfComposition, link_iri(end)))
        for jn in arm.joints:
            g.add((a, COMP.linkInComposition, link_iri(model.joint(jn).child)))
        g.add((robot, COMP.subComponent, a))
        if arm.finger_links:
            gripper_name = arm.gripper_name or (
                arm_name.replace("arm", "gripper") if "arm" in arm_name else f"{arm_name}-gripper"
            )
            gr = ns[_slug(gripper_name)]
            for t in (OWL.NamedIndividual, COMP.ComponentComposition, COMP.GripperComponent, CORE.Gripper):
                g.add((gr, RDF.type, t))
            g.add((gr, COMP.baseLinkOfComposition, link_iri(arm.tip_link)))
            for end in arm.finger_links:
                g.add((gr, COMP.endLinkOfComposition, link_iri(end)))
            g.add((gr, CORE.gripperOfArm, a))
            g.add((robot, COMP.subComponent, gr))
    for k, tray in enumerate(structure.trays):
        name = tray.name or (f"{slug}-tray" if len(structure.trays) == 1 else f"{slug}-tray-{k + 1}")
        t = ns[_slug(name)]
        for typ in (OWL.NamedIndividual, COMP.ComponentComposition, CORE.Tray):
            g.add((t, RDF.type, typ))
        g.add((t, COMP.baseLinkOfComposition, link_iri(tray.parent_link)))
        g.add((t, COMP.endLinkOfComposition, link_iri(tray.link)))
        g.add((robot, COMP.subComponent, t))
    software = software or Software()
    parts: list[tuple[str, URIRef]] = []
    if software.arm_controllers:
        for arm_iri in list(g.subjects(RDF.type, COMP.ArmComponent)):
            parts.append((f"{local_name(arm_iri)}-controller", COMP.ArmMotionController))
    if software.base_navigation and structure.mobile_base:
        parts += [(f"{slug}-navigation-component", COMP.NavigationComponent)]
        parts += [(f"{slug}-localization-component", COMP.LocalizationComponent)]
    if software.object_recognition:
        parts += [(f"{slug}-object-recognition-model", KNOWROB.ObjectRecognitionModel)]
        parts += [(f"{slug}-object-recognition-component", COMP.ObjectRecognitionComponent)]
    for name, cls in parts:
        part = ns[name]
        g.add((part, RDF.type, OWL.NamedIndividual))
        g.add((part, RDF.type, cls))
        g.add((robot, COMP.subComponent, part))
    return g


def srdl_text(graph: Graph) -> str:
    """RDF/XML with subjects and properties in sorted order, so a regenerated fixture diffs cleanly
    (rdflib's own serializers order by hash). Blank nodes are written nested where they are used."""
    from xml.sax.saxutils import escape, quoteattr

    nm = graph.namespace_manager
    prefixes = {p: str(n) for p, n in nm.namespaces()}
    used: set[str] = set()

    def qname(iri: Node) -> str:
        for prefix, ns in sorted(prefixes.items(), key=lambda kv: -len(kv[1])):
            if str(iri).startswith(ns) and prefix:
                local = str(iri)[len(ns) :]
                if local and (local[0].isalpha() or local[0] == "_") and all(c.isalnum() or c in "_-." for c in local):
                    used.add(prefix)
                    return f"{prefix}:{local}"
        raise ValueError(f"no XML name for {iri}")

    def props(subject: Node, indent: int) -> list[str]:
        lines = []
        for p, o in sorted(graph.predicate_objects(subject), key=lambda po: (str(po[0]), str(po[1]))):
            tag = qname(p)
            pad = " " * indent
            if isinstance(o, URIRef):
                lines.append(f"{pad}<{tag} rdf:resource={quoteattr(str(o))}/>")
            elif isinstance(o, Literal):
                dt = f" rdf:datatype={quoteattr(str(o.datatype))}" if o.datatype else ""
                lines.append(f"{pad}<{tag}{dt}>{escape(str(o))}</{tag}>")
            elif (o, RDF.first, None) in graph:
                lines.append(f'{pad}<{tag} rdf:parseType="Collection">')
                for item in Collection(graph, o):
                    lines.append(f"{pad}  <rdf:Description>")
                    lines.extend(props(item, indent + 4))
                    lines.append(f"{pad}  </rdf:Description>")
                lines.append(f"{pad}</{tag}>")
            else:
                lines.append(f"{pad}<{tag}>")
                lines.append(f"{pad}  <rdf:Description>")
                lines.extend(props(o, indent + 4))
                lines.append(f"{pad}  </rdf:Description>")
                lines.append(f"{pad}</{tag}>")
        return lines

    body = []
    for subject in sorted({s for s in graph.subjects() if isinstance(s, URIRef)}, key=str):
        body.append(f"  <rdf:Description rdf:about={quoteattr(str(subject))}>")
        body.extend(props(subject, 4))
        body.append("  </rdf:Description>")
    used.add("rdf")
    head = ['<?xml version="1.0" encoding="utf-8"?>', "<rdf:RDF"]
    head += [f"    xmlns:{p}={quoteattr(prefixes[p])}" for p in sorted(used)]
    head[-1] += ">"
    return "\n".join(head + body + ["</rdf:RDF>", ""])
