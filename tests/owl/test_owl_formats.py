"""The one Accept-header parser and its two policies (pages: None means "the source as uploaded";
the API: the best listed RDF type, else the upload's format), and format guessing by byte-order mark.
(The pages' policy is also pinned by tests/pages/test_pages_rendering_pieces.py through its old import.)"""

from __future__ import annotations

import pytest

from planner.owl.formats import (
    UnknownFormatError,
    format_from_accept,
    guess_format,
    negotiated_format,
    parse_accept,
    requested_format,
)


def test_accept_ranges_are_ranked_by_quality_then_header_order_without_q0_or_blanks():
    ranges = parse_accept("text/turtle;q=0.5, , application/RDF+XML, image/png;q=0, */*;q=0.5;level=1, x;q=bad")
    assert [(r.media, r.quality) for r in ranges] == [("application/rdf+xml", 1.0), ("text/turtle", 0.5), ("*/*", 0.5)]
    assert parse_accept("text/turtle; Q=0.2")[0].quality == 0.2


@pytest.mark.parametrize(
    "accept, requested, default, expected",
    [
        ("", None, "xml", "xml"),  # nothing asked: the format it was uploaded in
        ("*/*", None, "turtle", "turtle"),
        ("text/html, */*;q=0.8", None, "xml", "xml"),
        ("application/n-triples, text/turtle;q=0.9", None, "xml", "nt"),
        ("text/turtle;q=0.1, application/ld+json;q=0.9", None, "xml", "json-ld"),
        ("text/plain", None, "xml", "nt"),  # N-Triples' other media type
        ("application/n-triples;q=0, text/turtle;q=0.2", None, "xml", "turtle"),
        ("application/rdf+xml", "ttl", "xml", "turtle"),  # ?format= wins
        ("image/png", None, "nt", "nt"),
    ],
)
def test_the_apis_negotiation(accept, requested, default, expected):
    assert negotiated_format(accept, requested, default).name == expected


def test_the_apis_negotiation_refuses_an_unknown_format_parameter():
    with pytest.raises(UnknownFormatError, match="unknown RDF format 'rdf-star'"):
        negotiated_format("", "rdf-star", "xml")


def test_the_pages_policy_differs_from_the_apis_where_it_should():
    # a browser gets the uploaded source from a page, the API's default from the API
    browser = "text/html,application/xhtml+xml,application/xml;q=0.9,*/*;q=0.8"
    assert format_from_accept(browser) is None and requested_format(query_value=None, accept=browser) is None
    assert negotiated_format(browser, None, "turtle").name == "xml"  # application/xml is RDF/XML's
    with pytest.raises(UnknownFormatError, match="text/turtle"):
        format_from_accept("image/png")


@pytest.mark.parametrize("codec", ["utf-16", "utf-16-be", "utf-32"])
def test_formats_are_guessed_through_a_byte_order_mark(codec):
    def encoded(text: str) -> bytes:
        return ("\ufeff" + text).encode(codec) if codec.endswith("-be") else text.encode(codec)

    assert guess_format(encoded("@prefix : <http://e.org/#> .\n:a :b :c .\n")) == "turtle"
    assert guess_format(encoded('<?xml version="1.0"?>\n<rdf:RDF/>')) == "xml"
    assert guess_format(encoded('{"@id": "http://e.org/a"}')) == "json-ld"
    assert guess_format(encoded("<http://e.org/a> <http://e.org/b> <http://e.org/c> .\n")) == "nt"
