"""Safe parsing: real KnowRob/RoboEarth files parse exactly as rdflib parses them, hostile XML is
refused quickly with a message naming the trick, and every parse error names line and column."""

from __future__ import annotations

from pathlib import Path

import pytest
import rdflib
from rdflib.compare import isomorphic

from planner.owl.parsing import OwlParseError, parse_rdf

RDF_HEAD = (
    '<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" '
    'xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#">'
)

BILLION_LAUGHS = (
    """<?xml version="1.0"?>
<!DOCTYPE rdf:RDF [
 <!ENTITY lol "lol">
 <!ENTITY lol1 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
 <!ENTITY lol2 "&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;">
 <!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">
 <!ENTITY lol4 "&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;">
 <!ENTITY lol5 "&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;">
 <!ENTITY lol6 "&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;">
 <!ENTITY lol7 "&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;">
 <!ENTITY lol8 "&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;">
 <!ENTITY lol9 "&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;">
]>
"""
    + RDF_HEAD
    + """<rdf:Description rdf:about="http://example.org/x"><rdfs:label>&lol9;</rdfs:label>
</rdf:Description></rdf:RDF>
"""
)

# A few hundred bytes whose nested entities expand quadratically under rdflib alone (measured:
# ~13 s of CPU and a 2.4 MB literal for a 579-byte variant).
QUADRATIC_NESTED = (
    """<?xml version="1.0"?>
<!DOCTYPE rdf:RDF [
 <!ENTITY a "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa">
 <!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">
 <!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;">
]>
"""
    + RDF_HEAD
    + """<rdf:Description rdf:about="http://example.org/x">
<rdfs:comment>&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;</rdfs:comment>
</rdf:Description></rdf:RDF>
"""
)

# The classic quadratic blowup: one long flat entity referenced many times.
QUADRATIC_FLAT = (
    """<?xml version="1.0"?>
<!DOCTYPE rdf:RDF [<!ENTITY x \""""
    + "x" * 60000
    + """\">]>
"""
    + RDF_HEAD
    + """<rdf:Description rdf:about="http://example.org/x"><rdfs:comment>"""
    + "&x;" * 20000
    + "</rdfs:comment></rdf:Description></rdf:RDF>\n"
)

EXTERNAL_ENTITY = (
    """<?xml version="1.0"?>
<!DOCTYPE rdf:RDF [<!ENTITY secret SYSTEM "file:///etc/passwd">]>
"""
    + RDF_HEAD
    + """<rdf:Description rdf:about="http://example.org/x"><rdfs:label>&secret;</rdfs:label>
</rdf:Description></rdf:RDF>
"""
)

EXTERNAL_DTD = (
    """<?xml version="1.0"?>
<!DOCTYPE rdf:RDF SYSTEM "http://attacker.example/evil.dtd">
"""
    + RDF_HEAD
    + """<rdf:Description rdf:about="http://example.org/x"/></rdf:RDF>
"""
)

PARAMETER_ENTITY = (
    """<?xml version="1.0"?>
<!DOCTYPE rdf:RDF [
 <!ENTITY % remote SYSTEM "file:///etc/passwd">
 %remote;
]>
"""
    + RDF_HEAD
    + """<rdf:Description rdf:about="http://example.org/x"/></rdf:RDF>
"""
)

INTERNAL_PARAMETER_ENTITY = (
    """<?xml version="1.0"?>
<!DOCTYPE rdf:RDF [
 <!ENTITY % p "<!ENTITY owl 'http://www.w3.org/2002/07/owl#'>">
 %p;
]>
"""
    + RDF_HEAD
    + """<rdf:Description rdf:about="&owl;x"/></rdf:RDF>
"""
)

KNOWROB_STYLE = """<?xml version="1.0"?>
<!DOCTYPE rdf:RDF [
    <!ENTITY owl "http://www.w3.org/2002/07/owl#" >
    <!ENTITY knowrob "http://ias.cs.tum.edu/kb/knowrob.owl#" >
    <!ENTITY rdfs "http://www.w3.org/2000/01/rdf-schema#" >
]>
<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" xmlns:owl="http://www.w3.org/2002/07/owl#"
     xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#" xml:base="http://ias.cs.tum.edu/kb/knowrob.owl">
    <owl:Class rdf:about="&knowrob;Cup">
        <rdfs:subClassOf rdf:resource="&knowrob;Container"/>
        <rdfs:label>&knowrob;Cup</rdfs:label>
    </owl:Class>
</rdf:RDF>
"""


def _refusal(text: str) -> OwlParseError:
    with pytest.raises(OwlParseError) as info:
        parse_rdf(text, source="attack.owl")
    return info.value


@pytest.mark.parametrize(
    ("attack", "words"),
    [
        (BILLION_LAUGHS, "nested entities"),
        (QUADRATIC_NESTED, "nested entities"),
        (QUADRATIC_FLAT, "quadratic blowup"),
        (EXTERNAL_ENTITY, "external entities are never read"),
        (EXTERNAL_DTD, "external DTDs are never fetched"),
        (PARAMETER_ENTITY, "parameter entity %remote;"),
        (INTERNAL_PARAMETER_ENTITY, "parameter entity %p;"),
    ],
    ids=[
        "billion-laughs",
        "quadratic-nested",
        "quadratic-flat",
        "external-entity",
        "external-dtd",
        "parameter-entity",
        "internal-parameter-entity",
    ],
)
def test_hostile_xml_is_refused_in_its_doctype_with_a_clear_message(attack, words):
    # refused where the trick is declared, before a single entity is expanded (bench/owl_limits.py
    # prints the CPU time: well under a millisecond each)
    error = _refusal(attack)
    assert words in error.message
    assert error.message.startswith("unsafe XML refused")
    assert error.source == "attack.owl" and error.line is not None and error.line <= 5
    assert error.line < attack.count("\n", 0, attack.index("<rdf:Description")) + 1


def test_small_hostile_files_are_only_a_few_hundred_bytes():
    # the brief's threat model: tiny files that used to cost seconds to hours
    assert len(BILLION_LAUGHS) < 1200 and len(QUADRATIC_NESTED) < 700


def test_external_entity_content_never_reaches_the_graph(tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("TOP-SECRET-CONTENT")
    text = EXTERNAL_ENTITY.replace("file:///etc/passwd", secret.as_uri())
    with pytest.raises(OwlParseError) as info:
        parse_rdf(text)
    assert "TOP-SECRET" not in str(info.value)


def test_flat_entity_references_beyond_the_expansion_budget_are_refused():
    dtd = '<?xml version="1.0"?><!DOCTYPE rdf:RDF [<!ENTITY e "' + "e" * 500 + '">]>\n'
    text = (
        dtd
        + RDF_HEAD
        + '<rdf:Description rdf:about="http://example.org/x"><rdfs:comment>'
        + "&e;" * 4000
        + "</rdfs:comment></rdf:Description></rdf:RDF>"
    )
    error = _refusal(text)
    assert "expand the document beyond" in error.message
    # stopped at the reference that crossed the budget, not at the end of the document
    assert error.line == 2 and error.column is not None and error.column < len(text.splitlines()[1]) // 2


def test_knowrob_style_internal_entities_are_expanded():
    graph = parse_rdf(KNOWROB_STYLE, source="knowrob-excerpt.owl")
    cup = rdflib.URIRef("http://ias.cs.tum.edu/kb/knowrob.owl#Cup")
    assert (cup, rdflib.RDFS.subClassOf, rdflib.URIRef("http://ias.cs.tum.edu/kb/knowrob.owl#Container")) in graph
    assert graph.value(cup, rdflib.RDFS.label) == rdflib.Literal("http://ias.cs.tum.edu/kb/knowrob.owl#Cup")


def test_entity_values_may_use_predefined_and_character_references():
    text = (
        '<?xml version="1.0"?>\n<!DOCTYPE rdf:RDF [<!ENTITY q "http://example.org/find?kind=cup&amp;n=1#">]>\n'
        + RDF_HEAD
        + '<rdf:Description rdf:about="&q;x"><rdfs:label>&#x41;&q;</rdfs:label>'
        "</rdf:Description></rdf:RDF>"
    )
    graph = parse_rdf(text)
    subject = rdflib.URIRef("http://example.org/find?kind=cup&n=1#x")
    assert graph.value(subject, rdflib.RDFS.label) == rdflib.Literal("Ahttp://example.org/find?kind=cup&n=1#")


# (the long multi-line literal that rdflib alone reads quadratically: test_owl_limits.py counts its chunks)


def test_upload_limit_is_enforced_before_parsing():
    with pytest.raises(OwlParseError) as info:
        parse_rdf(KNOWROB_STYLE, max_bytes=100, source="big.owl")
    assert "upload limit is 100 bytes" in str(info.value)


# ---- real files ---------------------------------------------------------------------------


def _corpus_files(corpus_dir: Path) -> list[Path]:
    files = sorted((corpus_dir / "owl").glob("*.owl"))
    assert len(files) == 20
    return files


def _ground(graph: rdflib.Graph) -> set:
    """The triples without blank nodes (comparing those exactly is cheap; isomorphism is not)."""
    return {t for t in graph if not any(isinstance(term, rdflib.BNode) for term in t)}


def test_every_corpus_file_parses_like_rdflib_or_is_rejected_with_its_line(corpus_dir):
    accepted, rejected = 0, {}
    for path in _corpus_files(corpus_dir):
        raw = path.read_bytes()
        try:
            reference = rdflib.Graph().parse(data=raw, format="xml", publicID="http://example.org/base")
        except Exception as exc:  # noqa: BLE001 - rdflib's own verdict is the oracle here
            with pytest.raises(OwlParseError) as info:
                parse_rdf(raw, source=path.name, base_iri="http://example.org/base")
            assert info.value.line == exc.getLineNumber()
            rejected[path.name] = info.value
            continue
        graph = parse_rdf(raw, source=path.name, base_iri="http://example.org/base")
        assert len(graph) == len(reference), path.name
        assert _ground(graph) == _ground(reference), path.name
        accepted += 1
    assert accepted == 18
    cabinet = rejected["flavoi_roboearth__re_ontology_owl_cabinet_model.owl"]
    assert (cabinet.line, cabinet.column) == (38, 7)
    assert "expected </roboearth:roboearthObjID>" in cabinet.message and "line 37" in cabinet.message
    exploration = rejected["knowrob_knowrob__knowrob_actions_owl_exploration-recipe.owl"]
    assert exploration.line == 715 and "<!-annotation" in exploration.message
    assert str(exploration).startswith("knowrob_knowrob__knowrob_actions_owl_exploration-recipe.owl:715:8: ")


# ---- other formats and their errors -----------------------------------------------------


TURTLE = """@prefix knowrob: <http://ias.cs.tum.edu/kb/knowrob.owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
knowrob:Cup rdfs:subClassOf knowrob:Container .
knowrob:Mug rdfs:subClassOf knowrob:Cup
knowrob:Plate rdfs:subClassOf knowrob:Crockery .
"""


def test_turtle_error_names_line_column_and_what_was_expected():
    with pytest.raises(OwlParseError) as info:
        parse_rdf(TURTLE, source="cups.ttl")
    error = info.value
    assert error.line == 5 and error.column == 1
    assert "expected '.'" in error.message
    assert str(error).startswith("cups.ttl:5:1: malformed Turtle")


def test_ntriples_error_names_the_line():
    text = (
        "<http://ias.cs.tum.edu/kb/knowrob.owl#Cup> <http://www.w3.org/2000/01/rdf-schema#subClassOf> "
        "<http://ias.cs.tum.edu/kb/knowrob.owl#Container> .\n"
        "<http://ias.cs.tum.edu/kb/knowrob.owl#Mug> <http://www.w3.org/2000/01/rdf-schema#subClassOf> .\n"
    )
    with pytest.raises(OwlParseError) as info:
        parse_rdf(text, format="nt", source="cups.nt")
    assert info.value.line == 2 and "N-Triples" in info.value.message


def test_rdfxml_structural_error_names_the_line():
    text = (
        RDF_HEAD + '\n<rdf:Description rdf:about="http://example.org/x">\n'
        '<rdfs:label rdf:ID="not an ncname">text</rdfs:label>\n</rdf:Description></rdf:RDF>'
    )
    with pytest.raises(OwlParseError) as info:
        parse_rdf(text, source="x.owl")
    assert (info.value.line, info.value.column) == (3, 1)
    assert "rdf:ID value is not a value NCName" in info.value.message


def test_json_ld_remote_context_is_refused_and_inline_context_works():
    remote = '{"@context": "https://schema.org/", "@id": "http://example.org/x", "name": "x"}'
    with pytest.raises(OwlParseError) as info:
        parse_rdf(remote, source="x.jsonld")
    assert "remote context" in info.value.message and "https://schema.org/" in info.value.message
    inline = (
        '{"@context": {"label": "http://www.w3.org/2000/01/rdf-schema#label"}, '
        '"@id": "http://example.org/x", "label": "a cup"}'
    )
    graph = parse_rdf(inline, source="x.jsonld")
    assert graph.value(rdflib.URIRef("http://example.org/x"), rdflib.RDFS.label) == rdflib.Literal("a cup")


def test_json_ld_syntax_error_names_line_and_column():
    with pytest.raises(OwlParseError) as info:
        parse_rdf('{\n  "@id": "http://example.org/x",\n  "label" "a"\n}', format="json-ld")
    assert (info.value.line, info.value.column) == (3, 11)


def test_all_four_formats_round_trip_to_the_same_graph():
    graph = parse_rdf(KNOWROB_STYLE)
    for fmt in ("xml", "turtle", "nt", "json-ld"):
        text = graph.serialize(format={"xml": "pretty-xml"}.get(fmt, fmt))
        assert isomorphic(parse_rdf(text, format=fmt), graph), fmt


def test_format_is_guessed_from_content_when_no_name_is_given():
    from planner.owl.formats import guess_format

    assert guess_format(KNOWROB_STYLE) == "xml"
    assert guess_format(TURTLE) == "turtle"
    assert guess_format("<http://a/x> <http://a/p> <http://a/y> .\n") == "nt"
    assert guess_format('{"@id": "http://a/x"}') == "json-ld"
    assert guess_format("anything", "robot.ttl") == "turtle"
    assert guess_format("<http://a/x> <http://a/p> <http://a/y> .\n", "robot.nt") == "nt"
    # .owl names an ontology, not a syntax: the content decides
    assert guess_format(TURTLE, "core.owl") == "turtle"
    assert guess_format(KNOWROB_STYLE, "knowrob.owl") == "xml"
    assert guess_format("# a comment first\n" + TURTLE, "plan.owl") == "turtle"
    assert guess_format(b"\xef\xbb\xbf" + RDF_HEAD.encode()) == "xml"


def test_truncated_rdfxml_says_which_element_is_still_open():
    truncated = KNOWROB_STYLE[: KNOWROB_STYLE.index("    </owl:Class>")]
    with pytest.raises(OwlParseError) as info:
        parse_rdf(truncated, source="knowrob-excerpt.owl")
    assert "the file ends early: expected </owl:Class> to close <owl:Class> opened at line 9" in info.value.message
    assert info.value.line == 12


def test_empty_document_is_an_error():
    with pytest.raises(OwlParseError, match="empty"):
        parse_rdf("  \n", source="empty.owl")


@pytest.mark.parametrize(
    "fmt, text",
    [
        (
            "turtle",
            "@prefix k: <http://ias.cs.tum.edu/kb/knowrob.owl#> .\nk:a k:p "
            + "[ k:p " * 5000
            + "k:b"
            + " ]" * 5000
            + " .",
        ),
        (
            "turtle",
            "@prefix k: <http://ias.cs.tum.edu/kb/knowrob.owl#> .\nk:a k:p " + "( " * 5000 + "k:b" + " )" * 5000 + " .",
        ),
        ("json-ld", '{"@id": "http://e.org/a", "http://e.org/p": ' + '{"http://e.org/p": ' * 5000 + '"v"' + "}" * 5001),
        ("json-ld", "[" * 100000 + "]" * 100000),
    ],
)
def test_deeply_nested_documents_are_refused_with_a_message_not_a_crash(fmt, text):
    # rdflib's Turtle and JSON-LD parsers (and json) recurse per level: a RecursionError escaped
    # as a 500 for a ~30 kB upload.
    with pytest.raises(OwlParseError, match="nests blank nodes, lists or objects too deeply"):
        parse_rdf(text, format=fmt, source="deep")


def test_turtle_string_without_its_closing_quote_is_a_located_error_not_a_crash():
    # at the very end of a file (no newline after it) rdflib's notation3 parser raises a bare
    # AssertionError for this (it escaped as a 500)
    text = (
        "@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .\n"
        "@prefix k: <http://ias.cs.tum.edu/kb/knowrob.owl#> .\n"
        'k:Cup rdfs:label "cup .'
    )
    with pytest.raises(OwlParseError) as info:
        parse_rdf(text, format="turtle", source="cup.ttl")
    assert "a string is not closed: expected its closing quote" in info.value.message
    assert (info.value.line, info.value.column) == (3, 19)


def test_unterminated_iri_is_located_at_the_end_where_its_bracket_was_expected():
    with pytest.raises(OwlParseError) as info:
        parse_rdf("<http://e.org/a> <http://e.org/b> <http://e.org/c .\n", format="turtle", source="a.ttl")
    assert "unterminated URI reference" in info.value.message
    assert (info.value.line, info.value.column) == (1, 52)  # was column 0, "near" the last character
