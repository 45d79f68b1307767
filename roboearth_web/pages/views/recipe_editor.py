"""The structured recipe editor beside the source editor: a recipe's steps (KnowRob action classes with
their objects and locations), ordering constraints and required capabilities as a form; saving makes a
new revision of the recipe's document like any other edit; a small JSON endpoint gives the capability
verdicts of the draft without saving it. The form works without JavaScript (``static/js/recipe-editor.js``
adds dragging, adding and removing steps, the class search and the live verdicts). Reads and writes go
through ``roboearth_web.knowledge.recipe_editor``."""

from __future__ import annotations

import json
from dataclasses import dataclass, field

from django.contrib import messages
from django.http import Http404, JsonResponse
from django.shortcuts import redirect, render
from django.template.loader import render_to_string
from django.urls import reverse
from django.views.decorators.http import require_http_methods, require_POST

from planner.deliberation.namespaces import CORE, KNOWROB, SRDL_CAP
from planner.owl.names import local_name
from roboearth_web.knowledge import exceptions, recipe_editor
from roboearth_web.knowledge.recipe_editor import NAMED_PARAMETERS, Ordering, Parameter, RecipeStructure, Step
from roboearth_web.knowledge.services import revision_graph

from ..document_access import document_page

MAX_FIELD = 2000
PARAMETER_FIELDS = (("object", NAMED_PARAMETERS[0]), ("to", NAMED_PARAMETERS[1]), ("from", NAMED_PARAMETERS[2]))
_DEFAULT_PREFIXES = {"knowrob": str(KNOWROB), "srdl2-cap": str(SRDL_CAP), "core": str(CORE)}


@dataclass
class StepRow:
    """One step as the form shows it: the text the person typed (or the structure read), kept as typed."""

    key: str
    iri: str = ""
    action: str = ""
    label: str = ""
    object: str = ""
    to: str = ""
    from_: str = ""
    kinds: dict = field(default_factory=dict)  # "object"/"to"/"from" -> "some" | "value"
    capabilities: str = ""
    extra: str = "[]"  # the step's other parameters (JSON), carried through the form unchanged
    editable: bool = True
    remove: bool = False


@dataclass
class OrderRow:
    before: str = ""
    after: str = ""


class Prefixes:
    """Prefixed names for the form: the document's own prefixes, then KnowRob's, SRDL's and the core's."""

    def __init__(self, graph) -> None:
        self.by_prefix = dict(_DEFAULT_PREFIXES)
        for prefix, ns in graph.namespaces():
            if prefix:
                self.by_prefix[prefix] = str(ns)
        self.by_ns = sorted(((ns, p) for p, ns in self.by_prefix.items()), key=lambda x: -len(x[0]))

    def compact(self, iri: str) -> str:
        for ns, prefix in self.by_ns:
            rest = iri[len(ns) :]
            if iri.startswith(ns) and rest and all(c.isalnum() or c in "-_." for c in rest):
                return f"{prefix}:{rest}"
        return iri

    def expand(self, text: str, what: str) -> str:
        text = text.strip().strip("<>")
        if not text:
            return ""
        if "://" in text or text.startswith("urn:"):
            if any(c.isspace() for c in text) or len(text) > MAX_FIELD:
                raise exceptions.InvalidInputError(f"{what}: {text[:80]!r} is not an IRI", field=what)
            return text
        prefix, sep, rest = text.partition(":")
        if not sep or prefix not in self.by_prefix or not rest or any(c.isspace() for c in rest):
            known = ", ".join(sorted(self.by_prefix))
            raise exceptions.InvalidInputError(
                f"{what}: {text[:80]!r} is neither an IRI nor a prefixed name with a known prefix ({known})",
                field=what,
            )
        return self.by_prefix[prefix] + rest


def _rows_from_structure(structure: RecipeStructure, prefixes: Prefixes) -> list[StepRow]:
    rows = []
    for step in structure.steps:
        named = {}
        kinds = {}
        for name, prop in PARAMETER_FIELDS:
            p = step.parameter(prop)
            named[name] = prefixes.compact(p.value) if p else ""
            kinds[name] = p.kind if p else "some"
        others = [p for p in step.parameters if p.prop not in {str(x) for x in NAMED_PARAMETERS}]
        rows.append(
            StepRow(
                key=step.iri,
                iri=step.iri,
                action=" ".join(prefixes.compact(c) for c in step.action_classes),
                label=step.label,
                object=named["object"],
                to=named["to"],
                from_=named["from"],
                kinds=kinds,
                capabilities=" ".join(prefixes.compact(c) for c in step.capabilities),
                extra=json.dumps([[p.prop, p.kind, p.value] for p in others]),
                editable=step.editable,
            )
        )
    return rows


def _rows_from_post(post) -> tuple[list[StepRow], list[OrderRow]]:
    def count(name: str) -> int:
        try:
            return max(0, min(int(post.get(name, "0")), recipe_editor.MAX_STEPS + 1))
        except ValueError:
            return 0

    steps = []
    for i in range(count("step-count")):
        p = f"step-{i}-"
        if p + "key" not in post:
            continue
        steps.append(
            StepRow(
                key=post.get(p + "key", "")[:MAX_FIELD],
                iri=post.get(p + "iri", "")[:MAX_FIELD],
                action=post.get(p + "action", "")[:MAX_FIELD],
                label=post.get(p + "label", "")[:500],
                object=post.get(p + "object", "")[:MAX_FIELD],
                to=post.get(p + "to", "")[:MAX_FIELD],
                from_=post.get(p + "from", "")[:MAX_FIELD],
                kinds={n: "value" if post.get(f"{p}{n}-kind") == "value" else "some" for n, _ in PARAMETER_FIELDS},
                capabilities=post.get(p + "capabilities", "")[:MAX_FIELD],
                extra=post.get(p + "extra", "[]")[: MAX_FIELD * 4],
                editable=post.get(p + "editable", "1") == "1",
                remove=bool(post.get(p + "remove")),
            )
        )

    # the order the person gave: positions (without JavaScript), else the order the rows came in
    def position(item):
        index, row = item
        try:
            return (float(post.get(f"step-{index}-position", "") or index + 1), index)
        except ValueError:
            return (index + 1, index)

    steps = [row for _, row in sorted(enumerate(steps), key=position)]
    orders = []
    for i in range(count("order-count")):
        before, after = post.get(f"order-{i}-before", ""), post.get(f"order-{i}-after", "")
        if (before or after) and not post.get(f"order-{i}-remove"):
            orders.append(OrderRow(before[:MAX_FIELD], after[:MAX_FIELD]))
    return steps, orders


def _structure_from_rows(
    iri: str, post, steps: list[StepRow], orders: list[OrderRow], prefixes: Prefixes, graph
) -> RecipeStructure:
    """The structure the form describes; InvalidInputError names the first thing that is not acceptable."""
    namespace = iri[: max(iri.rfind("#"), iri.rfind("/")) + 1]
    taken: set[str] = set()
    keys: dict[str, str] = {}
    out = []
    for n, row in enumerate(steps, start=1):
        if row.remove:
            continue
        what = f"step {n}"
        actions = tuple(prefixes.expand(a, f"{what}, action class") for a in row.action.split())
        if not actions and row.editable:
            raise exceptions.InvalidInputError(f"{what} needs an action class (a KnowRob action)", field="steps")
        step_iri = row.iri
        if not step_iri:
            step_iri = recipe_editor.new_iri(graph, namespace, row.label or local_name(actions[0]), taken)
        taken.add(step_iri)
        keys[row.key] = step_iri
        parameters = []
        for name, prop in PARAMETER_FIELDS:
            value = prefixes.expand(getattr(row, "from_" if name == "from" else name), f"{what}, {local_name(prop)}")
            if value:
                parameters.append(Parameter(str(prop), value, row.kinds.get(name, "some")))
        try:
            extra = json.loads(row.extra or "[]")
            parameters += [Parameter(str(p), str(v), "value" if k == "value" else "some") for p, k, v in extra]
        except (ValueError, TypeError):
            raise exceptions.InvalidInputError(f"{what}: its other parameters were garbled", field="steps") from None
        out.append(
            Step(
                iri=step_iri,
                action_classes=tuple(sorted(set(actions))),
                label=row.label.strip(),
                parameters=tuple(sorted(parameters, key=lambda x: (x.prop, x.kind, x.value))),
                capabilities=tuple(
                    sorted({prefixes.expand(c, f"{what}, capability") for c in row.capabilities.split()})
                ),
                editable=row.editable,
            )
        )
    orderings = []
    for o in orders:
        if not o.before or not o.after:
            raise exceptions.InvalidInputError(
                "an ordering constraint needs a step before and a step after", field="orderings"
            )
        if o.before not in keys or o.after not in keys:
            raise exceptions.InvalidInputError(
                "an ordering constraint names a step that is not (or no longer) in the recipe; remove the constraint",
                field="orderings",
            )
        orderings.append(Ordering(keys[o.before], keys[o.after]))
    return RecipeStructure(
        iri=iri,
        label=post.get("recipe-label", "").strip()[:500],
        superclasses=tuple(
            sorted({prefixes.expand(c, "the recipe's kind") for c in post.get("superclasses", "").split()})
        ),
        steps=tuple(out),
        orderings=tuple(orderings),
        capabilities=tuple(
            sorted({prefixes.expand(c, "the recipe's capability") for c in post.get("capabilities", "").split()})
        ),
    )


def _row_name(row: StepRow) -> str:
    return row.label or local_name(row.iri) or row.action or row.key


def _recipe_iri(request, document, graph) -> str:
    recipes = recipe_editor.recipes_defined(graph)
    iri = (request.GET.get("recipe") or request.POST.get("recipe") or "").strip()
    if iri and iri in recipes:
        return iri
    if iri or not recipes:
        raise Http404(
            f"The document {document.slug!r} defines no recipe {iri!r}."
            if iri
            else f"The document {document.slug!r} defines no recipe (no class with subAction restrictions)."
        )
    return recipes[0]


def _context(request, document, graph, iri, prefixes, steps, orders, post=None) -> dict:
    post = post or {}
    try:
        structure = recipe_editor.recipe_structure(graph, iri)
    except exceptions.InvalidInputError:
        structure = RecipeStructure(iri)
    recipes = recipe_editor.recipes_defined(graph)
    classes = recipe_editor.action_classes(user=request.user, document=document)
    return {
        "document": document,
        "tab": "edit",
        "recipe_iri": iri,
        "recipes": recipes,
        "steps": steps,
        "orders": orders,
        "recipe_label": post.get("recipe-label", structure.label),
        "superclasses": post.get("superclasses", " ".join(prefixes.compact(c) for c in structure.superclasses)),
        "capabilities": post.get("capabilities", " ".join(prefixes.compact(c) for c in structure.capabilities)),
        "message": post.get("message", ""),
        "base_revision": post.get("base_revision", document.current_revision.number),
        "action_classes": [(prefixes.compact(c.iri), c.label, c.plannable) for c in classes],
        "step_keys": [(row.key, _row_name(row)) for row in steps if not row.remove],
        "empty_row": StepRow(key="new-__i__"),
        "empty_order": OrderRow(),
        "prefixes": sorted(prefixes.by_prefix.items()),
    }


@document_page(needs="edit")
@require_http_methods(["GET", "POST"])
def recipe_edit(request, document):
    current = document.current_revision
    graph = revision_graph(current, slug=document.slug)
    iri = _recipe_iri(request, document, graph)
    prefixes = Prefixes(graph)
    if request.method == "GET":
        try:
            structure = recipe_editor.recipe_structure(graph, iri)
        except exceptions.InvalidInputError as error:  # a cycle in the saved source: fixed in the source editor
            context = _context(request, document, graph, iri, prefixes, [], [])
            context.update(error=f"{error}; fix it in the source editor first", error_field=error.field)
            return render(request, "pages/recipe_editor.html", context, status=200)
        steps = _rows_from_structure(structure, prefixes)
        orders = [OrderRow(o.before, o.after) for o in structure.orderings]
        return render(
            request, "pages/recipe_editor.html", _context(request, document, graph, iri, prefixes, steps, orders)
        )
    steps, orders = _rows_from_post(request.POST)
    action = request.POST.get("action", "save")
    if action == "add-step":  # without JavaScript: the same form with one more, empty step
        steps.append(StepRow(key=f"new-{len(steps) + 1}"))
        return render(
            request,
            "pages/recipe_editor.html",
            _context(request, document, graph, iri, prefixes, steps, orders, request.POST),
        )
    if action == "add-order":
        orders.append(OrderRow())
        return render(
            request,
            "pages/recipe_editor.html",
            _context(request, document, graph, iri, prefixes, steps, orders, request.POST),
        )
    context = _context(request, document, graph, iri, prefixes, steps, orders, request.POST)
    if action == "verdict":  # without JavaScript: the draft's verdicts in the page, nothing saved
        try:
            context["verdict_html"] = _draft_verdict(request, document, iri, prefixes, steps, orders, graph)[0]
        except (exceptions.InvalidInputError, exceptions.DocumentParseError) as error:
            context.update(error=str(error), error_field=getattr(error, "field", ""))
            return render(request, "pages/recipe_editor.html", context, status=400)
        return render(request, "pages/recipe_editor.html", context)
    message = request.POST.get("message", "").strip()[:500]
    try:
        base = int(request.POST.get("base_revision", ""))
    except ValueError:
        base = -1
    try:
        structure = _structure_from_rows(iri, request.POST, steps, orders, prefixes, graph)
        if not message:
            raise exceptions.InvalidInputError("say what changed and why", field="message")
        revision = recipe_editor.recipe_update(
            document=document, author=request.user, structure=structure, message=message, base_revision_number=base
        )
    except exceptions.StaleRevisionError as error:
        context.update(conflict=error, base_revision=error.current_number)
        return render(request, "pages/recipe_editor.html", context, status=409)
    except exceptions.DocumentParseError as error:  # the rewritten document does not parse: the source's problem
        context.update(error=str(error))
        return render(request, "pages/recipe_editor.html", context, status=400)
    except exceptions.InvalidInputError as error:  # a cycle, a name that is no IRI, nothing changed...
        context.update(error=str(error), error_field=error.field)
        return render(request, "pages/recipe_editor.html", context, status=400)
    messages.success(request, f"Saved revision {revision.number}.")
    return redirect(reverse("pages:recipe-edit", args=[document.slug]) + f"?recipe={_quote(iri)}")


@document_page(needs="edit")
@require_POST
def recipe_verdict(request, document):
    """The capability verdicts of the draft the form describes, without saving: JSON with the verdict
    table's HTML (what the page shows) and the verdicts themselves."""
    current = document.current_revision
    graph = revision_graph(current, slug=document.slug)
    iri = _recipe_iri(request, document, graph)
    prefixes = Prefixes(graph)
    steps, orders = _rows_from_post(request.POST)
    try:
        html, rows, planned = _draft_verdict(request, document, iri, prefixes, steps, orders, graph)
    except (exceptions.InvalidInputError, exceptions.DocumentParseError) as error:
        return JsonResponse({"ok": False, "error": str(error)}, status=400)
    return JsonResponse(
        {
            "ok": True,
            "html": html,
            "order": [s.iri for s in planned.steps],
            "verdicts": [{"robot": row.robot_iri, **row.report.to_dict()} for row in rows],
        }
    )


def _draft_verdict(request, document, iri, prefixes, steps, orders, graph):
    """The verdict table's HTML, the verdict rows and the structure as written, for the form's draft."""
    current = document.current_revision
    structure = _structure_from_rows(iri, request.POST, steps, orders, prefixes, graph)
    draft = recipe_editor.write_recipe(structure, current.source, format=current.format, slug=document.slug)
    feasibility = recipe_editor.draft_feasibility(user=request.user, document=document, source=draft)
    planned = recipe_editor.recipe_structure(draft, iri, format=current.format, slug=document.slug)
    rows = feasibility.get(iri, [])
    html = render_to_string("pages/_recipe_verdict.html", {"rows": rows, "recipe_iri": iri}, request=request)
    return html, rows, planned


@document_page(needs="view")
def recipe_action_classes(request, document):
    """The KnowRob action classes matching ``?q=`` (label or local name), as JSON."""
    classes = recipe_editor.action_classes(user=request.user, document=document)
    graph = revision_graph(document.current_revision, slug=document.slug)
    prefixes = Prefixes(graph)
    hits = recipe_editor.action_class_search(classes, request.GET.get("q", "")[:200])
    return JsonResponse(
        {
            "classes": [
                {"iri": c.iri, "name": prefixes.compact(c.iri), "label": c.label, "plannable": c.plannable}
                for c in hits
            ]
        }
    )


def _quote(iri: str) -> str:
    from urllib.parse import quote

    return quote(iri, safe="")
