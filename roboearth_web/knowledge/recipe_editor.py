"""The structured recipe editor's reads and writes: a KnowRob recipe as steps, ordering constraints and
required capabilities, read from a document's graph (or a draft's text) and written back into the
document as a new revision, changing only the recipe's own statements.

What a recipe is, as KnowRob reads it (and ``planner.deliberation.recipes`` does): a class with
``knowrob:subAction some Step`` restrictions (in an ``owl:intersectionOf`` or as separate
``rdfs:subClassOf`` axioms), ``knowrob:orderingConstraints hasValue O`` with ``O`` a
``knowrob:PartialOrdering-Strict`` (``occursBeforeInOrdering`` / ``occursAfterInOrdering``), and
``srdl2-cap:dependsOnCapability some C``. Each step is a class below a KnowRob action class with its
``objectActedOn`` / ``toLocation`` / ``fromLocation`` ... restrictions and its capabilities.

Writing replaces, piece by piece, only what changed: the recipe's sub-action, ordering and capability
restrictions (other members of its intersection stay), a changed step's label, action classes and
restrictions (other statements about it stay), the ordering individuals that came or went. A structure
read from a document and written back unchanged gives the document's text back as it was.
"""

from __future__ import annotations

import hashlib
import re
from dataclasses import dataclass, field, replace

import rdflib
from rdflib import BNode, Literal, URIRef
from rdflib.collection import Collection
from rdflib.namespace import OWL, RDF, RDFS

from planner.deliberation.errors import RecipeStructureError
from planner.deliberation.knowledge import Knowledge
from planner.deliberation.namespaces import KNOWROB, PLAN, SRDL_CAP
from planner.deliberation.recipes import ordered_sub_actions, stated_sub_actions
from planner.owl.formats import format_named, serialize_graph
from planner.owl.names import local_name

from . import derived
from .exceptions import InvalidInputError, StaleRevisionError
from .models import Document, Revision
from .permissions import can_view, check_can_edit
from .services import revision_create, revision_graph, source_parse

SUB_ACTION = KNOWROB.subAction
SUB_EVENTS = KNOWROB.subEvents
ORDERING = KNOWROB.orderingConstraints
BEFORE = KNOWROB.occursBeforeInOrdering
AFTER = KNOWROB.occursAfterInOrdering
STRICT = KNOWROB["PartialOrdering-Strict"]
DEPENDS = SRDL_CAP.dependsOnCapability
# the step properties the editor gives their own fields, as KnowRob names them
NAMED_PARAMETERS = (KNOWROB.objectActedOn, KNOWROB.toLocation, KNOWROB.fromLocation)
ACTION_ROOTS = (KNOWROB.Action, KNOWROB.PurposefulAction)
_RECIPE_PROPERTIES = {SUB_ACTION, SUB_EVENTS, ORDERING, DEPENDS}
MAX_STEPS = 200


@dataclass(frozen=True)
class Parameter:
    prop: str
    value: str
    kind: str = "some"  # "some": owl:someValuesFrom (a class or a designator); "value": owl:hasValue


@dataclass(frozen=True)
class Step:
    iri: str
    action_classes: tuple[str, ...] = ()  # its named superclasses: the KnowRob action classes it is one of
    label: str = ""
    parameters: tuple[Parameter, ...] = ()
    capabilities: tuple[str, ...] = ()
    # described elsewhere (a KnowRob class used as it is) or a sub-recipe of its own: shown, moved and
    # removed here, not rewritten
    editable: bool = True

    def parameter(self, prop) -> Parameter | None:
        return next((p for p in self.parameters if p.prop == str(prop)), None)


@dataclass(frozen=True)
class Ordering:
    before: str
    after: str
    iri: str = field(default="", compare=False)  # the PartialOrdering-Strict individual, when stated


@dataclass(frozen=True)
class RecipeStructure:
    iri: str
    label: str = ""
    superclasses: tuple[str, ...] = ()
    steps: tuple[Step, ...] = ()  # in the order the planner reads them
    orderings: tuple[Ordering, ...] = ()
    capabilities: tuple[str, ...] = ()

    def step(self, iri: str) -> Step | None:
        return next((s for s in self.steps if s.iri == iri), None)


class RecipeCycleError(InvalidInputError):
    def __init__(self, cycle: list[str]) -> None:
        self.cycle = cycle
        names = " before ".join(local_name(c) or c for c in [*cycle, cycle[0]])
        super().__init__(f"these ordering constraints form a cycle: {names}; remove one of them", field="orderings")


# --------------------------------------------------------------------------------------------
# reading


def _graph(source: rdflib.Graph | str | bytes, format: str | None, slug: str) -> rdflib.Graph:
    if isinstance(source, rdflib.Graph):
        return source
    return source_parse(source=source, format=format, name="the recipe", slug=slug).graph


def _restriction(g: rdflib.Graph, node) -> tuple[URIRef, str, URIRef] | None:
    """(property, "some" | "value", filler) of a someValuesFrom / hasValue restriction with a named filler."""
    if not isinstance(node, BNode) or (node, RDF.type, OWL.Restriction) not in g:
        return None
    prop = g.value(node, OWL.onProperty)
    for kind, p in (("some", OWL.someValuesFrom), ("value", OWL.hasValue)):
        filler = g.value(node, p)
        if isinstance(prop, URIRef) and isinstance(filler, URIRef):
            return prop, kind, filler
    return None


def _containers(g: rdflib.Graph, cls: URIRef) -> list[tuple[URIRef, BNode]]:
    """The anonymous classes ``cls`` is stated below or equal to: (the linking predicate, the node)."""
    out = []
    for pred in (RDFS.subClassOf, OWL.equivalentClass):
        for o in g.objects(cls, pred):
            if isinstance(o, BNode):
                out.append((pred, o))
    return sorted(out, key=lambda x: (str(x[0]), _sort_key(g, x[1])))


def _sort_key(g: rdflib.Graph, node) -> str:
    return "".join(sorted(f"{p} {o}" for p, o in g.predicate_objects(node) if not isinstance(o, BNode)))


def _own_restrictions(g: rdflib.Graph, cls: URIRef) -> list[tuple[URIRef, str, URIRef]]:
    """The named-filler restrictions ``cls`` states itself: directly or as a member of an intersection."""
    out = []
    for _pred, node in _containers(g, cls):
        r = _restriction(g, node)
        if r is not None:
            out.append(r)
            continue
        for member in Collection(g, g.value(node, OWL.intersectionOf)) if g.value(node, OWL.intersectionOf) else ():
            r = _restriction(g, member)
            if r is not None:
                out.append(r)
    return out


def _label(g: rdflib.Graph, node) -> str:
    return str(g.value(node, RDFS.label) or "")


def _defined(g: rdflib.Graph, node) -> bool:
    return (node, None, None) in g


def recipe_structure(
    source: rdflib.Graph | str | bytes, iri: str, *, format: str | None = None, slug: str = "document"
) -> RecipeStructure:
    """The recipe ``iri`` of ``source`` (a graph, or a document's text): its steps in the order the
    planner reads them, its ordering constraints and capabilities. A source that does not describe it,
    or orders its steps in a cycle, is refused with a message (InvalidInputError)."""
    g = _graph(source, format, slug)
    recipe = URIRef(iri)
    if not _defined(g, recipe):
        raise InvalidInputError(f"the document states nothing about the recipe {iri}", field="recipe")
    kb = Knowledge(g)
    try:
        ordered = ordered_sub_actions(kb, recipe)
    except RecipeStructureError as error:
        raise InvalidInputError(str(error), field="orderings") from None
    steps = []
    for node in ordered:
        if not isinstance(node, URIRef):
            continue
        restrictions = _own_restrictions(g, node)
        nested = bool(stated_sub_actions(kb, node))
        steps.append(
            Step(
                iri=str(node),
                action_classes=tuple(sorted(str(o) for o in g.objects(node, RDFS.subClassOf) if isinstance(o, URIRef))),
                label=_label(g, node),
                parameters=tuple(
                    sorted(
                        (Parameter(str(p), str(f), k) for p, k, f in restrictions if p not in _RECIPE_PROPERTIES),
                        key=lambda x: (x.prop, x.kind, x.value),
                    )
                ),
                capabilities=tuple(sorted({str(f) for p, k, f in restrictions if p == DEPENDS and k == "some"})),
                editable=_defined(g, node) and not nested,
            )
        )
    members = {s.iri for s in steps}
    orderings = []
    for p, k, o in _own_restrictions(g, recipe):
        if p != ORDERING or k != "value":
            continue
        for b in g.objects(o, BEFORE):
            for a in g.objects(o, AFTER):
                if str(b) in members and str(a) in members:
                    orderings.append(Ordering(str(b), str(a), str(o)))
    return RecipeStructure(
        iri=iri,
        label=_label(g, recipe),
        superclasses=tuple(sorted(str(o) for o in g.objects(recipe, RDFS.subClassOf) if isinstance(o, URIRef))),
        steps=tuple(steps),
        orderings=_sorted_orderings(orderings),
        capabilities=tuple(
            sorted({str(f) for p, k, f in _own_restrictions(g, recipe) if p == DEPENDS and k == "some"})
        ),
    )


def recipes_defined(source: rdflib.Graph | str | bytes, *, format: str | None = None) -> list[str]:
    """The classes of ``source`` with sub-actions of their own (the recipes it defines), by IRI."""
    g = _graph(source, format, "document")
    kb = Knowledge(g)
    out = set()
    for s in g.subjects(RDF.type, OWL.Class):
        if isinstance(s, URIRef) and stated_sub_actions(kb, s):
            out.add(str(s))
    return sorted(out)


# --------------------------------------------------------------------------------------------
# checking


def ordering_cycle(steps: list[str], orderings: list[tuple[str, str]]) -> list[str] | None:
    """A cycle among ``orderings`` ((before, after) pairs), as the steps in order, or None."""
    succ: dict[str, list[str]] = {s: [] for s in steps}
    for b, a in orderings:
        succ.setdefault(b, []).append(a)
        succ.setdefault(a, [])
    state: dict[str, int] = {}  # 1: on the path, 2: done
    for start in succ:
        if state.get(start):
            continue
        path, stack = [], [(start, iter(succ[start]))]
        state[start] = 1
        path.append(start)
        while stack:
            node, it = stack[-1]
            nxt = next(it, None)
            if nxt is None:
                stack.pop()
                path.pop()
                state[node] = 2
            elif state.get(nxt) == 1:
                return path[path.index(nxt) :]
            elif not state.get(nxt):
                state[nxt] = 1
                path.append(nxt)
                stack.append((nxt, iter(succ[nxt])))
    return None


def normalized(structure: RecipeStructure) -> RecipeStructure:
    """``structure`` checked (at most MAX_STEPS steps, each once, orderings between its steps and without
    a cycle: RecipeCycleError names it) with its steps in the order the planner will read them: every
    ordering respected, the given order kept where the orderings leave it open (KnowRob's default)."""
    if len(structure.steps) > MAX_STEPS:
        raise InvalidInputError(f"a recipe of more than {MAX_STEPS} steps is not edited here", field="steps")
    iris = [s.iri for s in structure.steps]
    duplicates = sorted({i for i in iris if iris.count(i) > 1})
    if duplicates:
        raise InvalidInputError(
            f"a step may occur once in a recipe; {', '.join(local_name(d) for d in duplicates)} occurs more often",
            field="steps",
        )
    for o in structure.orderings:
        for end in (o.before, o.after):
            if end not in iris:
                raise InvalidInputError(
                    f"an ordering constraint names {local_name(end) or end!r}, which is not a step of the recipe",
                    field="orderings",
                )
        if o.before == o.after:
            raise RecipeCycleError([o.before])
    pairs = list(dict.fromkeys((o.before, o.after) for o in structure.orderings))
    cycle = ordering_cycle(iris, pairs)
    if cycle:
        raise RecipeCycleError(cycle)
    position = {s: i for i, s in enumerate(iris)}
    indeg = {s: 0 for s in iris}
    for _b, a in pairs:
        indeg[a] += 1
    out: list[str] = []
    ready = sorted((s for s in iris if indeg[s] == 0), key=position.__getitem__)
    while ready:
        s = ready.pop(0)
        out.append(s)
        for b, a in pairs:
            if b == s:
                indeg[a] -= 1
                if indeg[a] == 0:
                    ready.append(a)
        ready.sort(key=position.__getitem__)
    by_iri = {s.iri: s for s in structure.steps}
    return replace(structure, steps=tuple(by_iri[i] for i in out), orderings=_sorted_orderings(structure.orderings))


def _sorted_orderings(orderings) -> tuple[Ordering, ...]:
    """Each (before, after) pair once, in a fixed order (the stated individual's IRI kept)."""
    seen: dict[tuple[str, str], Ordering] = {}
    for o in sorted(orderings, key=lambda o: (o.before, o.after, not o.iri, o.iri)):
        seen.setdefault((o.before, o.after), o)
    return tuple(seen.values())


# --------------------------------------------------------------------------------------------
# writing


def _remove_description(g: rdflib.Graph, node) -> None:
    """``node``'s triples and, recursively, those of the blank nodes they lead to."""
    todo = [node]
    while todo:
        n = todo.pop()
        for _s, p, o in list(g.triples((n, None, None))):
            g.remove((n, p, o))
            if isinstance(o, BNode):
                todo.append(o)


def _remove_restrictions(g: rdflib.Graph, cls: URIRef, wanted) -> BNode | None:
    """Removes the restrictions of ``cls`` for which ``wanted(property, kind, filler)`` holds, directly
    stated or members of an intersection (whose other members stay); returns the first intersection such
    a restriction was in (where new ones go), or None."""
    first = None
    for pred, node in _containers(g, cls):
        r = _restriction(g, node)
        if r is not None:
            if wanted(*r):
                g.remove((cls, pred, node))
                _remove_description(g, node)
            continue
        head = g.value(node, OWL.intersectionOf)
        if head is None:
            continue
        members = list(Collection(g, head))
        keep = [m for m in members if not ((r := _restriction(g, m)) and wanted(*r))]
        if len(keep) == len(members):
            continue
        for m in members:
            if m not in keep:
                _remove_description(g, m)
        Collection(g, head).clear()
        g.remove((node, OWL.intersectionOf, head))
        if keep:
            new_head = BNode()
            Collection(g, new_head, keep)
            g.add((node, OWL.intersectionOf, new_head))
            first = first or node
        else:
            g.remove((cls, pred, node))
            _remove_description(g, node)
    return first


def _new_restriction(g: rdflib.Graph, prop, kind: str, filler) -> BNode:
    node = BNode()
    g.add((node, RDF.type, OWL.Restriction))
    g.add((node, OWL.onProperty, URIRef(prop)))
    g.add((node, OWL.someValuesFrom if kind == "some" else OWL.hasValue, URIRef(filler)))
    return node


def _namespace(iri: str) -> str:
    cut = max(iri.rfind("#"), iri.rfind("/"))
    return iri[: cut + 1]


def new_iri(g: rdflib.Graph, namespace: str, name: str, taken=frozenset(), *, numbered: bool = False) -> str:
    """A fresh IRI in ``namespace`` from ``name`` (CamelCased, only letters, digits, ``-`` and ``_``;
    ``numbered``: always with a number, ``TransportADrinkOrder4``)."""
    words = re.findall(r"[A-Za-z0-9_-]+", name)
    base = "".join(w[:1].upper() + w[1:] for w in words) or "Step"
    if base[0].isdigit():
        base = "Step" + base
    n = 1
    candidate = f"{base}{n}" if numbered else base
    while (
        (URIRef(namespace + candidate), None, None) in g
        or (None, None, URIRef(namespace + candidate)) in g
        or (namespace + candidate in taken)
    ):
        n += 1
        candidate = f"{base}{n}"
    return namespace + candidate


def _write_step(g: rdflib.Graph, step: Step, *, new: bool) -> None:
    node = URIRef(step.iri)
    if not new:
        for o in list(g.objects(node, RDFS.label)):
            g.remove((node, RDFS.label, o))
        for o in list(g.objects(node, RDFS.subClassOf)):
            if isinstance(o, URIRef):
                g.remove((node, RDFS.subClassOf, o))
        _remove_restrictions(g, node, lambda p, _k, _f: p not in (SUB_ACTION, SUB_EVENTS, ORDERING))
    else:
        g.add((node, RDF.type, OWL.Class))
    if step.label:
        g.add((node, RDFS.label, Literal(step.label)))
    for c in step.action_classes:
        g.add((node, RDFS.subClassOf, URIRef(c)))
    for p in step.parameters:
        g.add((node, RDFS.subClassOf, _new_restriction(g, p.prop, p.kind, p.value)))
    for c in step.capabilities:
        g.add((node, RDFS.subClassOf, _new_restriction(g, DEPENDS, "some", c)))


def write_recipe(
    structure: RecipeStructure, original_text: str | bytes, *, format: str | None = None, slug: str = "document"
) -> str:
    """``original_text`` with the recipe ``structure.iri`` as ``structure`` describes it: only what changed
    is rewritten (see the module's docstring); everything else the document states is kept, and so are
    its prefixes. Unchanged, the text comes back as it was. Refuses a cycle (RecipeCycleError) and
    ordering constraints between things that are not steps (InvalidInputError)."""
    original = original_text.decode("utf-8") if isinstance(original_text, bytes) else original_text
    parsed = source_parse(source=original, format=format, name="the recipe", slug=slug)
    old = recipe_structure(parsed.graph, structure.iri)
    new = normalized(structure)
    if new == old:
        return original
    g = rdflib.Graph()
    for prefix, namespace in parsed.graph.namespaces():
        g.bind(prefix, namespace, override=True, replace=True)
    for triple in parsed.graph:
        g.add(triple)
    g.bind("knowrob", KNOWROB, override=False)
    recipe = URIRef(new.iri)
    ns = _namespace(new.iri)
    old_steps = {s.iri: s for s in old.steps}

    # the steps that changed, or came
    for step in new.steps:
        before = old_steps.get(step.iri)
        if before is None:
            if not _defined(g, URIRef(step.iri)) or step.editable:
                _write_step(g, step, new=not _defined(g, URIRef(step.iri)))
        elif step != before and before.editable:
            _write_step(g, step, new=False)

    # the recipe's label, kinds, sub-actions, orderings and capabilities
    if new.label != old.label:
        for o in list(g.objects(recipe, RDFS.label)):
            g.remove((recipe, RDFS.label, o))
        if new.label:
            g.add((recipe, RDFS.label, Literal(new.label)))
    if new.superclasses != old.superclasses:
        for o in list(g.objects(recipe, RDFS.subClassOf)):
            if isinstance(o, URIRef):
                g.remove((recipe, RDFS.subClassOf, o))
        for c in new.superclasses:
            g.add((recipe, RDFS.subClassOf, URIRef(c)))
    kept_orderings = {(o.before, o.after): o.iri for o in old.orderings if o.iri}
    if (
        [s.iri for s in new.steps] != [s.iri for s in old.steps]
        or set(new.orderings) != set(old.orderings)
        or new.capabilities != old.capabilities
    ):
        old_individuals = {str(f) for p, k, f in _own_restrictions(g, recipe) if p == ORDERING and k == "value"}
        # constraints the recipe states between things that are not its steps (flavoi's serve_drink orders
        # GraspBottle, not one of its sub-actions): not the editor's, kept as they are
        foreign = old_individuals - {o.iri for o in old.orderings}
        where = _remove_restrictions(
            g, recipe, lambda p, _k, f: p in _RECIPE_PROPERTIES and not (p == ORDERING and str(f) in foreign)
        )
        individuals = []
        taken: set[str] = set()
        for o in dict.fromkeys((o.before, o.after) for o in new.orderings):
            iri = kept_orderings.get(o)
            if iri is None:
                iri = new_iri(g, ns, f"{local_name(new.iri)}Order", taken, numbered=True)
                taken.add(iri)
                node = URIRef(iri)
                g.add((node, RDF.type, STRICT))
                g.add((node, BEFORE, URIRef(o[0])))
                g.add((node, AFTER, URIRef(o[1])))
            individuals.append(iri)
        members = [_new_restriction(g, SUB_ACTION, "some", s.iri) for s in new.steps]
        members += [_new_restriction(g, ORDERING, "value", i) for i in individuals]
        if members:
            if where is not None:
                head = g.value(where, OWL.intersectionOf)
                rest = list(Collection(g, head))
                Collection(g, head).clear()
                g.remove((where, OWL.intersectionOf, head))
                new_head = BNode()
                Collection(g, new_head, members + rest)
                g.add((where, OWL.intersectionOf, new_head))
            else:
                node, head = BNode(), BNode()
                g.add((node, RDF.type, OWL.Class))
                Collection(g, head, members)
                g.add((node, OWL.intersectionOf, head))
                g.add((recipe, RDFS.subClassOf, node))
        for c in new.capabilities:
            g.add((recipe, RDFS.subClassOf, _new_restriction(g, DEPENDS, "some", c)))
        # ordering individuals no longer named by the recipe, and nothing else
        for gone in old_individuals - set(individuals) - foreign:
            if not any(True for _ in g.triples((None, None, URIRef(gone)))):
                _remove_description(g, URIRef(gone))

    # steps that went: their descriptions, when this document has them and nothing else mentions them
    current = {s.iri for s in new.steps}
    for gone in set(old_steps) - current:
        node = URIRef(gone)
        if old_steps[gone].editable and not any(True for _ in g.triples((None, None, node))):
            _remove_description(g, node)
    return serialize_graph(g, format_named(parsed.format)).decode("utf-8")


# --------------------------------------------------------------------------------------------
# the knowledge base around the editor


@dataclass(frozen=True)
class ActionClass:
    iri: str
    label: str
    plannable: bool  # an HTN method decomposes it (or a class above it)


def _readable_revisions(user, documents: list[Document]) -> list[Revision]:
    from .selectors import import_closure

    return [r for r in import_closure(documents, with_source=False) if user is None or can_view(user, r.document)]


def action_classes(*, user, document: Document) -> list[ActionClass]:
    """The KnowRob action classes the knowledge base (the documents ``user`` may read) describes: every
    named class below ``knowrob:Action`` or ``knowrob:PurposefulAction`` (as knowrob.owl, when loaded,
    and the other ontologies state it), and every class an HTN method decomposes; by label. Once per
    state of those documents."""
    from planner.deliberation.pipeline import DEFAULT as DELIBERATION
    from roboearth_web.planning.selectors import revision_sources

    docs = [
        d
        for d in Document.objects.filter(
            kind__in=("ontology", "annotation", "recipe"), current_revision__isnull=False, archived_at__isnull=True
        ).order_by("slug")
        if user is None or can_view(user, d)
    ]
    revisions = _readable_revisions(user, [document, *docs])

    def compute() -> list[ActionClass]:
        kb = DELIBERATION.knowledge(revision_sources(revisions))
        g = kb.graph
        decomposed = {o for o in g.objects(None, PLAN.decomposes) if isinstance(o, URIRef)}
        found: set[URIRef] = set(decomposed)
        todo = list(ACTION_ROOTS)
        while todo:
            c = todo.pop()
            if c in found and c not in decomposed:
                continue
            found.add(c)
            todo.extend(s for s in g.subjects(RDFS.subClassOf, c) if isinstance(s, URIRef) and s not in found)
        plannable = {c for c in found if kb.superclasses(c) & decomposed} | decomposed
        out = [ActionClass(str(c), _label(g, c) or local_name(str(c)), c in plannable) for c in found]
        return sorted(out, key=lambda a: (a.label.lower(), a.iri))

    return derived.cached("recipe-action-classes", derived.revisions_key(revisions), compute)


def action_class_search(classes: list[ActionClass], query: str, *, limit: int = 30) -> list[ActionClass]:
    """The classes whose label or local name contains every word of ``query``, plannable ones first."""
    words = query.lower().split()[:8]
    hits = [
        c
        for c in classes
        if all(w in c.label.lower() or w in local_name(c.iri).lower() or w == c.iri.lower() for w in words)
    ]
    return sorted(hits, key=lambda c: (not c.plannable, c.label.lower()))[:limit]


def draft_feasibility(*, user, document: Document, source: str) -> dict:
    """The capability verdicts of every robot ``user`` may read for the recipes of ``source``, a draft of
    ``document`` (not saved): as ``planning.selectors.recipe_feasibility`` computes them for the current
    revision, with the draft in its place. ``{recipe: [RobotFeasibility...]}``; the draft must parse."""
    from planner.deliberation.capabilities import match, robots_in
    from planner.deliberation.pipeline import DEFAULT as DELIBERATION
    from planner.deliberation.sources import Source
    from roboearth_web.planning import selectors as planning
    from roboearth_web.planning.selectors import RobotFeasibility

    parsed = source_parse(source=source, format=document.current_revision.format, name="the draft", slug=document.slug)
    robots = [
        d
        for d in Document.objects.filter(kind="robot", current_revision__isnull=False, archived_at__isnull=True)
        if user is None or can_view(user, d)
    ]
    revisions = [r for r in _readable_revisions(user, [document, *robots]) if r.document_id != document.pk]
    recipes = recipes_defined(parsed.graph)

    def compute() -> dict:
        sources = (
            *planning.revision_sources(revisions),
            Source(f"{document.slug}@draft", parsed.text.encode("utf-8"), parsed.format),
        )
        kb = DELIBERATION.knowledge(sources)
        return {r: [(str(robot), match(kb, URIRef(r), robot)) for robot in robots_in(kb)] for r in recipes}

    digest = hashlib.sha256(parsed.text.encode("utf-8")).hexdigest()
    verdicts = derived.cached(
        "recipe-draft-feasibility", f"{document.pk}:{digest}|{derived.revisions_key(revisions)}", compute
    )
    robot_docs = {d.slug: d for d in robots}
    by_iri = {}
    from .models import DefinedEntity

    for e in DefinedEntity.objects.filter(
        document__slug__in=list(robot_docs), iri__in={r for rows in verdicts.values() for r, _ in rows}
    ).select_related("document"):
        if e.revision_id == e.document.current_revision_id:
            by_iri[e.iri] = e.document
    return {
        recipe: [RobotFeasibility(robot, by_iri.get(robot), report) for robot, report in rows]
        for recipe, rows in verdicts.items()
    }


def recipe_update(
    *, document: Document, author, structure: RecipeStructure, message: str, base_revision_number: int
) -> Revision:
    """A new revision of ``document`` with its recipe as ``structure`` describes it (``write_recipe``),
    by the normal path: the same permission check, a stale base refused (StaleRevisionError), an
    unchanged recipe refused (UnchangedSourceError)."""
    check_can_edit(author, document)
    current = document.current_revision
    if current is None or current.number != base_revision_number:
        raise StaleRevisionError(document, base_revision_number, current)
    source = write_recipe(structure, current.source, format=current.format, slug=document.slug)
    return revision_create(
        document=document,
        author=author,
        source=source,
        format=current.format,
        message=message,
        base_revision_number=base_revision_number,
    )


def document_recipe(document: Document, iri: str = "") -> RecipeStructure | None:
    """The recipe ``iri`` (or the first the document defines) of ``document``'s current revision."""
    revision = document.current_revision
    graph = revision_graph(revision, slug=document.slug)
    recipes = recipes_defined(graph)
    if iri and iri not in recipes:
        return None
    chosen = iri or (recipes[0] if recipes else "")
    return recipe_structure(graph, chosen) if chosen else None
