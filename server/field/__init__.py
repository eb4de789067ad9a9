"""Field design: design elements and the field preview."""
