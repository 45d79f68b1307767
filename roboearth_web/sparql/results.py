"""SPARQL answers as the protocol's formats: SELECT/ASK as SPARQL JSON, XML, CSV or TSV; CONSTRUCT/DESCRIBE as
Turtle, N-Triples or RDF/XML. Chosen by ``?format=`` or the ``Accept`` header (q-values honoured)."""

from __future__ import annotations

import csv
import io
import json
from dataclasses import dataclass
from xml.sax.saxutils import escape, quoteattr

import pyoxigraph as ox

from .querytext import SparqlInputError
from .services import SparqlAnswer


@dataclass(frozen=True)
class ResultFormat:
    name: str
    media_type: str
    kind: str  # "results" (SELECT, ASK) or "graph" (CONSTRUCT, DESCRIBE)


RESULT_FORMATS = [
    ResultFormat("json", "application/sparql-results+json", "results"),
    ResultFormat("xml", "application/sparql-results+xml", "results"),
    ResultFormat("csv", "text/csv", "results"),
    ResultFormat("tsv", "text/tab-separated-values", "results"),
    ResultFormat("turtle", "text/turtle", "graph"),
    ResultFormat("ntriples", "application/n-triples", "graph"),
    ResultFormat("rdfxml", "application/rdf+xml", "graph"),
]
_ALIASES = {
    "application/json": "json",
    "application/xml": "xml",
    "text/xml": "xml",
    "text/plain": "ntriples",
    "application/x-turtle": "turtle",
    "nt": "ntriples",
    "ttl": "turtle",
    "n-triples": "ntriples",
    "rdf": "rdfxml",
}
_BY_NAME = {f.name: f for f in RESULT_FORMATS}
_BY_TYPE = {f.media_type: f for f in RESULT_FORMATS}


def _accepted(accept: str) -> list[tuple[float, int, str]]:
    items = []
    for position, part in enumerate(accept.split(",")):
        media, *params = (p.strip() for p in part.split(";"))
        q = 1.0
        for param in params:
            if param.startswith("q="):
                try:
                    q = float(param[2:])
                except ValueError:
                    q = 0.0
        if media and q > 0:
            items.append((-q, position, media.lower()))
    return sorted(items)


def choose_format(*, kind: str, format_param: str | None, accept: str | None) -> ResultFormat:
    """The format to answer in: ``?format=`` (a name or a media type) first, then the best ``Accept``
    match for this kind of answer, else SPARQL JSON / Turtle."""
    default = _BY_NAME["json" if kind == "results" else "turtle"]
    if format_param:
        wanted = format_param.strip().lower()
        fmt = _BY_NAME.get(_ALIASES.get(wanted, wanted)) or _BY_TYPE.get(wanted)
        names = ", ".join(f.name for f in RESULT_FORMATS if f.kind == kind)
        if fmt is None:
            raise SparqlInputError(f"unknown format {format_param!r}; use one of: {names}")
        if fmt.kind != kind:
            raise SparqlInputError(f"this query's answer cannot be written as {fmt.name}; use one of: {names}")
        return fmt
    if not accept:
        return default
    for _, _, media in _accepted(accept):
        if media in ("*/*", "application/*", "text/*"):
            return default
        fmt = _BY_TYPE.get(media) or _BY_NAME.get(_ALIASES.get(media, ""))
        if fmt is not None and fmt.kind == kind:
            return fmt
    names = ", ".join(f.media_type for f in RESULT_FORMATS if f.kind == kind)
    raise SparqlInputError(
        f"none of the types in Accept ({accept[:200]}) can hold this answer; accept one of: {names}", status=406
    )


# --------------------------------------------------------------------------------------------
# writers


def _json_term(term) -> dict:
    if isinstance(term, ox.NamedNode):
        return {"type": "uri", "value": term.value}
    if isinstance(term, ox.BlankNode):
        return {"type": "bnode", "value": term.value}
    if isinstance(term, ox.Literal):
        out = {"type": "literal", "value": term.value}
        if term.language:
            out["xml:lang"] = term.language
        elif term.datatype.value != "http://www.w3.org/2001/XMLSchema#string":
            out["datatype"] = term.datatype.value
        return out
    if isinstance(term, ox.Triple):
        return {
            "type": "triple",
            "value": {
                "subject": _json_term(term.subject),
                "predicate": _json_term(term.predicate),
                "object": _json_term(term.object),
            },
        }
    return {"type": "literal", "value": str(term)}


def _bindings(answer: SparqlAnswer):
    for row in answer.rows:
        yield {v: row[v] for v in answer.variables if row[v] is not None}


def _write_json(answer: SparqlAnswer) -> bytes:
    doc: dict = {}
    if answer.truncated:  # first: SPARQL JSON readers (pyoxigraph's, rdflib's) skip it there
        doc["truncated"] = answer.truncated
    if answer.form == "ask":
        doc.update({"head": {}, "boolean": bool(answer.boolean)})
    else:
        doc["head"] = {"vars": answer.variables}
        doc["results"] = {"bindings": [{v: _json_term(t) for v, t in b.items()} for b in _bindings(answer)]}
    return json.dumps(doc, ensure_ascii=False).encode("utf-8")


def _xml_term(term) -> str:
    if isinstance(term, ox.NamedNode):
        return f"<uri>{escape(term.value)}</uri>"
    if isinstance(term, ox.BlankNode):
        return f"<bnode>{escape(term.value)}</bnode>"
    if isinstance(term, ox.Literal):
        if term.language:
            return f"<literal xml:lang={quoteattr(term.language)}>{escape(term.value)}</literal>"
        if term.datatype.value != "http://www.w3.org/2001/XMLSchema#string":
            return f"<literal datatype={quoteattr(term.datatype.value)}>{escape(term.value)}</literal>"
        return f"<literal>{escape(term.value)}</literal>"
    return f"<literal>{escape(str(term))}</literal>"


def _write_xml(answer: SparqlAnswer) -> bytes:
    out = ['<?xml version="1.0"?>\n<sparql xmlns="http://www.w3.org/2005/sparql-results#">']
    if answer.truncated:
        out.append(f"<!-- truncated: {escape(answer.truncated).replace('--', '- -')} -->")
    out.append("<head>" + "".join(f"<variable name={quoteattr(v)}/>" for v in answer.variables) + "</head>")
    if answer.form == "ask":
        out.append(f"<boolean>{'true' if answer.boolean else 'false'}</boolean>")
    else:
        out.append("<results>")
        for b in _bindings(answer):
            cells = "".join(f"<binding name={quoteattr(v)}>{_xml_term(t)}</binding>" for v, t in b.items())
            out.append(f"<result>{cells}</result>")
        out.append("</results>")
    out.append("</sparql>\n")
    return "\n".join(out).encode("utf-8")


def _csv_value(term) -> str:
    if isinstance(term, ox.BlankNode):
        return f"_:{term.value}"
    if isinstance(term, ox.NamedNode | ox.Literal):
        return term.value
    return str(term)


def _write_csv(answer: SparqlAnswer) -> bytes:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\r\n")
    if answer.form == "ask":
        writer.writerow(["boolean"])
        writer.writerow(["true" if answer.boolean else "false"])
    else:
        writer.writerow(answer.variables)
        for row in answer.rows:
            writer.writerow(["" if row[v] is None else _csv_value(row[v]) for v in answer.variables])
    return buffer.getvalue().encode("utf-8")


def _write_tsv(answer: SparqlAnswer) -> bytes:
    if answer.form == "ask":
        return b"?boolean\n" + (b"true\n" if answer.boolean else b"false\n")
    lines = ["\t".join(f"?{v}" for v in answer.variables)]
    for row in answer.rows:
        lines.append("\t".join("" if row[v] is None else str(row[v]) for v in answer.variables))
    return ("\n".join(lines) + "\n").encode("utf-8")


_GRAPH_FORMATS = {"turtle": ox.RdfFormat.TURTLE, "ntriples": ox.RdfFormat.N_TRIPLES, "rdfxml": ox.RdfFormat.RDF_XML}
_WRITERS = {"json": _write_json, "xml": _write_xml, "csv": _write_csv, "tsv": _write_tsv}


def render(answer: SparqlAnswer, fmt: ResultFormat) -> bytes:
    if fmt.kind == "graph":
        return ox.serialize(answer.triples, format=_GRAPH_FORMATS[fmt.name]) or b""
    return _WRITERS[fmt.name](answer)


def table_cell(term) -> dict:
    """A value for the page's results table: its text, and whether it is an IRI (a link)."""
    if term is None:
        return {"text": "", "iri": False}
    if isinstance(term, ox.NamedNode):
        return {"text": term.value, "iri": True}
    return {"text": _csv_value(term), "iri": False}
