"""Page views, one module per idea: documents (list, view, upload, download), revisions (history,
edit, diff, revert), roles, discussions. Each view reads its input, calls one knowledge-base service
or selector, and renders."""
