"""Every parse, render and diff costs time and memory linear in the document: the three hostile
files of issue 9, the hard limits (triples, entity expansion) and their errors, N-Triples errors
found without printing, and text in UTF-16. Cost is measured by counting (output bytes, triples
read, characters copied), never by a clock; ``bench/owl_limits.py`` prints the times."""

from __future__ import annotations

import pickle

import pytest
import rdflib
from rdflib.plugins.parsers.notation3 import RDFSink
from rdflib.plugins.parsers.rdfxml import RDFXMLHandler

from planner.owl.diff import graph_diff, graph_statements
from planner.owl.parsing import (
    DEFAULT_MAX_TRIPLES,
    OwlLimitError,
    OwlParseError,
    _LinearSinkParser,
    decode_text,
    parse_rdf,
)
from tests.owl.hostile import (
    counting_view,
    diff_output_bytes,
    exponential_blank_nodes,
    long_turtle_string,
    long_turtle_string_value,
    shared_list,
)

E = "http://e.org/#"


def _diff_cost(data: bytes) -> tuple[int, int, int]:
    """(diff output bytes, triples read while diffing, triples) of a first revision of ``data``."""
    graph = parse_rdf(data, format="turtle", source="hostile.ttl")
    view = counting_view(graph)
    diff = graph_diff(None, view)
    assert diff.added_count == len(graph)  # nothing lost on the way
    return diff_output_bytes(diff), view.reads, len(graph)


# ---- 1. exponential blank-node rendering ----------------------------------------------------


def test_the_issues_exponential_blank_node_file_renders_in_output_linear_in_its_size():
    data = exponential_blank_nodes(24)
    assert len(data) == 707  # the issue's file, byte for byte
    out, reads, triples = _diff_cost(data)
    # inlining each reference doubled the text per level: 300 MB here, MemoryError at 26 levels
    assert out < 20 * len(data)
    assert reads < 20 * triples
    bigger, bigger_reads, bigger_triples = _diff_cost(exponential_blank_nodes(48))
    assert bigger < 2.2 * out and bigger_reads < 2.2 * reads


def test_a_blank_node_reached_twice_is_one_statement_that_the_others_name():
    graph = parse_rdf(exponential_blank_nodes(3), format="turtle")
    statements = graph_statements(graph)
    shared = [s for key, group in statements.items() if key.startswith("shared ") for s in group]
    assert len(shared) == 3  # b1, b2, b3 are each reached twice; b0 once (from :root)
    root = next(s for key, group in statements.items() if key.startswith(f"<{E}root>") for s in group)
    label = root.text.split("[l ", 1)[1].split(";", 1)[0]
    assert label.startswith("_:b") and f"{label} = [l _:b" in "\n".join(s.text for s in shared)
    # each triple is carried by exactly one statement
    lines = [line for group in statements.values() for s in group for line in s.triples]
    assert len(lines) == len(set(lines)) == len(graph)


def test_shared_blank_nodes_diff_by_content_not_by_parse():
    data = exponential_blank_nodes(10)
    assert graph_diff(parse_rdf(data, format="turtle"), parse_rdf(data, format="turtle")).is_empty
    changed = data.replace(b'"leaf"', b'"other leaf"')
    diff = graph_diff(parse_rdf(data, format="turtle"), parse_rdf(changed, format="turtle"))
    # the leaf changed, so every node above it has new content: :root's statement (with b0) and the
    # 10 shared nodes b1..b10, which is every triple
    assert len(diff.added) == len(diff.removed) == 11
    assert diff.added_count == diff.removed_count == 22
    assert rdflib.Graph().parse(data=diff.added_ntriples, format="nt")


# ---- 2. quadratic Turtle long strings -----------------------------------------------------


class _Piece(str):
    """A slice of the text being parsed: counts the characters copied when it is appended with +."""

    copied = 0

    def __radd__(self, other: str) -> str:
        _Piece.copied += len(other) + len(self)
        return str.__add__(other, self)


class _Text(str):
    def __getitem__(self, key):  # type: ignore[override]
        return _Piece(str.__getitem__(self, key))


def _copied_by(function) -> int:
    _Piece.copied = 0
    function()
    return _Piece.copied


def test_the_copy_counter_sees_quadratic_appending():
    # the instrument of the next test: appending slice after slice (what rdflib's strconst does with
    # `ustr += argstr[j:i]`) copies the whole value each time
    text = _Text("line\n" * 2000)

    def naive() -> None:
        value = ""
        for start in range(0, len(text), 5):
            value += text[start : start + 5]
        assert value == text

    assert _copied_by(naive) > 100 * len(text)


def test_a_long_string_of_short_lines_is_read_with_linear_copying():
    body = "a short line\n" * 20_000
    text = _Text(body + '""" .\n')
    parser = _LinearSinkParser(RDFSink(rdflib.Graph()), baseURI="http://e.org/", turtle=True)
    result: list[tuple[int, str]] = []
    copied = _copied_by(lambda: result.append(parser.strconst(text, 0, '"""')))
    assert result == [(len(body) + 3, body)]
    assert copied <= 2 * len(text)  # rdflib's own strconst: about len(text) ** 2 / 26 here


def test_the_issues_450000_line_literal_parses_to_the_exact_value():
    # 4.95 MB in the issue (past the worker's timeout: a 500); the value arrives in one piece
    data = long_turtle_string(450_000)
    graph = parse_rdf(data, format="turtle", source="long.ttl")
    assert len(graph) == 1
    assert str(graph.value(rdflib.URIRef(E + "s"), rdflib.URIRef(E + "p"))) == long_turtle_string_value(450_000)


@pytest.mark.parametrize(
    "literal, value",
    [
        ('"""a "quoted" word"""', 'a "quoted" word'),
        ('"""ends with a quote\\""""', 'ends with a quote"'),
        ('"""two ""quotes"" inside"""', 'two ""quotes"" inside'),
        ("'''single ''quotes'' too'''", "single ''quotes'' too"),
        ('"""tab\\tnewline\\nunicode \\u00e9 \\U0001F600"""', "tab\tnewline\nunicode \u00e9 \U0001f600"),
        ('"""line one\r\nline two"""', "line one\r\nline two"),
        ("\"short 'one'\"", "short 'one'"),
        ('"""ends ""in quotes"""""', 'ends ""in quotes""'),
    ],
)
def test_the_linear_string_reader_reads_every_turtle_string_form(literal, value):
    graph = parse_rdf(f"<{E}s> <{E}p> {literal} .\n", format="turtle")
    assert str(graph.value(rdflib.URIRef(E + "s"), rdflib.URIRef(E + "p"))) == value


@pytest.mark.parametrize(
    "text, words, where",
    [
        (f'<{E}s> <{E}p> "no end\n', "newline found in string literal", (1, 44)),
        (f'<{E}s> <{E}p> """never\nclosed', "a string is not closed", (2, 1)),
        (f'<{E}s> <{E}p> "bad \\q escape" .', "bad escape", (1, 42)),
        (f'<{E}s> <{E}p> "cut \\u00', "unterminated string literal(3)", (1, 44)),
    ],
)
def test_string_mistakes_are_located_errors(text, words, where):
    with pytest.raises(OwlParseError) as info:
        parse_rdf(text, format="turtle", source="s.ttl")
    assert words in info.value.message and info.value.source == "s.ttl"
    assert (info.value.line, info.value.column) == where


def test_a_long_n_triples_line_is_read_in_one_piece():
    value = "a" * 1_000_000
    graph = parse_rdf(f'<{E}s> <{E}p> "{value}" .'.encode(), format="nt")  # no final newline
    assert str(graph.value(rdflib.URIRef(E + "s"), rdflib.URIRef(E + "p"))) == value


def test_a_long_rdfxml_literal_reaches_rdflib_in_64k_pieces(monkeypatch):
    # rdflib accumulates a literal with `data += chunk`: per-line chunks made 80k lines cost 0.35 s
    # and a few MB of lines minutes; buffered character data bounds the chunks
    calls = []
    original = RDFXMLHandler.characters
    monkeypatch.setattr(RDFXMLHandler, "characters", lambda self, content: (calls.append(1), original(self, content)))
    body = "a line of a long rdfs:comment\n" * 100_000
    text = (
        '<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" '
        'xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#">'
        '<rdf:Description rdf:about="http://example.org/x"><rdfs:comment>'
        + body
        + "</rdfs:comment></rdf:Description></rdf:RDF>"
    )
    graph = parse_rdf(text)
    assert len(str(graph.value(rdflib.URIRef("http://example.org/x"), rdflib.RDFS.comment))) == len(body)
    assert len(calls) <= len(body) // (1 << 16) + 4  # not one per line (100,000)


# ---- 3. a list shared by many subjects ----------------------------------------------------


def test_the_issues_shared_list_is_rendered_once():
    data = shared_list(1000, 1000)
    assert 19_000 < len(data) < 22_000  # the issue's 20 KB
    out, reads, triples = _diff_cost(data)
    # rebuilt per subject: 2 million list triples and a million-item text (47.5 s on the server)
    assert out < 20 * len(data)
    assert reads < 20 * triples
    bigger, bigger_reads, _ = _diff_cost(shared_list(2000, 2000))
    assert bigger < 2.2 * out and bigger_reads < 2.2 * reads


def test_subjects_of_a_shared_list_name_it_and_the_list_is_shown_once():
    diff = graph_diff(None, parse_rdf(shared_list(3, 4), format="turtle"))
    lists = [line for line in diff.added if " = (" in line]
    assert len(lists) == 1 and lists[0].endswith(" = (i i i i)")
    label = lists[0].split(" = ", 1)[0]
    assert sorted(line for line in diff.added if line not in lists) == [f"s{n} p {label}" for n in range(3)]
    assert diff.added_count == 3 + 2 * 4


# ---- limits ---------------------------------------------------------------------------------


def _triples(n: int, fmt: str) -> str:
    graph = rdflib.Graph()
    for i in range(n):
        graph.add((rdflib.URIRef(f"{E}s{i}"), rdflib.URIRef(E + "p"), rdflib.Literal(i)))
    return graph.serialize(format={"xml": "xml"}.get(fmt, fmt))


@pytest.mark.parametrize("fmt", ["xml", "turtle", "nt", "json-ld"])
def test_more_triples_than_the_limit_is_a_limit_error_naming_limit_and_size(fmt):
    text = _triples(101, fmt)
    assert len(parse_rdf(text, format=fmt, max_triples=101)) == 101
    with pytest.raises(OwlLimitError) as info:
        parse_rdf(text, format=fmt, source=f"many.{fmt}", max_triples=100)
    error = info.value
    assert error.limit == "max_triples" and error.input_bytes == len(text.encode())
    assert "more than 100 triples" in error.message and f"({len(text.encode()):,} bytes)" in error.message
    assert error.source == f"many.{fmt}"


def test_the_default_triple_limit_is_half_a_million_and_the_graph_stays_usable():
    assert DEFAULT_MAX_TRIPLES == 500_000
    graph = parse_rdf(_triples(3, "turtle"), format="turtle", max_triples=3)
    graph.add((rdflib.URIRef(E + "x"), rdflib.URIRef(E + "p"), rdflib.URIRef(E + "y")))  # the limit guards the parse
    assert len(graph) == 4


def test_entity_expansion_beyond_the_budget_is_a_limit_error_that_stops_early():
    head = (
        '<?xml version="1.0"?><!DOCTYPE rdf:RDF [<!ENTITY e "' + "e" * 500 + '">]>\n'
        '<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" '
        'xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#">'
        '<rdf:Description rdf:about="http://example.org/x"><rdfs:comment>'
    )
    text = head + "&e;" * 4000 + "</rdfs:comment></rdf:Description></rdf:RDF>"
    with pytest.raises(OwlLimitError) as info:
        parse_rdf(text, source="attack.owl")
    error = info.value
    assert error.limit == "entity expansion" and error.input_bytes == len(text)
    assert "beyond 65,536 characters" in error.message and f"{len(text):,} bytes" in error.message
    # it stopped at the reference that crossed the budget, long before the document's end
    assert error.line == 2 and error.column is not None and error.column < len(text.splitlines()[1]) // 2


def test_the_upload_limit_and_deep_nesting_are_limit_errors_too():
    with pytest.raises(OwlLimitError) as info:
        parse_rdf(_triples(3, "turtle"), max_bytes=10, source="big.ttl")
    assert info.value.limit == "max_bytes" and "upload limit is 10 bytes" in info.value.message
    deep = "@prefix k: <http://e.org/k#> .\nk:a k:p " + "[ k:p " * 5000 + "k:b" + " ]" * 5000 + " ."
    with pytest.raises(OwlLimitError) as info:
        parse_rdf(deep, format="turtle", source="deep.ttl")
    assert info.value.limit == "nesting depth" and f"({len(deep):,} bytes)" in info.value.message


def test_limit_errors_survive_pickling_with_their_fields():
    error = OwlLimitError("too many", limit="max_triples", input_bytes=123, source="a.ttl", line=2, column=3)
    again = pickle.loads(pickle.dumps(error))
    assert type(again) is OwlLimitError and str(again) == str(error) == "a.ttl:2:3: too many"
    assert (again.limit, again.input_bytes) == ("max_triples", 123)


# ---- N-Triples errors: located in the same pass, nothing printed ------------------------------


@pytest.mark.slow
def test_an_n_triples_error_on_the_last_of_200000_lines_is_located_without_printing(capfd):
    lines = [f'<{E}s{i}> <{E}p> "{i}" .\n' for i in range(199_999)]
    data = ("".join(lines) + f"<{E}broken> <{E}p> .\n").encode()
    with pytest.raises(OwlParseError) as info:
        parse_rdf(data, format="nt", source="big.nt")
    assert (info.value.line, info.value.source) == (200_000, "big.nt")
    assert "malformed N-Triples" in info.value.message
    out, err = capfd.readouterr()
    assert out == "" and err == ""  # rdflib's DummySink printed all 199,999 triples


def test_n_triples_errors_name_line_and_what_was_wrong_in_short():
    text = f'<{E}a> <{E}p> "x" .\n\n# a comment\r\n<{E}b> <{E}p> "{"y" * 500}" garbage .\n'
    with pytest.raises(OwlParseError) as info:
        parse_rdf(text, format="nt", source="x.nt")
    assert (info.value.line, info.value.column) == (4, 1)
    assert "at  garbage ." in info.value.message and len(info.value.message) < 300


# ---- encodings ------------------------------------------------------------------------------

TURTLE_TEXT = f'<{E}s> <{E}p> "caf\u00e9 \U0001f600" .\n'
XML_TEXT = (
    '<?xml version="1.0" encoding="UTF-16"?>\n'
    '<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" '
    'xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#">'
    '<rdf:Description rdf:about="http://e.org/#s"><rdfs:label>caf\u00e9 \U0001f600</rdfs:label>'
    "</rdf:Description></rdf:RDF>\n"
)


@pytest.mark.parametrize("codec", ["utf-16", "utf-16-le-bom", "utf-16-be-bom", "utf-32", "utf-8-sig"])
@pytest.mark.parametrize("text", [TURTLE_TEXT, XML_TEXT], ids=["turtle", "xml"])
def test_text_with_a_byte_order_mark_is_read_whatever_its_encoding(codec, text):
    if codec.endswith("-bom"):
        name = codec.removesuffix("-bom")
        data = ("\ufeff" + text).encode(name)
    else:
        data = text.encode(codec)
    graph = parse_rdf(data, source="cafe.owl")  # format guessed from the decoded content
    assert [str(o) for o in graph.objects(rdflib.URIRef(E + "s"), None)] == ["caf\u00e9 \U0001f600"]
    assert decode_text(data)[0].lstrip("\ufeff") == text


def test_text_that_is_not_utf8_is_refused_naming_the_file_line_and_byte():
    data = TURTLE_TEXT.encode("utf-8") + f'<{E}t> <{E}p> "caf\u00e9" .\n'.encode("latin-1")
    with pytest.raises(OwlParseError) as info:
        parse_rdf(data, source="latin.ttl")
    error = info.value
    assert error.source == "latin.ttl" and (error.line, error.column) == (2, 41)
    assert "byte 0xe9 is not UTF-8" in error.message and "<string>" not in str(error)
    with pytest.raises(OwlParseError) as info:
        decode_text(data, source="latin.ttl")
    assert str(info.value).startswith("latin.ttl:2:41: ")


def test_a_broken_utf16_file_says_so():
    data = "\ufeff".encode("utf-16-le") + TURTLE_TEXT.encode("utf-16-le")[:-1]  # an odd number of bytes
    with pytest.raises(OwlParseError) as info:
        parse_rdf(data, source="half.ttl")
    assert "UTF-16 byte-order mark" in info.value.message and info.value.source == "half.ttl"


def test_an_unnamed_document_is_never_called_string():
    with pytest.raises(OwlParseError) as info:
        parse_rdf("@prefix : <http://e.org/#> .\n:a :b", format="turtle")
    assert "<string>" not in str(info.value)
