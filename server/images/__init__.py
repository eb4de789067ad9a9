"""Uploaded photos: ``/api/v1/images`` (``views``), their pixels for the engine
(``service``), ``openapi``."""
