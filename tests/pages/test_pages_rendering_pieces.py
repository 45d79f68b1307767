"""Pure pieces of the pages: download-format negotiation, source highlighting, display filters."""

from __future__ import annotations

import pytest
from django.core.cache import cache
from django.test import override_settings

from roboearth_web.pages.download_formats import UnknownFormatError, format_from_accept, requested_format
from roboearth_web.pages.source_highlighting import source_highlight
from roboearth_web.pages.templatetags.knowledge_display import local_name, unified_diff_html


class TestDownloadNegotiation:
    def test_query_parameter_wins_over_accept(self):
        assert requested_format(query_value="ttl", accept="application/rdf+xml") == "turtle"

    @pytest.mark.parametrize(
        "value, name",
        [
            ("xml", "xml"),
            ("rdfxml", "xml"),
            ("owl", "xml"),
            ("turtle", "turtle"),
            ("TTL", "turtle"),
            ("nt", "nt"),
            ("n-triples", "nt"),
            ("json-ld", "json-ld"),
            ("jsonld", "json-ld"),
        ],
    )
    def test_query_aliases(self, value, name):
        assert requested_format(query_value=value, accept=None) == name

    def test_accept_ranked_by_quality(self):
        header = "application/rdf+xml;q=0.5, text/turtle;q=0.9, application/ld+json;q=0.1"
        assert format_from_accept(header) == "turtle"

    def test_browser_accept_means_source_as_uploaded(self):
        header = "text/html,application/xhtml+xml,application/xml;q=0.9,*/*;q=0.8"
        assert format_from_accept(header) is None

    def test_rdf_type_before_wildcard_is_served(self):
        assert format_from_accept("application/n-triples, */*;q=0.1") == "nt"

    def test_unservable_accept_is_an_error_naming_the_offer(self):
        with pytest.raises(UnknownFormatError) as caught:
            format_from_accept("image/png")
        assert "text/turtle" in str(caught.value)

    def test_unknown_query_value_is_an_error(self):
        with pytest.raises(UnknownFormatError):
            requested_format(query_value="rdf-star-please", accept=None)


TURTLE = """@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .

<http://example.org/kb/cup.owl> a owl:Ontology .
<http://example.org/kb/cup.owl#Cup> a owl:Class ; rdfs:label "cup"@en .
"""


class TestSourceHighlighting:
    def test_turtle_is_coloured_and_escaped(self):
        shown = source_highlight(TURTLE, "turtle")
        assert shown.highlighted
        assert '<span class="' in shown.html
        assert "&lt;http://example.org/kb/cup.owl#Cup&gt;" in shown.html
        assert shown.line_count == 5

    def test_line_anchors_match_source_lines(self):
        shown = source_highlight(TURTLE, "turtle")
        assert 'id="L-5"' in shown.html and 'id="L-6"' not in shown.html

    def test_knowrob_is_highlighted_once_then_served_from_the_cache(self, knowrob_source, monkeypatch):
        """Timing lives in bench/load.py; here the work is counted: the second request colours nothing."""
        from roboearth_web.pages import source_highlighting

        coloured = []
        real = source_highlighting._pygments_html
        monkeypatch.setattr(
            source_highlighting, "_pygments_html", lambda text, lexer: coloured.append(lexer) or real(text, lexer)
        )
        cache.clear()
        source = knowrob_source + "<!-- not shown before -->\n"
        first = source_highlight(source, "xml")
        second = source_highlight(source, "xml")
        assert coloured == [source_highlighting.XmlLexer]
        assert first == second and first.highlighted
        assert first.line_count == source.count("\n")
        assert source_highlight(source + " ", "xml").highlighted and len(coloured) == 2  # other text: coloured

    @override_settings(KB_HIGHLIGHT_MAX_BYTES=1000)
    def test_large_sources_fall_back_to_numbered_plain_text(self, knowrob_source):
        source = knowrob_source
        shown = source_highlight(source, "xml")
        assert not shown.highlighted
        assert f'id="L-{shown.line_count}"' in shown.html
        assert "&lt;owl:Ontology" in shown.html
        assert "<owl:Ontology" not in shown.html

    def test_unknown_format_is_plain_text(self):
        shown = source_highlight("<script>alert(1)</script>", "trig")
        assert not shown.highlighted
        assert "<script>" not in shown.html


class TestDisplayFilters:
    @pytest.mark.parametrize(
        "iri, name",
        [
            ("http://ias.cs.tum.edu/kb/knowrob.owl#Drink", "Drink"),
            ("http://roboearth-deliberation.org/kb/paper-world.owl#door1", "door1"),
            ("http://example.org/robots/amigo/", "amigo"),
            ("urn:isbn:0451450523", "0451450523"),
            ("", ""),
        ],
    )
    def test_local_name(self, iri, name):
        assert local_name(iri) == name

    def test_unified_diff_lines_are_classified_and_escaped(self):
        diff = "--- a\n+++ b\n@@ -1 +1 @@\n-<owl:Class/>\n+<owl:Thing/>\n context"
        html = unified_diff_html(diff)
        assert '<span class="del">-&lt;owl:Class/&gt;</span>' in html
        assert '<span class="add">+&lt;owl:Thing/&gt;</span>' in html
        assert '<span class="hunk">' in html and '<span class="file">--- a</span>' in html


def test_static_pygments_stylesheet_matches_the_installed_pygments():
    """static/css/pygments.css is generated; regenerate it (see its first line) after a Pygments upgrade."""
    from pathlib import Path

    from roboearth_web.pages.source_highlighting import pygments_stylesheet

    stylesheet = Path(__file__).resolve().parents[2] / "static" / "css" / "pygments.css"
    assert stylesheet.read_text(encoding="utf-8") == pygments_stylesheet()
