"""The presets with their styles and parameter docs, and their thumbnails painted by
the engine: ``views``, ``thumbnails``, ``openapi``."""
