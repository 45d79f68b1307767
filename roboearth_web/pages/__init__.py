"""Browser pages: knowledge base browsing and editing, planning, the dashboard."""
