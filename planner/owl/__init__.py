"""OWL/RDF handling for the knowledge base, with no web framework: safe parsing of uploaded
documents, the four serialisations, triple-level diffs between revisions, ontology summaries, and
resolving ``owl:imports`` to documents by ontology IRI or file name."""
