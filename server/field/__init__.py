"""Field design: design elements (``validation``, also of painting requests) and
the field preview (``views``), ``openapi``."""
