"""The painting algorithms of :mod:`painter.painters.registry`, with their parameters,
schemas, defaults and presets: ``GET /api/v1/painters`` (``views``), ``openapi``.

Nothing here names a painter: a new painter of the registry is listed, documented
and paintable without an edit in the server.
"""
