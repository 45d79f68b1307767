"""The knowledge base: versioned OWL documents of five kinds, their revisions, roles and discussions."""
