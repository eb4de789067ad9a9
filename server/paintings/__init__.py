"""Painting jobs and their files: ``/api/v1/paintings``."""
