"""Segmentations of an image, region styles and their style-map previews:
``views``, ``service`` (storage, making region maps), ``validation``, ``openapi``."""
