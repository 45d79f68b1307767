"""Planning on the knowledge base: which robots can execute a recipe, and plan runs that turn a task,
a robot and an environment (named by OWL identifiers) into plans and a CRAM plan, recording the exact
document revisions they were made from."""
