"""The REST API robots and scripts use (token authentication)."""
