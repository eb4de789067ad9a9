"""The result kinds of re-encoded and re-rendered exports (:mod:`.renders`), in a
module of their own so that :mod:`.results` lists them without importing the
renderer."""

from __future__ import annotations

__all__ = ["FORMATS", "SCALES", "TIMELAPSE_FORMATS", "RENDER_KINDS", "WORKER_KINDS",
           "export_kind", "timelapse_kind"]

#: Still formats: name -> (media type, file extension).
FORMATS = {"png": ("image/png", "png"), "jpeg": ("image/jpeg", "jpg"),
           "webp": ("image/webp", "webp")}
SCALES = (1, 2, 4)
#: Time-lapse formats: name -> (media type, file extension).
TIMELAPSE_FORMATS = {"webp": ("image/webp", "webp"), "mp4": ("video/mp4", "mp4")}


def export_kind(fmt, scale):
    """The result kind of a still export: ``"png"`` (the stored PNG), ``"jpeg"``,
    ``"webp@2x"``, ..."""
    return fmt if scale == 1 else f"{fmt}@{scale}x"


def timelapse_kind(fmt):
    return f"timelapse.{fmt}"


def _kinds():
    kinds = {}
    for fmt, (media_type, ext) in FORMATS.items():
        for scale in SCALES:
            kind = export_kind(fmt, scale)
            if kind != "png":
                suffix = "" if scale == 1 else f"-{scale}x"
                kinds[kind] = (media_type, f"painting{suffix}.{ext}")
    for fmt, (media_type, ext) in TIMELAPSE_FORMATS.items():
        kinds[timelapse_kind(fmt)] = (media_type, f"timelapse.{ext}")
    return kinds


#: Result kind -> (media type, file name) of every kind made here.
RENDER_KINDS = _kinds()
#: The kinds an export task builds (re-renders); the others are converted inline.
WORKER_KINDS = frozenset(k for k in RENDER_KINDS if "@" in k or k.startswith("timelapse."))
