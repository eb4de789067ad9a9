"""What a stored job paints with: its painter, full parameters and preset, old rows included.

A job records ``painter`` (a name of :mod:`painter.painters.registry`) and
``params``, the painter's full parameters; for the layered painter ``style``
holds them too.  Rows written before the registry have ``params`` null (and
``painter`` 'layered', the column's server default): theirs are in the
``segmentation`` column (a painting finished from an evolution) or else in
``style``.  The worker, the painting's JSON and its style map read a job only
through :func:`stored_painting`, so old rows paint and show as they did.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["LAYERED", "StoredPainting", "stored_painting", "columns"]

#: The painter of region styles and designed fields (:func:`painter.studio.paint_designed`).
LAYERED = "layered"


@dataclass(frozen=True)
class StoredPainting:
    """``painter`` (name), ``params`` (full, as JSON) and ``preset`` (name or None)."""

    painter: str
    params: dict
    preset: str | None


def stored_painting(job):
    """The painter, parameters and preset of a job row (of any version)."""
    if job.params is not None:
        return StoredPainting(job.painter, job.params, job.preset or None)
    if job.segmentation is not None:
        return StoredPainting("segmentation", job.segmentation, None)
    return StoredPainting(LAYERED, job.style, job.preset or None)


def columns(painter, params, preset):
    """The job columns of a new painting: ``painter``, ``params``, ``preset``, ``style``.

    Parameters
    ----------
    painter : str
    params : dict
        The painter's full parameters.
    preset : str or None
        The preset they started from.
    """
    return {"painter": painter, "params": params, "preset": preset or "",
            "style": params if painter == LAYERED else {}}
