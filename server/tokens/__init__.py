"""API tokens for programs: ``POST /api/v1/tokens`` (``views``, ``openapi``); owners
and token storage are :mod:`server.identity`."""
