"""API tokens for programs: ``POST /api/v1/tokens``."""
