"""The JSON form of a painting job, and the answer to a request that started one."""

from __future__ import annotations

from flask import jsonify, url_for

from ..http import iso
from .design import public_design
from .stored import LAYERED, stored_painting

__all__ = ["painting_resource", "accepted"]


def _parameters(job):
    """What the job paints with: painter, params, preset (and, for the layered painter,
    ``style``, the same as ``params``); ``ordering`` and ``lighting`` are null for a
    painter that does not take them."""
    from painter.painters.registry import available_painters

    stored = stored_painting(job)
    spec = available_painters().get(stored.painter)
    options = spec.options if spec is not None else {"ordering", "lighting"}
    return {"image_id": job.image_id, "painter": stored.painter, "params": stored.params,
            "preset": stored.preset,
            "style": stored.params if stored.painter == LAYERED else None,
            "seed": job.seed, "max_size": job.max_size,
            "ordering": job.ordering if "ordering" in options else None,
            "lighting": job.lighting if "lighting" in options else None,
            **public_design(job.design)}


def _replayable(job):
    from painter.painters.registry import available_painters

    spec = available_painters().get(stored_painting(job).painter)
    return bool(spec is not None and spec.replayable)


def painting_resource(job):
    def link(endpoint):
        return url_for(endpoint, painting_id=job.id)

    error = None
    if job.error_code:
        error = {"code": job.error_code, "message": job.error_message or ""}
    return {
        "id": job.id,
        "status": job.status,
        "progress": round(float(job.progress), 4),
        "stage": job.stage,
        "error": error,
        "created_at": iso(job.created_at),
        "started_at": iso(job.started_at),
        "finished_at": iso(job.finished_at),
        "timings": job.timings,
        "parameters": _parameters(job),
        "stroke_count": job.stroke_count,
        "width": job.width,
        "height": job.height,
        "attempts": job.attempts,
        "replayable": _replayable(job),
        "links": {"self": link("api.paintings.get_painting"),
                  "image": url_for("api.images.get_image", image_id=job.image_id),
                  "png": link("api.paintings.get_painting_png"),
                  "svg": link("api.paintings.get_painting_svg"),
                  "strokes": link("api.paintings.get_painting_strokes"),
                  "export": link("api.paintings.get_painting_export"),
                  "timelapse_webp": url_for("api.paintings.get_painting_timelapse",
                                            painting_id=job.id, fmt="webp"),
                  "timelapse_mp4": url_for("api.paintings.get_painting_timelapse",
                                           painting_id=job.id, fmt="mp4")},
    }


def accepted(job):
    """202 with the resource of a job just handed to the workers, and its Location."""
    response = jsonify(painting_resource(job))
    response.status_code = 202
    response.headers["Location"] = url_for("api.paintings.get_painting", painting_id=job.id)
    return response
