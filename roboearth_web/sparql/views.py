"""The SPARQL 1.1 protocol endpoint (``/api/sparql/``) and the query page (``/sparql/``): each reads the
request, calls ``services.sparql_query`` once and writes the answer."""

from __future__ import annotations

from django.http import HttpRequest, HttpResponse, JsonResponse
from django.shortcuts import render
from drf_spectacular.types import OpenApiTypes
from drf_spectacular.utils import OpenApiParameter, OpenApiResponse, extend_schema
from rest_framework.negotiation import BaseContentNegotiation
from rest_framework.permissions import AllowAny
from rest_framework.renderers import JSONRenderer
from rest_framework.views import APIView

from . import results, services
from .examples import EXAMPLES, EXAMPLES_BY_KEY
from .querytext import SparqlInputError

_QUERY_TYPES = ("application/sparql-query",)
_FORM_TYPES = ("application/x-www-form-urlencoded", "multipart/form-data")


class _ErrorsAsJson(BaseContentNegotiation):
    """The endpoint negotiates its result formats itself; DRF's own answers (401, 405) are JSON."""

    def select_parser(self, request, parsers):
        return None

    def select_renderer(self, request, renderers, format_suffix=None):
        return JSONRenderer(), JSONRenderer.media_type


def _error(exc: Exception) -> JsonResponse:
    if isinstance(exc, SparqlInputError):
        body: dict = {"detail": exc.message}
        if exc.line is not None:
            body.update(line=exc.line, column=exc.column)
        return JsonResponse(body, status=exc.status)
    response = JsonResponse({"detail": str(exc)}, status=503)
    if isinstance(exc, services.SparqlBusyError):
        response["Retry-After"] = str(max(1, round(exc.retry_after)))
    return response


def _answer(request: HttpRequest, user, query: str, params) -> HttpResponse:
    try:
        answer = services.sparql_query(
            user=user,
            query=query,
            default_graph_uris=params.getlist("default-graph-uri"),
            named_graph_uris=params.getlist("named-graph-uri"),
        )
        fmt = results.choose_format(
            kind="graph" if answer.form == "graph" else "results",
            format_param=request.GET.get("format"),
            accept=request.headers.get("Accept"),
        )
        body = results.render(answer, fmt)
    except (
        SparqlInputError,
        services.SparqlTimeoutError,
        services.SparqlBusyError,
        services.SparqlUnavailableError,
    ) as exc:
        return _error(exc)
    response = HttpResponse(body, content_type=f"{fmt.media_type}; charset=utf-8")
    response["Vary"] = "Accept, Authorization, Cookie"
    if answer.truncated:
        response["X-SPARQL-Truncated"] = answer.truncated
    return response


_SPARQL_PARAMS = [
    OpenApiParameter("query", OpenApiTypes.STR, description="a SPARQL 1.1 query (SELECT, ASK, CONSTRUCT, DESCRIBE)"),
    OpenApiParameter(
        "default-graph-uri", OpenApiTypes.STR, many=True, description="graphs to use as the default graph"
    ),
    OpenApiParameter("named-graph-uri", OpenApiTypes.STR, many=True, description="graphs GRAPH ?g may match"),
    OpenApiParameter(
        "format", OpenApiTypes.STR, description="json, xml, csv, tsv; turtle, ntriples, rdfxml (else Accept)"
    ),
]
_SPARQL_RESPONSES = {
    (200, "application/sparql-results+json"): OpenApiTypes.OBJECT,
    (200, "application/sparql-results+xml"): OpenApiTypes.STR,
    (200, "text/csv"): OpenApiTypes.STR,
    (200, "text/tab-separated-values"): OpenApiTypes.STR,
    (200, "text/turtle"): OpenApiTypes.STR,
    (200, "application/n-triples"): OpenApiTypes.STR,
    (200, "application/rdf+xml"): OpenApiTypes.STR,
    (400, "application/json"): OpenApiResponse(
        description="the query does not parse (line, column), is an update or uses SERVICE"
    ),
    (406, "application/json"): OpenApiResponse(description="no acceptable result format"),
    (413, "application/json"): OpenApiResponse(description="the query is longer than SPARQL_MAX_QUERY_BYTES"),
    (415, "application/json"): OpenApiResponse(description="the body is neither a form nor application/sparql-query"),
    (503, "application/json"): OpenApiResponse(
        description="past SPARQL_TIMEOUT, every query slot busy, or the store unavailable"
    ),
}


class SparqlApi(APIView):
    """SPARQL 1.1 protocol, read-only, over the current revision of every document the caller may read:
    one named graph per document (``urn:roboearth:document:<slug>``), the default graph their union."""

    permission_classes = [AllowAny]
    throttle_classes: list = []
    content_negotiation_class = _ErrorsAsJson

    @extend_schema(operation_id="sparql_query", parameters=_SPARQL_PARAMS, responses=_SPARQL_RESPONSES)
    def get(self, request):
        if "update" in request.query_params:
            return _error(SparqlInputError("this endpoint is read-only: SPARQL updates are refused"))
        return _answer(request._request, request.user, request.query_params.get("query", ""), request.query_params)

    @extend_schema(
        operation_id="sparql_query_post",
        parameters=[p for p in _SPARQL_PARAMS if p.name != "query"],
        request={
            "application/sparql-query": OpenApiTypes.STR,
            "application/x-www-form-urlencoded": OpenApiTypes.OBJECT,
        },
        responses=_SPARQL_RESPONSES,
    )
    def post(self, request):
        django_request = request._request
        content_type = (django_request.content_type or "").lower()
        if content_type in _QUERY_TYPES:
            try:
                query = django_request.body.decode("utf-8")
            except UnicodeDecodeError:
                return _error(SparqlInputError("the query is not UTF-8 text"))
            return _answer(django_request, request.user, query, django_request.GET)
        if content_type in _FORM_TYPES:
            form = django_request.POST
            if "update" in form:
                return _error(SparqlInputError("this endpoint is read-only: SPARQL updates are refused"))
            return _answer(django_request, request.user, form.get("query", ""), form)
        if content_type == "application/sparql-update":
            return _error(SparqlInputError("this endpoint is read-only: SPARQL updates are refused"))
        return _error(
            SparqlInputError(
                f"cannot read a query from {content_type or 'a body without Content-Type'}; send "
                "application/sparql-query or a form (application/x-www-form-urlencoded) with the field query",
                status=415,
            )
        )


def sparql_page(request: HttpRequest) -> HttpResponse:
    """A query box with example queries; the results as a table (GET, so a query is a link)."""
    example = EXAMPLES_BY_KEY.get(request.GET.get("example", ""))
    query = request.GET.get("query") or (example.query if example else "")
    context: dict = {"query": query or EXAMPLES[0].query, "examples": EXAMPLES, "ran": bool(query)}
    status = 200
    if query:
        try:
            answer = services.sparql_query(user=request.user, query=query)
        except (
            SparqlInputError,
            services.SparqlTimeoutError,
            services.SparqlBusyError,
            services.SparqlUnavailableError,
        ) as exc:
            context["error"] = exc
            status = exc.status if isinstance(exc, SparqlInputError) else 503
        else:
            context["answer"] = answer
            if answer.form == "select":
                context["rows"] = [[_cell(row[v]) for v in answer.variables] for row in answer.rows]
            elif answer.form == "graph":
                context["rows"] = [[_cell(t.subject), _cell(t.predicate), _cell(t.object)] for t in answer.triples]
                context["columns"] = ["subject", "predicate", "object"]
    return render(request, "sparql/query.html", context, status=status)


def _cell(term) -> dict:
    cell = results.table_cell(term)
    slug = services.graph_slug(cell["text"]) if cell["iri"] else None
    cell["document"] = slug
    return cell
