"""The one cached parse (``planner.owl.cache``) and its users: each content is parsed once per
process, keyed by bytes + format + base IRI, bounded, thread-safe; the planner's sources go
through it and so through the safe parser (no fallback to plain rdflib)."""

from __future__ import annotations

import threading

import pytest
import rdflib

from planner.deliberation.errors import KnowledgeSourceError
from planner.deliberation.sources import GraphCache, Source, parse_rdf_document
from planner.owl import cache as cache_module
from planner.owl.cache import GraphLru, parse_cached
from planner.owl.parsing import OwlLimitError, OwlParseError

E = "http://e.org/#"
TURTLE = f"<{E}a> <{E}p> <{E}b> .\n<{E}a> <{E}p> <rel> .\n".encode()
BILLION_LAUGHS = b"""<?xml version="1.0"?>
<!DOCTYPE rdf:RDF [
 <!ENTITY lol "lol">
 <!ENTITY lol1 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
 <!ENTITY lol2 "&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;">
]>
<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"><rdf:Description rdf:about="&lol2;"/></rdf:RDF>
"""


@pytest.fixture
def parses(monkeypatch):
    """The documents the safe parser was actually asked to parse."""
    seen: list[bytes] = []
    real = cache_module.parse_rdf

    def counting(data, **kwargs):
        seen.append(data)
        return real(data, **kwargs)

    monkeypatch.setattr(cache_module, "parse_rdf", counting)
    return seen


def test_the_same_bytes_are_parsed_once_and_the_graph_is_shared(parses):
    lru = GraphLru()
    first = lru.get(TURTLE, format="turtle", source_name="a.ttl")
    again = lru.get(bytes(TURTLE), format="ttl", source_name="another name.ttl")  # alias, other name
    assert again is first and len(parses) == 1 and (lru.hits, lru.misses) == (1, 1)


def test_format_and_base_iri_are_part_of_the_key(parses):
    lru = GraphLru()
    one = lru.get(TURTLE, format="turtle", base_iri="http://kb.example/one")
    two = lru.get(TURTLE, format="turtle", base_iri="http://kb.example/two")
    assert one is not two and len(parses) == 2
    assert (rdflib.URIRef(E + "a"), rdflib.URIRef(E + "p"), rdflib.URIRef("http://kb.example/rel")) in one
    assert (rdflib.URIRef(E + "a"), rdflib.URIRef(E + "p"), rdflib.URIRef("http://kb.example/rel")) in two
    nt = lru.get(TURTLE.replace(b"<rel>", b"<http://e.org/#c>"), format="nt")
    assert lru.get(TURTLE.replace(b"<rel>", b"<http://e.org/#c>"), format="turtle") is not nt


def test_a_guessed_format_uses_the_name_as_a_file_name(parses):
    lru = GraphLru()
    graph = lru.get(TURTLE.replace(b"<rel>", b"<http://e.org/#c>"), source_name="doc.nt")
    assert len(graph) == 2
    assert lru.get(TURTLE.replace(b"<rel>", b"<http://e.org/#c>"), format="nt") is graph


def test_the_cache_is_bounded_by_graphs_and_by_triples_least_recently_used_first_out():
    lru = GraphLru(max_graphs=2, max_triples=5)
    docs = [f"<{E}s{i}> <{E}p> <{E}o> .\n".encode() for i in range(3)]
    first = lru.get(docs[0], format="nt")
    lru.get(docs[1], format="nt")
    assert lru.get(docs[0], format="nt") is first  # now most recently used
    lru.get(docs[2], format="nt")  # evicts docs[1]
    assert len(lru) == 2 and lru.get(docs[0], format="nt") is first
    big = "".join(f"<{E}s{i}> <{E}p> <{E}o> .\n" for i in range(4)).encode()
    lru.get(big, format="nt")  # 4 triples: only one other 1-triple graph still fits in 5
    assert len(lru) == 2
    huge = "".join(f"<{E}s{i}> <{E}p> <{E}o> .\n" for i in range(6)).encode()
    assert len(lru.get(huge, format="nt")) == 6 and len(lru) == 2  # larger than the cache: served, not kept


def test_failures_are_not_cached_and_name_the_source(parses):
    lru = GraphLru()
    for _ in range(2):
        with pytest.raises(OwlParseError) as info:
            lru.get(b"<a> <b> .", format="nt", source_name="broken.nt")
        assert str(info.value).startswith("broken.nt:1:1: malformed N-Triples")
    assert len(parses) == 2 and len(lru) == 0


def test_a_lower_triple_limit_refuses_a_graph_cached_under_the_default():
    lru = GraphLru()
    lru.get(TURTLE, format="turtle")
    with pytest.raises(OwlLimitError) as info:
        lru.get(TURTLE, format="turtle", source_name="kb@3", max_triples=1)
    assert info.value.limit == "max_triples" and info.value.source == "kb@3" and "2 triples" in info.value.message


def test_concurrent_requests_for_one_document_parse_it_once(parses):
    lru = GraphLru()
    data = "".join(f"<{E}s{i}> <{E}p> <{E}o> .\n" for i in range(3000)).encode()
    results: list[rdflib.Graph] = []
    start = threading.Barrier(8)

    def read() -> None:
        start.wait()
        results.append(lru.get(data, format="nt"))

    threads = [threading.Thread(target=read) for _ in range(8)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert len(results) == 8 and all(graph is results[0] for graph in results)
    assert len(parses) == 1


def test_parse_cached_is_the_process_wide_cache():
    data = f"<{E}process> <{E}p> <{E}wide> .\n".encode()
    assert parse_cached(data, format="nt", source_name="x.nt") is parse_cached(data, format="nt")


# ---- the planner's sources ----------------------------------------------------------------


def test_planner_sources_use_the_safe_parser_and_are_refused_with_their_name():
    with pytest.raises(KnowledgeSourceError) as info:
        parse_rdf_document(Source("billion-laughs.owl", BILLION_LAUGHS))
    assert str(info.value).startswith("billion-laughs.owl:4:") and "nested entities" in str(info.value)


def test_planner_sources_share_the_sites_cache_and_honour_a_base_iri():
    data = f"<{E}shared> <{E}p> <rel> .\n".encode()
    site = parse_cached(data, format="turtle", base_iri="http://kb.example/doc", source_name="doc@1")
    source = Source("doc@1", data, "turtle", base_iri="http://kb.example/doc")
    assert GraphCache().graph(source) is site
    assert Source("doc@1", data, "turtle").digest != source.digest  # another base: another graph


def test_source_formats_are_guessed_by_the_one_format_table():
    turtle_in_owl = f"@prefix : <{E}> .\n:a :p :b .\n".encode()
    assert len(parse_rdf_document(Source("fixtures/plan.owl", turtle_in_owl))) == 1
    jsonld = f'{{"@id": "{E}a", "{E}p": {{"@id": "{E}b"}}}}'.encode()
    assert len(parse_rdf_document(Source("map.jsonld", jsonld))) == 1
