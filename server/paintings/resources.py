"""The JSON form of a painting job, and the answer to a request that started one."""

from __future__ import annotations

from flask import jsonify, url_for

from ..http import iso
from .design import public_design

__all__ = ["painting_resource", "accepted"]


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
        "parameters": {"image_id": job.image_id, "preset": job.preset, "style": job.style,
                       "seed": job.seed, "max_size": job.max_size, "ordering": job.ordering,
                       "lighting": job.lighting, **public_design(job.design)},
        "stroke_count": job.stroke_count,
        "width": job.width,
        "height": job.height,
        "attempts": job.attempts,
        "links": {"self": link("api.paintings.get_painting"),
                  "image": url_for("api.images.get_image", image_id=job.image_id),
                  "png": link("api.paintings.get_painting_png"),
                  "svg": link("api.paintings.get_painting_svg"),
                  "strokes": link("api.paintings.get_painting_strokes")},
    }


def accepted(job):
    """202 with the resource of a job just handed to the workers, and its Location."""
    response = jsonify(painting_resource(job))
    response.status_code = 202
    response.headers["Location"] = url_for("api.paintings.get_painting", painting_id=job.id)
    return response
