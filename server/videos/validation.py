"""Checks of video requests: the painting body, keyframes, options, the engine limits."""

from __future__ import annotations

from flask import current_app

from ..http import bad_request, bad_value
from ..validation import (
    as_int,
    check_fields,
    max_size_field,
    preset_and_style,
    seed_field,
    type_name,
)

__all__ = ["video_limits", "painting_request", "preview_request", "check_keyframes",
           "check_options", "PAINTING_FIELDS"]

PAINTING_FIELDS = ("video_id", "preset", "params", "keyframes", "options", "seed",
                   "max_size", "ordering", "lighting", "strokes")
PREVIEW_FIELDS = ("frame", "preset", "params", "keyframes", "seed", "max_size", "ordering",
                  "lighting")


def video_limits():
    """The app's :class:`painter.video.VideoLimits`."""
    from painter.video import VideoLimits

    cfg = current_app.config
    return VideoLimits(max_frames=cfg["VIDEO_MAX_FRAMES"], max_seconds=cfg["VIDEO_MAX_SECONDS"],
                       max_pixels=cfg["VIDEO_MAX_PIXELS"],
                       max_pixels_per_second=cfg["VIDEO_MAX_PIXELS_PER_SECOND"])


def check_keyframes(value, style, shape=None):
    """The keyframes document (a dict or None), checked by parsing it; 400/422."""
    if value is None:
        return None
    if not isinstance(value, dict):
        raise bad_request(f"'keyframes' must be an object, not {type_name(value)}.",
                          "keyframes")
    from painter.errors import PainterError
    from painter.video.keyframes import keyframes_from_json

    try:
        keyframes_from_json(value, base=style, shape=shape, files=False)
    except PainterError as exc:
        raise bad_value(f"keyframes: {exc}", "keyframes") from None
    return value


def check_options(value):
    """The video options (dict) over the defaults; 400/422 naming the option."""
    from painter.errors import StyleError
    from painter.video import VideoOptions

    if value is None:
        value = {}
    if not isinstance(value, dict):
        raise bad_request(f"'options' must be an object, not {type_name(value)}.", "options")
    if isinstance(value.get("flow"), str):
        from painter.video.painter import FLOW_CHOICES
        if value["flow"] not in FLOW_CHOICES:
            raise bad_value(f"options.flow must be one of {', '.join(FLOW_CHOICES)}.",
                            "options.flow")
        value = {**value, "flow": FLOW_CHOICES.index(value["flow"])}
    try:
        return VideoOptions.from_dict(value).to_dict()
    except StyleError as exc:
        raise bad_value(str(exc), f"options.{exc.field}" if exc.field else "options") from None


def _ordering(body):
    from painter.errors import PainterError
    from painter.order.rules import parse_ordering

    ordering = body.get("ordering", "random")
    if not isinstance(ordering, str):
        raise bad_request("'ordering' must be a string.", "ordering")
    try:
        method = parse_ordering(ordering).method
    except PainterError as exc:
        raise bad_value(str(exc), "ordering") from None
    if method == "salience":
        raise bad_value("The 'salience' ordering is for still paintings, not videos.",
                        "ordering")
    return ordering


def _bool(body, name, default):
    value = body.get(name, default)
    if not isinstance(value, bool):
        raise bad_request(f"'{name}' must be a boolean, not {type_name(value)}.", name)
    return value


def _common(body):
    preset, style = preset_and_style(body, field="params")
    return {"preset": preset.name, "style": style, "seed": seed_field(body),
            "keyframes": check_keyframes(body.get("keyframes"), style),
            "ordering": _ordering(body), "lighting": _bool(body, "lighting", True)}


def painting_request(body):
    """The checked fields of ``POST /video-paintings``."""
    check_fields(body, PAINTING_FIELDS)
    if not isinstance(body.get("video_id"), str):
        raise bad_request("'video_id' is required (a string).", "video_id")
    out = _common(body)
    out.update(video_id=body["video_id"], options=check_options(body.get("options")),
               strokes=_bool(body, "strokes", False),
               max_size=max_size_field({"max_size": body.get(
                   "max_size", current_app.config["VIDEO_DEFAULT_MAX_SIZE"])}))
    return out


def preview_request(body, video):
    """The checked fields of ``POST /videos/{id}/preview``."""
    check_fields(body, PREVIEW_FIELDS)
    frame = as_int(body.get("frame", 0))
    if frame is None:
        raise bad_request("'frame' must be an integer.", "frame")
    if not 0 <= frame < video.frames:
        raise bad_value(f"'frame' must lie in [0, {video.frames - 1}], got {frame}.", "frame")
    out = _common(body)
    out.update(frame=frame, max_size=max_size_field({"max_size": body.get(
        "max_size", current_app.config["VIDEO_PREVIEW_MAX_SIZE"])}))
    return out
