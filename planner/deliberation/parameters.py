"""Recipe parameters as people write them: ``PROPERTY=IRI`` (``knowrob:objectActedOn=world:coke1``),
and as the recipe types them.

`parse_assignments` is the one parser for the command line (``--param``), the ``plan`` management command
and the site's plan form, so all three accept and refuse the same text.  `recipe_parameters` reads the
recipe's restrictions (``toLocation some core:SymbolicPose`` on its put-down step) as the parameters' types,
with the map's individuals of those types as candidates; `parameter_problems` checks given values against
them (``python -m planner instantiate --list-params`` prints them).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from rdflib import URIRef
from rdflib.namespace import OWL, RDF, RDFS
from rdflib.term import Node

from planner.owl.names import local_name, symbol

from .errors import DeliberationError
from .knowledge import Knowledge
from .namespaces import KNOWROB, PLAN, SRDL2, SRDL_CAP, SRDL_COMP


class ParameterSyntaxError(DeliberationError):
    """A parameter assignment that is not ``PROPERTY=IRI``; ``position`` is its 1-based place."""

    def __init__(self, text: str, position: int) -> None:
        self.text = text
        self.position = position
        super().__init__(f"parameter {position} {text!r}: expected PROPERTY=IRI, e.g. objectActedOn=world:coke1")


def parse_assignments(items: Iterable[str]) -> dict[str, str]:
    """``["p=v", ...]`` -> ``{"p": "v"}``; blank items are skipped, a later value for a property wins."""
    out: dict[str, str] = {}
    for position, item in enumerate(items, start=1):
        if not item.strip():
            continue
        prop, sep, value = item.partition("=")
        if not sep or not prop.strip() or not value.strip():
            raise ParameterSyntaxError(item.strip(), position)
        out[prop.strip()] = value.strip()
    return out


# -- the recipe's parameters, typed by its restrictions ------------------------------------------------------

# properties of a recipe's restrictions that structure it or state what it needs, not parameters
_STRUCTURAL = frozenset({KNOWROB.subAction, KNOWROB.subEvents, KNOWROB.orderingConstraints})
_NOT_PARAMETERS = (str(SRDL_CAP), str(SRDL_COMP), str(SRDL2), str(OWL), str(RDF), str(RDFS))


@dataclass(frozen=True)
class Candidate:
    """An individual of the map that fits a parameter: its IRI, planner symbol and ``rdfs:label`` (or "")."""

    iri: str
    symbol: str
    label: str

    def text(self) -> str:
        return f"{self.symbol} <{self.iri}>" + (f" {self.label!r}" if self.label else "")

    def to_dict(self) -> dict[str, str]:
        return {"iri": self.iri, "symbol": self.symbol, "label": self.label}


@dataclass(frozen=True)
class ParameterSpec:
    """A parameter of a recipe: a property its actions restrict. ``types`` are the classes of its
    ``someValuesFrom`` restrictions (a value must be an instance of every one), ``actions`` the recipe
    actions that restrict it, ``fixed`` the value a ``hasValue`` restriction gives (then nothing is to be
    passed), ``candidates`` the map's individuals of all the types."""

    prop: str
    types: tuple[str, ...]
    actions: tuple[str, ...]
    fixed: str | None
    candidates: tuple[Candidate, ...]

    @property
    def name(self) -> str:
        return local_name(self.prop)

    def type_text(self) -> str:
        return " and ".join(local_name(t) for t in self.types) or "any individual"

    def candidates_text(self) -> str:
        if not self.candidates:
            return f"the map has no {self.type_text()}"
        return "candidates in the map: " + ", ".join(c.text() for c in self.candidates)

    def to_dict(self) -> dict[str, Any]:
        return {
            "property": self.prop,
            "name": self.name,
            "types": list(self.types),
            "actions": list(self.actions),
            "fixed": self.fixed,
            "candidates": [c.to_dict() for c in self.candidates],
        }


def _recipe_actions(kb: Knowledge, recipe: Node) -> list[Node]:
    """The recipe and every action below it through ``subAction some`` restrictions, each once."""
    out: list[Node] = []
    stack = [recipe]
    while stack:
        action = stack.pop()
        if action in out:
            continue
        out.append(action)
        for r in kb.own_restrictions(action, KNOWROB.subAction) + kb.own_restrictions(action, KNOWROB.subEvents):
            if r.kind == "some" and isinstance(r.filler, URIRef):
                stack.append(r.filler)
    return out


def recipe_parameters(kb: Knowledge, recipe: Node, members: Sequence[Node]) -> list[ParameterSpec]:
    """The parameters ``recipe`` types with its own restrictions (those of the recipe and its
    sub-actions, not the ones inherited from KnowRob's classes), with the map's candidates
    (``members``: the individuals of the map), in the order of their property IRIs."""
    types: dict[str, list[str]] = {}
    actions: dict[str, list[str]] = {}
    fixed: dict[str, str] = {}
    for action in _recipe_actions(kb, recipe):
        for r in kb.own_restrictions(action):
            p = r.on_property
            if not isinstance(p, URIRef) or p in _STRUCTURAL or str(p).startswith(_NOT_PARAMETERS):
                continue
            if r.kind == "some" and isinstance(r.filler, URIRef):
                types.setdefault(str(p), [])
                if str(r.filler) not in types[str(p)]:
                    types[str(p)].append(str(r.filler))
            elif r.kind == "value":
                fixed.setdefault(str(p), str(r.filler))
                types.setdefault(str(p), [])
            else:
                continue
            acts = actions.setdefault(str(p), [])
            if str(action) not in acts:
                acts.append(str(action))
    out = []
    for prop in sorted(types):
        out.append(
            ParameterSpec(
                prop,
                tuple(types[prop]),
                tuple(actions[prop]),
                fixed.get(prop),
                tuple(candidates_of(kb, [URIRef(t) for t in types[prop]], members)),
            )
        )
    return out


def candidates_of(kb: Knowledge, classes: Sequence[URIRef], members: Sequence[Node]) -> list[Candidate]:
    """The ``members`` that are instances of every class, by IRI."""
    found = [m for m in members if isinstance(m, URIRef) and all(kb.is_instance(m, c) for c in classes)]
    return [Candidate(str(m), symbol(m), str(kb.graph.value(m, RDFS.label) or "")) for m in sorted(found, key=str)]


def mapped_properties(kb: Knowledge) -> frozenset[str]:
    """Every property an HTN annotation's ``plan:VariableMapping`` binds a task variable from."""
    return frozenset(str(p) for p in kb.graph.objects(None, PLAN.mappedFrom) if isinstance(p, URIRef))


def parameter_problems(
    kb: Knowledge, specs: Sequence[ParameterSpec], params: dict[str, URIRef], members: Sequence[Node]
) -> list[str]:
    """What is wrong with the given values, one line each: a value that names nothing or is not of the
    type the recipe requires, or a property neither the recipe nor any annotation uses."""
    by_prop = {s.prop: s for s in specs}
    member_set = set(members)
    known = set(by_prop) | mapped_properties(kb)
    problems = []
    for prop, value in sorted(params.items()):
        spec = by_prop.get(prop)
        if spec is None and prop not in known:
            names = ", ".join(s.name for s in specs if s.fixed is None) or "none"
            problems.append(
                f"{local_name(prop)} ({prop}) is not a parameter of the recipe nor used by any HTN "
                f"annotation; the recipe's parameters: {names}"
            )
            continue
        if not kb.exists(value):
            wanted = f"; the recipe wants a {spec.type_text()}, {spec.candidates_text()}" if spec else ""
            problems.append(f"{local_name(prop)}={value}: names nothing in the loaded knowledge{wanted}")
            continue
        if spec is None:
            continue
        wrong = [t for t in spec.types if not kb.is_instance(value, URIRef(t))]
        if wrong:
            problems.append(
                f"{spec.name}={value}: is not a {' and '.join(local_name(t) for t in wrong)} as the recipe "
                f"requires ({', '.join(local_name(a) for a in spec.actions)}); {spec.candidates_text()}"
            )
        elif spec.types and value not in member_set:
            problems.append(
                f"{spec.name}={value}: is a {spec.type_text()} but not in this map; {spec.candidates_text()}"
            )
    return problems
