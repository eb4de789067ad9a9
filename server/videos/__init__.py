"""Video uploads and video paintings (issue 14): the engine's ``painter.video``.

* ``POST /api/v1/videos`` (multipart ``file``: MP4, WebM, MOV, GIF or a zip of
  frames) -> 201, the clip's size, frames and fps; its limits
  (``VIDEO_MAX_FRAMES``, ``VIDEO_MAX_SECONDS``, ``VIDEO_MAX_PIXELS``,
  ``VIDEO_MAX_PIXELS_PER_SECOND``) are checked on the declared size before
  decoding and again while decoding: 415 for what is not a clip, 422 for a
  truncated, empty or oversized one;
* ``GET /api/v1/videos/{id}/frames/{k}.png`` -> a source frame (the scrubber);
* ``POST /api/v1/videos/{id}/preview`` ``{frame, preset?, params?, keyframes?,
  seed?, max_size?}`` -> one frame painted as an image with the style the
  keyframes give it at that frame (synchronous, small);
* ``POST /api/v1/video-paintings`` ``{video_id, preset?, params?, keyframes?,
  options?, seed?, max_size?, ordering?, lighting?, strokes?}`` -> 202, a job
  of the Celery / embedded machinery; ``GET`` polls it (``frames_done`` of
  ``frames``), ``DELETE`` cancels or deletes it;
* ``GET .../frames/{k}.png`` (as soon as frame k is painted),
  ``.../frames/{k}/strokes.json`` (with ``strokes``), ``.../video.mp4`` and
  ``.../frames.zip`` (once done).

A clip longer than ``VIDEO_CHUNK_FRAMES`` is painted in chunks (scene cuts,
keyframes, blended overlaps: :mod:`painter.video.chunks`), one task each, so
the workers of a pool share it; the last chunk to finish assembles it.  Every
painted frame and the living strokes after it are stored, so a worker that
dies is replaced by a redelivery (or the next delivery after
``JOB_STALE_AFTER``) that resumes its chunk after the last finished frame,
with the frames an uninterrupted run paints.  The clip's optical flow is
computed once per clip and working size and kept as a cached blob.

Modules: ``service`` (database and queue), ``tasks`` (Celery), ``worker`` (the
job body: engine and storage), ``validation``, ``resources``, ``views``,
``openapi``.
"""
