"""Uploaded photos: ``/api/v1/images``."""
