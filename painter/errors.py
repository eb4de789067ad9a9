"""Exception types raised by the painting engine.

Every error the engine raises on bad input derives from :class:`PainterError`,
so callers (the CLI, the web server) can catch one type and turn it into a
clear message.  Errors about bad values also derive from :class:`ValueError`,
following scikit-image's manners.
"""

__all__ = [
    "PainterError",
    "ImageError",
    "UnsupportedImageFormat",
    "ImageTooLarge",
    "ImageDecodeError",
    "StyleError",
    "SeedError",
    "PaintingCancelled",
    "VideoError",
    "UnsupportedVideoFormat",
    "VideoTooLarge",
    "VideoDecodeError",
]


class PainterError(Exception):
    """Base class of every error raised by :mod:`painter`."""


class ImageError(PainterError, ValueError):
    """An input image could not be accepted."""


class UnsupportedImageFormat(ImageError):
    """The bytes are not one of the accepted formats (PNG, JPEG, WebP, BMP, TIFF, GIF)."""


class ImageTooLarge(ImageError):
    """The image declares more pixels (or frames) than the configured cap."""


class ImageDecodeError(ImageError):
    """The image is truncated, corrupt or otherwise cannot be decoded."""


class StyleError(PainterError, ValueError):
    """A style parameter is missing, of the wrong type or out of range.

    Attributes
    ----------
    field : str or None
        Name of the offending field.
    """

    def __init__(self, message, *, field=None):
        super().__init__(message)
        self.field = field


class SeedError(PainterError, ValueError, TypeError):
    """A seed or random generator that is not valid (see :mod:`painter.rng`).

    Both a ValueError (a negative seed) and a TypeError (a string, a float, a
    legacy ``RandomState``), so either idiom catches it.

    Attributes
    ----------
    field : str or None
        Name of the offending argument, e.g. ``"seed"`` or ``"rng"``.
    """

    def __init__(self, message, *, field=None):
        super().__init__(message)
        self.field = field


class PaintingCancelled(PainterError):
    """Raised when a painting is cancelled through its progress callback."""


class VideoError(PainterError, ValueError):
    """An input clip (or a video painting's options) could not be accepted."""


class UnsupportedVideoFormat(VideoError):
    """The bytes are not a video OpenCV's FFmpeg can open (MP4, WebM, MOV, GIF), nor a
    folder or zip of frames, nor a still image."""


class VideoTooLarge(VideoError):
    """The clip is longer, has more frames, larger frames or more pixels per second
    than the configured limits (:class:`painter.video.io.VideoLimits`)."""


class VideoDecodeError(VideoError):
    """The clip is truncated, corrupt or has no frame that decodes."""
