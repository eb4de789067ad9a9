"""Segmentations of an image, region styles and their style-map previews."""
