"""OWL/RDF handling for the knowledge base, with no web framework: safe parsing of uploaded
documents (``parsing``), the four serialisations (``formats``), triple-level diffs between
revisions (``diff``), ontology summaries (``summary``), the kind of knowledge a document holds
(``kinds``), and resolving ``owl:imports`` by ontology IRI or file name (``imports``)."""

from .diff import GraphDiff, graph_diff
from .formats import FORMATS, RdfFormat, format_named, guess_format
from .parsing import OwlParseError, parse_rdf
from .summary import OntologySummary, summarize

__all__ = [
    "FORMATS",
    "GraphDiff",
    "OntologySummary",
    "OwlParseError",
    "RdfFormat",
    "format_named",
    "graph_diff",
    "guess_format",
    "parse_rdf",
    "summarize",
]
