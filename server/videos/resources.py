"""The JSON forms of an uploaded video and of a video painting."""

from __future__ import annotations

from flask import jsonify, url_for

from painter.video.io import CODEC_NAMES

from ..http import iso

__all__ = ["video_resource", "painting_resource", "accepted"]


def video_resource(video):
    return {"id": video.id, "width": video.width, "height": video.height,
            "frames": video.frames, "fps": round(float(video.fps), 4),
            "duration": round(video.frames / video.fps, 3),
            "url": url_for("api.videos.get_video", video_id=video.id),
            "content_url": url_for("api.videos.get_video_content", video_id=video.id),
            "frame_url": url_for("api.videos.get_video_frame", video_id=video.id, index="0")
            .replace("/0.png", "/{index}.png"),
            "created_at": iso(video.created_at)}


def painting_resource(job):
    def link(endpoint, **kw):
        return url_for(endpoint, painting_id=job.id, **kw)

    error = None
    if job.error_code:
        error = {"code": job.error_code, "message": job.error_message or ""}
    return {
        "id": job.id, "status": job.status, "progress": round(float(job.progress), 4),
        "stage": job.stage, "error": error,
        "created_at": iso(job.created_at), "started_at": iso(job.started_at),
        "finished_at": iso(job.finished_at), "attempts": job.attempts,
        "video_id": job.video_id,
        "parameters": {"preset": job.preset, "params": job.style, "keyframes": job.keyframes,
                       "options": job.options, "seed": job.seed, "max_size": job.max_size,
                       "ordering": job.ordering, "lighting": job.lighting,
                       "strokes": job.strokes},
        "width": job.width, "height": job.height, "frames": job.frames,
        "frames_done": job.frames_done, "frames_planned": job.frames_planned,
        "chunks": job.chunks, "chunks_done": job.chunks_done,
        "codec": job.codec, "codec_name": CODEC_NAMES.get(job.codec),
        "webm_codec": job.webm_codec, "webm_codec_name": CODEC_NAMES.get(job.webm_codec),
        "links": {"self": link("api.videos.get_painting"),
                  "video": url_for("api.videos.get_video", video_id=job.video_id),
                  "mp4": link("api.videos.get_painting_mp4"),
                  "webm": link("api.videos.get_painting_webm"),
                  "zip": link("api.videos.get_painting_zip"),
                  "frame": link("api.videos.get_painting_frame", index="0")
                  .replace("/0.png", "/{index}.png"),
                  "strokes": link("api.videos.get_painting_strokes", index="0")
                  .replace("/0/strokes.json", "/{index}/strokes.json")},
    }


def accepted(job):
    response = jsonify(painting_resource(job))
    response.status_code = 202
    response.headers["Location"] = url_for("api.videos.get_painting", painting_id=job.id)
    return response
