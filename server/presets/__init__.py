"""The presets and their thumbnails: ``/api/v1/presets``."""
