"""OWL/RDF handling for the knowledge base, with no web framework: the one safe parser
(``parsing``) and its cache (``cache``: one parse per content, shared by the site, the planner and
the simulator), the four serialisations and HTTP content negotiation (``formats``), names of terms
(``names``), triple-level diffs between revisions (``diff``), ontology summaries (``summary``), the
kind of knowledge a document holds (``kinds``), and resolving ``owl:imports`` (``imports``)."""

from .cache import parse_cached
from .diff import GraphDiff, graph_diff
from .formats import FORMATS, RdfFormat, format_named, guess_format, negotiated_format, requested_format
from .names import local_name, symbol
from .parsing import DEFAULT_MAX_TRIPLES, OwlLimitError, OwlParseError, parse_rdf
from .summary import OntologySummary, summarize

__all__ = [
    "DEFAULT_MAX_TRIPLES",
    "FORMATS",
    "GraphDiff",
    "OntologySummary",
    "OwlLimitError",
    "OwlParseError",
    "RdfFormat",
    "format_named",
    "graph_diff",
    "guess_format",
    "local_name",
    "negotiated_format",
    "parse_cached",
    "parse_rdf",
    "requested_format",
    "summarize",
    "symbol",
]
