"""The files of a finished painting, stored as blobs.

When a job is done the worker stores two blobs: the PNG and the stroke set in
a compact binary form (``.npz`` of the :class:`~painter.strokes.strokeset.StrokeSet`
arrays, milliseconds to write, with the painting's ground as a PNG when it
was not painted on the plain canvas).  The SVG and the stroke JSON, which take far
longer to encode than the PNG (seconds for large paintings), are derived from
the stroke set on their first download and kept; so a job is ``done`` as soon
as its picture exists, and nobody pays for an SVG nobody asked for.  A
painting without strokes stores its PNG, SVG and JSON at once, as the engine
writes them: a painting of shapes (stipple dots, mosaic tiles: a
:class:`~painter.strokes.shapeset.ShapeSet`) its vector SVG of ``<circle>`` /
``<polygon>`` elements and its shape list (format ``painterly.shapes``) as
the JSON download; a raster-only painting (a painter that paints pixels) its
SVG with the PNG embedded and an empty stroke list.

Every result row is keyed by ``(job_id, kind)``: whoever writes second,
a duplicate delivery or a concurrent download, finds the row there and keeps
the first.
"""

from __future__ import annotations

import io

import numpy as np
from sqlalchemy import select
from sqlalchemy.exc import IntegrityError

from ..db import get_db, read_blob, store_blob
from ..models import Result
from .kinds import RENDER_KINDS

__all__ = ["RESULT_KINDS", "STORED_KINDS", "encode_painting", "result_blob", "result_blob_id",
           "stored_strokeset"]

#: Downloadable kind -> (media type, file name).
RESULT_KINDS = {
    "png": ("image/png", "painting.png"),
    "svg": ("image/svg+xml", "painting.svg"),
    "strokes": ("application/json", "strokes.json"),
    # Other formats, print sizes and the time-lapse (.kinds, made by .renders).
    **RENDER_KINDS,
}
_STROKESET = "strokeset"
_NPZ = "application/x-npz"
#: Kinds written when a job of strokes is done; the others are derived on demand.
STORED_KINDS = ("png", _STROKESET)
_ARRAYS = ("points", "offsets", "radius", "color", "layer", "texture")


def _strokeset_bytes(strokes, ground=None):
    from painter.imageio import encode_png

    extra = {} if ground is None else {
        "ground_png": np.frombuffer(encode_png(ground, compress_level=1), np.uint8)}
    buffer = io.BytesIO()
    np.savez(buffer, width=np.int64(strokes.width), height=np.int64(strokes.height),
             **{name: getattr(strokes, name) for name in _ARRAYS}, **extra)
    return buffer.getvalue()


def _load_strokeset(data):
    """The stored StrokeSet and what it was painted on (the engine's background)."""
    from painter.imageio import load_image
    from painter.painters import CANVAS_COLOR
    from painter.strokes import StrokeSet

    with np.load(io.BytesIO(data), allow_pickle=False) as arrays:
        strokes = StrokeSet(*(arrays[name] for name in _ARRAYS), width=int(arrays["width"]),
                            height=int(arrays["height"]))
        background = (load_image(arrays["ground_png"].tobytes())
                      if "ground_png" in arrays.files else CANVAS_COLOR)
    return strokes, background


def _fast_png(canvas):
    """PNG of the canvas at zlib level 1: four times faster than the engine's
    default (level 6) for 11 % more bytes, which keeps encoding a 1024²
    painting under 0.1 s.  Deterministic like ``Painting.to_png``."""
    from painter.imageio import encode_png

    return encode_png(canvas, compress_level=1)


def encode_painting(painting):
    """The blobs stored when a job is done: kind -> (bytes, media type).

    A painting without strokes (``strokes`` None: a painter of shapes, or one
    that paints pixels) has no stroke set to derive files from; its SVG and
    JSON (:meth:`Painting.to_svg`, :meth:`Painting.strokes_json`: the shapes',
    or the PNG embedded and an empty stroke list) are stored at once instead.
    """
    png = (_fast_png(painting.canvas), RESULT_KINDS["png"][0])
    if painting.strokes is None:
        return {"png": png,
                "svg": (painting.to_svg().encode("utf-8"), RESULT_KINDS["svg"][0]),
                "strokes": (painting.strokes_json().encode("utf-8"),
                            RESULT_KINDS["strokes"][0])}
    return {"png": png,
            _STROKESET: (_strokeset_bytes(painting.strokes, painting.ground), _NPZ)}


def _derive(kind, strokeset):
    """SVG or stroke JSON of a stored stroke set, written by the engine."""
    from painter.render import strokes_to_svg

    strokes, background = _load_strokeset(strokeset)
    if kind == "svg":
        return strokes_to_svg(strokes, background=background).encode("utf-8")
    return strokes.to_json().encode("utf-8")


def _blob_id(db, job_id, kind):
    return db.scalar(select(Result.blob_id).where(Result.job_id == job_id, Result.kind == kind))


def result_blob_id(db, job_id, kind):
    """The id of the stored blob of a job's ``kind``, or None."""
    return _blob_id(db, job_id, kind)


def stored_strokeset(db, job_id):
    """``(StrokeSet, background)`` of a job's stored stroke set, or None."""
    source_id = _blob_id(db, job_id, _STROKESET)
    if source_id is None:
        return None
    return _load_strokeset(read_blob(db, source_id)[0])


def result_blob(job, kind):
    """``(data, media_type, sha256)`` of a done job's file, deriving it if needed.

    Returns None if the job has no stored results (it is not done).
    """
    db = get_db()
    blob_id = _blob_id(db, job.id, kind)
    if blob_id is None:
        source_id = _blob_id(db, job.id, _STROKESET)
        if source_id is None or kind not in RESULT_KINDS:
            return None
        data = _derive(kind, read_blob(db, source_id)[0])
        blob = store_blob(db, data, kind=f"result.{kind}", media_type=RESULT_KINDS[kind][0])
        try:
            db.flush()
            db.add(Result(job_id=job.id, kind=kind, blob_id=blob.id))
            db.commit()
            return data, blob.media_type, blob.sha256
        except IntegrityError:
            # Derived concurrently by another request: keep that one.
            db.rollback()
            blob_id = _blob_id(db, job.id, kind)
    return read_blob(db, blob_id)


def store_results(db, job_id, outputs):
    """Add the blobs and result rows of ``outputs`` to ``db`` (not committed)."""
    for kind, (data, media_type) in outputs.items():
        blob = store_blob(db, data, kind=f"result.{kind}", media_type=media_type)
        db.flush()
        db.add(Result(job_id=job_id, kind=kind, blob_id=blob.id))
