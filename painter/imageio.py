"""Image input and output: the only place where image bytes are decoded.

Every image entering the engine passes through the same guards, in this
order, so that hostile data is rejected before any pixel is decompressed:

1. **Source** -- bytes, a path or a binary file object; an empty byte string
   or a missing file is rejected straight away.
2. **Format allow-list** -- :func:`PIL.Image.open` is called lazily with
   ``formats=`` restricted to PNG, JPEG, WebP, BMP, TIFF and GIF, so Pillow
   reads nothing but the header and never tries any other plugin (SVG, PDF,
   PSD, ... are :class:`~painter.errors.UnsupportedImageFormat`).
3. **Declared size** -- the width and height from the header are checked
   against ``max_pixels``, then the frame count against ``max_frames``
   (default :data:`MAX_FRAMES`; Pillow itself refuses zero-size headers,
   reported as unsupported).  Frames are counted with a cap: TIFF and GIF
   keep no count in their header and Pillow's ``n_frames`` walks (and for
   TIFF re-checks) every frame, so :func:`count_frames` walks at most
   ``max_frames + 1`` IFDs or image descriptors itself, reading a few bytes of
   each; PNG, WebP and MPO declare their count.  The pieces the first frame
   is stored in (TIFF strips or tiles) are capped by :data:`MAX_TILES`, since
   Pillow decodes them one Python call each.  So the work before any pixel is
   decoded is bounded by those caps, whatever the file holds.  Only the
   first frame is ever decoded.  Pillow's own decompression-bomb guard
   stays in place as a backstop: it fires inside :func:`PIL.Image.open` for
   images above :data:`PIL.Image.MAX_IMAGE_PIXELS`, its warning is turned
   into an error for that call only, and both are reported as
   :class:`~painter.errors.ImageTooLarge`, so the effective cap is
   ``min(max_pixels, Image.MAX_IMAGE_PIXELS)``.
4. **Decode** -- only now is the first frame loaded; any Pillow failure on
   truncated or corrupt data becomes :class:`~painter.errors.ImageDecodeError`.
5. **Orientation and colour** -- the EXIF orientation is applied, then the
   pixels are converted to RGB (alpha composited over white).

OpenCV is used only for resizing, never for decoding.
"""

from __future__ import annotations

import io
import operator
import os
import struct
import warnings
from dataclasses import dataclass

import cv2
import numpy as np
from PIL import Image, ImageOps, UnidentifiedImageError

from .errors import ImageDecodeError, ImageError, ImageTooLarge, UnsupportedImageFormat

__all__ = [
    "ImageInfo",
    "check_image",
    "check_shape",
    "load_image",
    "inspect_image",
    "normalize_upload",
    "UploadCheck",
    "check_upload",
    "encode_png",
    "encode_jpeg",
    "encode_webp",
    "encode_animated_webp",
    "to_uint8",
    "to_float",
    "resize_to_max",
    "resized_shape",
    "resize_area",
    "count_frames",
]

DEFAULT_MAX_PIXELS = 25_000_000
#: Default of ``max_frames``: more frames than this and the image is refused.
MAX_FRAMES = 1_000
#: Most strips or tiles the first frame may be stored in (a 25 Mpx TIFF of
#: one row per strip has 5,000; of 256-px tiles, 400).
MAX_TILES = 100_000
ACCEPTED_FORMATS = ("PNG", "JPEG", "WEBP", "BMP", "TIFF", "GIF")

_DECODE_ERRORS = (OSError, SyntaxError, ValueError, struct.error, EOFError, IndexError)
_BOMB_ERRORS = (Image.DecompressionBombError, Image.DecompressionBombWarning)


@dataclass(frozen=True)
class ImageInfo:
    """What an image header declares, read without decoding any pixel.

    Attributes
    ----------
    format : str
        Pillow's format name: ``"PNG"``, ``"JPEG"``, ``"WEBP"``, ``"BMP"``,
        ``"TIFF"``, ``"GIF"`` (or ``"MPO"`` for multi-picture JPEG files).
    width, height : int
        Size in pixels as stored, before any EXIF orientation is applied.
    frames : int
        Number of frames (1 for still images); only the first is ever decoded.
    """

    format: str
    width: int
    height: int
    frames: int


def _check_positive_int(value, name):
    """Return ``value`` as an int, or raise ValueError naming ``name``."""
    if not isinstance(value, bool):
        try:
            value = operator.index(value)
        except TypeError:
            pass
        else:
            if value > 0:
                return value
    raise ValueError(f"{name} must be a positive integer, got {value!r}.")


def _open(source, max_pixels, max_frames=None, *, keep_frames=False):
    """Open ``source`` lazily and run the header checks (steps 1-3).

    Returns an unloaded :class:`PIL.Image.Image` (the caller must close it),
    or ``(image, frames)`` when ``keep_frames``.
    """
    max_pixels = _check_positive_int(max_pixels, "max_pixels")
    max_frames = _check_positive_int(MAX_FRAMES if max_frames is None else max_frames,
                                     "max_frames")
    if isinstance(source, (bytes, bytearray, memoryview)):
        if len(source) == 0:
            raise UnsupportedImageFormat("The image data is empty.")
        fp = io.BytesIO(source)
    elif isinstance(source, (str, os.PathLike)):
        if not os.path.isfile(source):
            raise ImageDecodeError(f"No image file found at {os.fspath(source)!r}.")
        fp = source
    elif hasattr(source, "read"):
        fp = source
    else:
        raise TypeError(
            f"source must be bytes, a path or a binary file, got {type(source).__name__}."
        )

    _check_tiff_pieces(fp)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            im = Image.open(fp, formats=ACCEPTED_FORMATS)
    except _BOMB_ERRORS:
        limit = min(max_pixels, Image.MAX_IMAGE_PIXELS)
        raise ImageTooLarge(
            f"The image declares more pixels than the limit of {limit:,} pixels."
        ) from None
    except UnidentifiedImageError:
        raise UnsupportedImageFormat(
            "The data is not a PNG, JPEG, WebP, BMP, TIFF or GIF image."
        ) from None
    except _DECODE_ERRORS as exc:
        raise ImageDecodeError(f"The image header could not be read ({exc}).") from None

    try:
        width, height = im.size
        if width * height > max_pixels:
            raise ImageTooLarge(
                f"The image is {width}x{height} ({width * height:,} pixels), "
                f"more than the limit of {max_pixels:,} pixels."
            )
        try:
            frames = count_frames(im, cap=max_frames)
        except _DECODE_ERRORS as exc:
            raise ImageDecodeError(f"The image frames could not be read ({exc}).") from None
        if frames > max_frames:
            counted = "declares" if im.format not in _WALKED_FORMATS else "has at least"
            raise ImageTooLarge(
                f"The image {counted} {frames:,} frames, more than the limit of "
                f"{max_frames:,}."
            )
        if len(im.tile) > MAX_TILES:
            raise ImageTooLarge(
                f"The image is stored in {len(im.tile):,} strips or tiles, more than the "
                f"limit of {MAX_TILES:,}."
            )
    except BaseException:
        im.close()
        raise
    return (im, frames) if keep_frames else im


_PIECE_TAGS = (273, 324)        # StripOffsets, TileOffsets


def _check_tiff_pieces(fp):
    """Refuse a TIFF whose first IFD lists more than :data:`MAX_TILES` strips or tiles
    before Pillow parses those lists (one Python object per entry)."""
    close = isinstance(fp, (str, os.PathLike))
    handle = open(fp, "rb") if close else fp
    try:
        start = handle.tell()
        head = handle.read(16)
        if len(head) < 8 or head[:2] not in (b"II", b"MM") or head[2:4] not in (
                b"*\x00", b"\x00*", b"+\x00", b"\x00+"):
            return
        order = "<" if head[:2] == b"II" else ">"
        big = head[2] == 43 or head[3] == 43
        count_fmt, entry, size_fmt, offset_fmt = (("Q", 20, "Q", "Q") if big
                                                  else ("H", 12, "I", "I"))
        raw = head[8:16] if big else head[4:8]
        if len(raw) < struct.calcsize(offset_fmt):
            return
        (offset,) = struct.unpack(order + offset_fmt, raw)
        handle.seek(offset)
        raw = handle.read(struct.calcsize(count_fmt))
        if len(raw) < struct.calcsize(count_fmt):
            return
        (entries,) = struct.unpack(order + count_fmt, raw)
        table = handle.read(min(entries, 4096) * entry)
        for i in range(len(table) // entry):
            tag = struct.unpack(order + "H", table[i * entry:i * entry + 2])[0]
            if tag in _PIECE_TAGS:
                (count,) = struct.unpack(order + size_fmt,
                                         table[i * entry + 4:i * entry + 4 +
                                               struct.calcsize(size_fmt)])
                if count > MAX_TILES:
                    raise ImageTooLarge(
                        f"The image is stored in {count:,} strips or tiles, more than the "
                        f"limit of {MAX_TILES:,}."
                    )
    finally:
        if close:
            handle.close()
        else:
            handle.seek(start)


#: Formats whose frames :func:`count_frames` walks (no count in the header).
_WALKED_FORMATS = ("TIFF", "GIF")


def count_frames(im, *, cap):
    """The number of frames of an opened image, counting at most ``cap + 1``.

    Parameters
    ----------
    im : PIL.Image.Image
        Opened (not necessarily loaded) by :func:`PIL.Image.open`.
    cap : int
        The largest count of interest: a file of more frames gives
        ``cap + 1`` after reading only ``cap + 1`` frame headers.

    Returns
    -------
    int
        At least 1.  For TIFF the IFD chain is followed (a loop ends it), for
        GIF the blocks are skipped from image descriptor to image descriptor;
        a few bytes of each frame are read and nothing is decoded.  Other
        formats declare their count in the header (Pillow's ``n_frames``).
        The file position is restored.
    """
    cap = _check_positive_int(cap, "cap")
    if im.format not in _WALKED_FORMATS:
        return min(int(getattr(im, "n_frames", 1)), cap + 1)
    fp = im.fp
    position = fp.tell()
    try:
        walk = _tiff_frames if im.format == "TIFF" else _gif_frames
        return max(1, walk(fp, cap + 1))
    finally:
        fp.seek(position)


def _tiff_frames(fp, limit):
    """IFDs of a TIFF file, following the chain until its end, a loop or ``limit``."""
    fp.seek(0)
    head = fp.read(16)
    if len(head) < 8 or head[:2] not in (b"II", b"MM"):
        return 1
    order = "<" if head[:2] == b"II" else ">"
    big = head[2] == 43
    count_fmt, entry_size, offset_fmt = ("Q", 20, "Q") if big else ("H", 12, "I")
    count_fmt, offset_fmt = order + count_fmt, order + offset_fmt
    count_len, offset_len = struct.calcsize(count_fmt), struct.calcsize(offset_fmt)
    raw = head[8:16] if big else head[4:8]
    if len(raw) < offset_len:
        return 1
    (offset,) = struct.unpack(offset_fmt, raw)
    frames, seen = 0, set()
    while offset and frames < limit and offset not in seen:
        seen.add(offset)
        fp.seek(offset)
        raw = fp.read(count_len)
        if len(raw) < count_len:
            break
        frames += 1
        (entries,) = struct.unpack(count_fmt, raw)
        fp.seek(offset + count_len + entries * entry_size)
        raw = fp.read(offset_len)
        if len(raw) < offset_len:
            break
        (offset,) = struct.unpack(offset_fmt, raw)
    return frames


def _skip_sub_blocks(fp):
    """Skip a GIF data sub-block chain; False if the file ends inside it."""
    while True:
        size = fp.read(1)
        if not size:
            return False
        if size == b"\x00":
            return True
        fp.seek(size[0], os.SEEK_CUR)


def _gif_frames(fp, limit):
    """Image descriptors of a GIF file, up to the trailer, bad data or ``limit``."""
    fp.seek(0)
    head = fp.read(13)
    if len(head) < 13:
        return 1
    if head[10] & 0x80:                      # global colour table
        fp.seek(3 << ((head[10] & 7) + 1), os.SEEK_CUR)
    frames = 0
    while frames < limit:
        kind = fp.read(1)
        if kind == b"!":                     # extension: label, then sub-blocks
            if not fp.read(1) or not _skip_sub_blocks(fp):
                break
        elif kind == b",":                   # image descriptor
            descriptor = fp.read(9)
            if len(descriptor) < 9:
                break
            frames += 1
            if descriptor[8] & 0x80:         # local colour table
                fp.seek(3 << ((descriptor[8] & 7) + 1), os.SEEK_CUR)
            if not fp.read(1) or not _skip_sub_blocks(fp):
                break
        else:                                # trailer, end of file or garbage
            break
    return frames


def _decode(im):
    """Decode the first frame and apply EXIF orientation (steps 4-5).

    Returns
    -------
    rgb : ndarray, shape (H, W, 3)
        uint8 for 8-bit sources, uint16 for 16-bit and 32-bit integer
        grayscale, float32 in [0, 1] for floating-point grayscale.
    """
    return _decode_oriented(im)[0]


def _decode_oriented(im):
    """:func:`_decode`, and the EXIF orientation tag it applied (1 for none)."""
    try:
        im.load()          # first: a PNG's eXIf chunk may follow its pixels
        orientation = _orientation(im)
        ImageOps.exif_transpose(im, in_place=True)
        if im.mode in ("I;16", "I;16L", "I;16B", "I;16N", "I", "F"):
            gray = np.asarray(im)
            if im.mode == "F":
                gray = np.clip(np.nan_to_num(gray), 0.0, 1.0).astype(np.float32)
            else:
                gray = np.clip(gray, 0, 65535).astype(np.uint16)
            return np.repeat(gray[:, :, None], 3, axis=2), orientation
        if im.has_transparency_data:
            rgba = im.convert("RGBA")
            white = Image.new("RGBA", rgba.size, (255, 255, 255, 255))
            return np.asarray(Image.alpha_composite(white, rgba).convert("RGB")), orientation
        # An RGB image is read as it is: convert() would copy it first (4 bytes a pixel).
        return np.asarray(im if im.mode == "RGB" else im.convert("RGB")), orientation
    except _BOMB_ERRORS:
        raise ImageTooLarge("The image is larger than Pillow's safety limit.") from None
    except _DECODE_ERRORS as exc:
        raise ImageDecodeError(
            f"The image is truncated or corrupt and could not be decoded ({exc})."
        ) from None


def load_image(source, *, max_pixels=DEFAULT_MAX_PIXELS, max_frames=None):
    """Decode an image into the engine's float RGB representation.

    Parameters
    ----------
    source : bytes, str, os.PathLike or binary file object
        Encoded PNG, JPEG, WebP, BMP, TIFF or GIF data (first frame only).
        A file object is read from its start and is not closed.
    max_pixels : int, optional
        Largest accepted ``width * height``, checked before decoding.
    max_frames : int, optional
        Most frames accepted (default :data:`MAX_FRAMES`), counted with a cap.

    Returns
    -------
    image : ndarray, shape (H, W, 3), dtype float32
        RGB values in [0, 1], EXIF orientation applied, any alpha composited
        over white.

    Raises
    ------
    UnsupportedImageFormat
        Empty data, zero-size image or not one of the accepted formats.
    ImageTooLarge
        More than ``max_pixels`` pixels or an absurd number of frames.
    ImageDecodeError
        Missing file, unreadable header, truncated or corrupt pixel data.
    """
    with _open(source, max_pixels, max_frames) as im:
        return to_float(_decode(im))


def inspect_image(data, *, max_pixels=DEFAULT_MAX_PIXELS, max_frames=None):
    """Read an image header and run every check that needs no decoding.

    Parameters
    ----------
    data : bytes, str, os.PathLike or binary file object
        Encoded image, as for :func:`load_image`.
    max_pixels : int, optional
        Largest accepted ``width * height``.
    max_frames : int, optional
        Most frames accepted (default :data:`MAX_FRAMES`).

    Returns
    -------
    info : ImageInfo
        Format, stored width and height (before EXIF orientation) and frame
        count.

    Raises
    ------
    UnsupportedImageFormat, ImageTooLarge, ImageDecodeError
        As :func:`load_image`, except that corrupt pixel data is only found
        when decoding.
    """
    im, frames = _open(data, max_pixels, max_frames, keep_frames=True)
    with im:
        return ImageInfo(im.format, im.width, im.height, frames)


def normalize_upload(data, *, max_pixels=DEFAULT_MAX_PIXELS, max_frames=None):
    """Re-encode an uploaded image as a clean 8-bit RGB PNG.

    The EXIF orientation is applied, alpha is composited over white and all
    metadata (EXIF, ICC profile, text chunks, trailing data) is dropped.

    Parameters
    ----------
    data : bytes, str, os.PathLike or binary file object
        Encoded image, as for :func:`load_image`.
    max_pixels : int, optional
        Largest accepted ``width * height``, checked before decoding.
    max_frames : int, optional
        Most frames accepted (default :data:`MAX_FRAMES`).

    Returns
    -------
    png : bytes
        8-bit RGB PNG holding only the IHDR, IDAT and IEND chunks.
    width, height : int
        Size of the re-encoded image (after orientation).

    Raises
    ------
    UnsupportedImageFormat, ImageTooLarge, ImageDecodeError
        As :func:`load_image`.
    """
    with _open(data, max_pixels, max_frames) as im:
        rgb = _decode(im)
    if rgb.dtype != np.uint8:          # no copy of an 8-bit image (75 MB at 25 Mpx)
        rgb = to_uint8(rgb)
    return encode_png(rgb), rgb.shape[1], rgb.shape[0]


#: Media type of each accepted format, as stored and served.
MEDIA_TYPES = {"PNG": "image/png", "JPEG": "image/jpeg", "MPO": "image/jpeg",
               "WEBP": "image/webp", "BMP": "image/bmp", "TIFF": "image/tiff",
               "GIF": "image/gif"}
#: Formats every current browser shows in an ``<img>``, EXIF orientation applied
#: for JPEG (CSS ``image-orientation: from-image``, the default).
_BROWSER_FORMATS = ("PNG", "JPEG", "MPO", "WEBP", "BMP", "GIF")


@dataclass(frozen=True)
class UploadCheck:
    """What :func:`check_upload` learnt by decoding an upload once.

    Attributes
    ----------
    format : str
        Pillow's format name (as :class:`ImageInfo`).
    media_type : str
        The original's media type (``image/jpeg``, ...).
    width, height : int
        Size after the EXIF orientation is applied: the engine's image shape
        is ``(height, width, 3)``.
    orientation : int
        The EXIF orientation tag, 1 when there is none.
    thumbnail : bytes
        JPEG of the oriented image, at most ``thumbnail_size`` px on its
        longest side (never enlarged).
    """

    format: str
    media_type: str
    width: int
    height: int
    orientation: int
    thumbnail: bytes

    @property
    def browser_ready(self):
        """Whether a browser shows the original bytes as the engine sees them
        (a web format, and for anything but JPEG no EXIF rotation)."""
        return self.format in _BROWSER_FORMATS and (
            self.orientation == 1 or self.media_type == "image/jpeg")


def _orientation(im):
    try:
        value = int(im.getexif().get(0x0112, 1) or 1)
    except _DECODE_ERRORS:
        return 1
    return value if 1 <= value <= 8 else 1


def encode_jpeg(image, *, quality=85):
    """Encode an image as baseline JPEG bytes (deterministic, no metadata).

    Parameters
    ----------
    image : ndarray, shape (H, W, 3)
        Float values in [0, 1] (clipped) or uint8, RGB.
    quality : int, optional
        1..95.

    Returns
    -------
    bytes
    """
    image = np.asarray(image)
    if image.ndim != 3 or image.shape[2] != 3 or image.size == 0:
        raise ValueError(f"image must have shape (H, W, 3), got {image.shape}.")
    if isinstance(quality, bool) or quality not in range(1, 96):
        raise ValueError(f"quality must be an integer in 1..95, got {quality!r}")
    pixels = image if image.dtype == np.uint8 else to_uint8(image)
    buffer = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(pixels)).save(buffer, format="JPEG", quality=quality)
    return buffer.getvalue()


def encode_webp(image, *, quality=90, lossless=False):
    """Encode an image as WebP bytes (deterministic, no metadata).

    Parameters
    ----------
    image : ndarray, shape (H, W, 3)
        Float values in [0, 1] (clipped) or uint8, RGB.
    quality : int, optional
        1..100 (with ``lossless``, the effort).
    lossless : bool, optional

    Returns
    -------
    bytes
    """
    return encode_animated_webp([image], durations=[0], quality=quality, lossless=lossless)


def encode_animated_webp(frames, *, durations, quality=80, lossless=False, loop=0, method=4):
    """Encode frames as one (animated) WebP.

    Parameters
    ----------
    frames : sequence of ndarray, each shape (H, W, 3)
        Float in [0, 1] or uint8, all of one shape.
    durations : sequence of int
        Milliseconds each frame shows, one per frame.
    quality : int, optional
        1..100.
    lossless : bool, optional
    loop : int, optional
        Times to play (0: for ever).
    method : int, optional
        libwebp's effort, 0..6: 1 encodes 2.6x faster than 3 for 25 % more
        bytes (12 frames of 657 x 720).

    Returns
    -------
    bytes
    """
    frames = [np.asarray(f) for f in frames]
    if not frames:
        raise ValueError("frames must hold at least one image, got none.")
    shape = frames[0].shape
    if len(shape) != 3 or shape[2] != 3 or frames[0].size == 0 or \
            any(f.shape != shape for f in frames):
        raise ValueError(f"frames must all have one shape (H, W, 3), got {shape} and "
                         f"{sorted({f.shape for f in frames} - {shape})[:1]}.")
    durations = [int(d) for d in durations]
    if len(durations) != len(frames) or min(durations) < 0:
        raise ValueError(f"durations must be {len(frames)} non-negative milliseconds, got "
                         f"{len(durations)}.")
    if isinstance(quality, bool) or quality not in range(1, 101):
        raise ValueError(f"quality must be an integer in 1..100, got {quality!r}")
    images = [Image.fromarray(np.ascontiguousarray(f if f.dtype == np.uint8 else to_uint8(f)))
              for f in frames]
    buffer = io.BytesIO()
    if isinstance(method, bool) or method not in range(7):
        raise ValueError(f"method must be an integer in 0..6, got {method!r}")
    options = dict(format="WEBP", quality=quality, lossless=bool(lossless), method=method)
    if len(images) > 1:
        options.update(save_all=True, append_images=images[1:], duration=durations,
                       loop=int(loop), minimize_size=False, allow_mixed=False)
    images[0].save(buffer, **options)
    return buffer.getvalue()


def check_upload(data, *, max_pixels=DEFAULT_MAX_PIXELS, max_frames=None, thumbnail_size=512):
    """Validate an upload by decoding it once, under the caps, and make its thumbnail.

    The original bytes are what gets stored; this is the proof that they
    decode (every guard of :func:`load_image` runs: format allow-list,
    declared pixels, counted frames, strips and tiles, then the full decode
    of the first frame with its EXIF orientation).  Nothing full-size is
    re-encoded: the only output is a small thumbnail.

    Parameters
    ----------
    data : bytes, str, os.PathLike or binary file object
        Encoded image, as for :func:`load_image`.
    max_pixels : int, optional
        Largest accepted ``width * height``, checked before decoding.
    max_frames : int, optional
        Most frames accepted (default :data:`MAX_FRAMES`).
    thumbnail_size : int, optional
        Longest side of the thumbnail in pixels.

    Returns
    -------
    UploadCheck

    Raises
    ------
    UnsupportedImageFormat, ImageTooLarge, ImageDecodeError
        As :func:`load_image`.
    ValueError
        For a ``thumbnail_size`` that is not a positive integer.
    """
    thumbnail_size = _check_positive_int(thumbnail_size, "thumbnail_size")
    with _open(data, max_pixels, max_frames) as im:
        fmt = im.format
        rgb, orientation = _decode_oriented(im)
    if rgb.dtype != np.uint8:
        rgb = to_uint8(rgb)
    h, w = rgb.shape[:2]
    th, tw = resized_shape((h, w), thumbnail_size)
    small = rgb if (th, tw) == (h, w) else cv2.resize(rgb, (tw, th), interpolation=cv2.INTER_AREA)
    return UploadCheck(format=fmt, media_type=MEDIA_TYPES.get(fmt, "application/octet-stream"),
                       width=w, height=h, orientation=orientation,
                       thumbnail=encode_jpeg(small))


def encode_png(image, *, compress_level=6):
    """Encode an image as PNG bytes, deterministically and losslessly.

    Parameters
    ----------
    image : ndarray, shape (H, W), (H, W, 3) or (H, W, 4)
        Float values in [0, 1] (clipped) or uint8; grayscale, RGB or RGBA.
    compress_level : int, optional
        zlib level 0-9 (0 stores the rows uncompressed).  1 to 3 choose each
        row's filter among libpng's cheap ones (none, sub, up): level 1 is
        5-6 times faster than 6 (0.15 s instead of 0.85 s for a 1024 x 1024
        painting) for about 7 % more bytes, what a fresh result wants.  4 to
        9 try all five filters per row.

    Returns
    -------
    png : bytes
        The PNG file: no metadata, no timestamp, so equal inputs give equal
        bytes.  Decoding it gives the uint8 pixels of ``image`` exactly.
    """
    image = np.asarray(image)
    if not (image.ndim == 2 or (image.ndim == 3 and image.shape[2] in (3, 4))) or image.size == 0:
        raise ValueError(
            f"image must have shape (H, W), (H, W, 3) or (H, W, 4), got {image.shape}."
        )
    if isinstance(compress_level, bool) or compress_level not in range(10):
        raise ValueError(f"compress_level must be an integer in 0..9, got {compress_level!r}")
    pixels = image if image.dtype == np.uint8 else to_uint8(image)   # read, never written
    if pixels.ndim == 3:                                              # OpenCV's channel order
        pixels = cv2.cvtColor(pixels, cv2.COLOR_RGB2BGR if pixels.shape[2] == 3
                              else cv2.COLOR_RGBA2BGRA)
    filters = (cv2.IMWRITE_PNG_FILTER_NONE if compress_level == 0 else
               cv2.IMWRITE_PNG_FAST_FILTERS if compress_level <= 3 else cv2.IMWRITE_PNG_ALL_FILTERS)
    flags = [cv2.IMWRITE_PNG_COMPRESSION, compress_level,
             cv2.IMWRITE_PNG_STRATEGY, cv2.IMWRITE_PNG_STRATEGY_DEFAULT,
             cv2.IMWRITE_PNG_FILTER, filters]
    ok, buffer = cv2.imencode(".png", np.ascontiguousarray(pixels), flags)
    if not ok:                                       # pragma: no cover - OpenCV's own failure
        raise RuntimeError(f"OpenCV could not encode a {image.shape} image as PNG")
    return buffer.tobytes()


def to_uint8(image):
    """Convert an image to uint8, rounding to the nearest level.

    Parameters
    ----------
    image : ndarray, any shape
        Float values in [0, 1] (clipped, NaN becomes 0), bool, uint8 or uint16.

    Returns
    -------
    out : ndarray, same shape, dtype uint8
        A new array; the input is not modified.
    """
    image = np.asarray(image)
    if image.dtype == np.uint8:
        return image.copy()
    if image.dtype == np.uint16:
        return np.rint(image / 257.0).astype(np.uint8)
    if image.dtype == np.bool_:
        return image.astype(np.uint8) * np.uint8(255)
    if np.issubdtype(image.dtype, np.floating):
        scaled = np.clip(np.nan_to_num(image, nan=0.0), 0.0, 1.0) * 255.0
        return np.rint(scaled).astype(np.uint8)
    raise ValueError(f"image dtype must be float, bool, uint8 or uint16, got {image.dtype}.")


def to_float(image):
    """Convert an image to float32 in [0, 1].

    Parameters
    ----------
    image : ndarray, any shape
        uint8 (divided by 255), uint16 (divided by 65535), bool or float
        (values kept as they are).

    Returns
    -------
    out : ndarray, same shape, dtype float32
        A new array; the input is not modified.
    """
    image = np.asarray(image)
    if image.dtype == np.uint8:
        return image.astype(np.float32) / np.float32(255)
    if image.dtype == np.uint16:
        return image.astype(np.float32) / np.float32(65535)
    if image.dtype == np.bool_ or np.issubdtype(image.dtype, np.floating):
        return image.astype(np.float32)
    raise ValueError(f"image dtype must be float, bool, uint8 or uint16, got {image.dtype}.")


def check_shape(shape, name="shape"):
    """An image size ``(H, W)`` as two Python ints, or a ValueError naming ``name``.

    Parameters
    ----------
    shape : (int, int)
        Height and width, positive integers (numpy integers too; not bools).
    name : str, optional
        What the message calls the value (``"source_shape"``).

    Returns
    -------
    (int, int)
    """
    try:
        height, width = shape
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be (height, width), got {shape!r}.") from None
    return (_check_positive_int(height, f"{name} height"),
            _check_positive_int(width, f"{name} width"))


def resized_shape(shape, max_size):
    """The ``(H, W)`` that :func:`resize_to_max` gives an image of ``shape``.

    The longest side becomes ``max_size`` and the other is rounded to keep
    the aspect ratio (at least 1); a shape already small enough is kept.

    Parameters
    ----------
    shape : (int, int)
        ``(H, W)`` of the image, positive.
    max_size : int
        Largest allowed height or width, in pixels; must be positive.

    Returns
    -------
    (int, int)

    Raises
    ------
    ValueError
        Naming ``max_size`` or ``shape`` (:func:`check_shape`).

    Examples
    --------
    >>> resized_shape((300, 451), 200)
    (133, 200)
    """
    max_size = _check_positive_int(max_size, "max_size")
    height, width = check_shape(shape)
    longest = max(height, width)
    if longest <= max_size:
        return height, width
    scale = max_size / longest
    return (max(1, min(max_size, round(height * scale))),
            max(1, min(max_size, round(width * scale))))


def resize_to_max(image, max_size):
    """Shrink an image so that its longest side is at most ``max_size``.

    Parameters
    ----------
    image : ndarray, shape (H, W) or (H, W, C)
        Any dtype OpenCV can resize (float32, uint8, ...).
    max_size : int
        Largest allowed height or width, in pixels; must be positive.

    Returns
    -------
    out : ndarray, shape (H', W') or (H', W', C), same dtype
        A new array of :func:`resized_shape`, resampled with area averaging
        (``cv2.INTER_AREA``) and the aspect ratio kept; a copy when the image
        is already small enough (never upscaled).  Float values stay within
        the input's range.
    """
    max_size = _check_positive_int(max_size, "max_size")
    image = np.asarray(image)
    if image.ndim not in (2, 3) or image.size == 0:
        raise ValueError(f"image must have shape (H, W) or (H, W, C), got {image.shape}.")
    new_height, new_width = resized_shape(image.shape[:2], max_size)
    if (new_height, new_width) == image.shape[:2]:
        return image.copy()
    out = resize_area(image, (new_width, new_height))
    if np.issubdtype(out.dtype, np.floating):
        # Area averages lie within the input's range, but OpenCV's float
        # arithmetic can leave it by an ulp (OpenCV 5: an all-ones image gives
        # 1.0000002), which check_image would then refuse.
        lo, hi = image.min(), image.max()
        if np.isfinite(lo) and np.isfinite(hi):
            np.clip(out, lo, hi, out=out)
    return out


#: OpenCV's general area resampling (a factor that is not a whole number)
#: takes at most this many channels per call (OpenCV 5 asserts ``cn <= 4``).
_AREA_CHANNELS = 4
#: No OpenCV function takes more channels than this (``CV_CN_MAX``).
_CV_CN_MAX = 512


def resize_area(image, size):
    """Area-average resize (``cv2.INTER_AREA``) of an array with any channel count.

    ``cv2.resize`` with ``INTER_AREA`` accepts at most four channels when
    the size ratio is not a whole number (OpenCV 5 asserts ``cn <= 4``),
    which is the case for every odd side halved.  Wider arrays are resized
    four channels at a time there; every channel is resampled on its own,
    so the result is the same as one call per channel.  Where OpenCV
    accepts the array whole (at most four channels, or whole-number ratios
    on both axes) this is exactly one ``cv2.resize`` call.

    Parameters
    ----------
    image : ndarray, shape (H, W) or (H, W, C)
        Any dtype OpenCV can resize (float32, uint8, ...); not modified.
    size : (int, int)
        ``(width, height)`` of the result, the order of ``cv2.resize``.

    Returns
    -------
    out : ndarray, shape (height, width) or (height, width, C), same dtype
        A new array; a trailing channel axis is kept even when ``C == 1``.

    Raises
    ------
    ValueError
        If ``image`` is not 2-D or 3-D or is empty, or ``size`` is not two
        positive integers.
    """
    image = np.asarray(image)
    if image.ndim not in (2, 3) or image.size == 0:
        raise ValueError(f"image must have shape (H, W) or (H, W, C), got {image.shape}.")
    try:
        width, height = size
    except (TypeError, ValueError):
        raise ValueError(f"size must be (width, height), got {size!r}.") from None
    width = _check_positive_int(width, "size width")
    height = _check_positive_int(height, "size height")
    src_h, src_w = image.shape[:2]
    channels = 1 if image.ndim == 2 else image.shape[2]
    whole_ratios = src_w % width == 0 and src_h % height == 0
    shape = (height, width) + image.shape[2:]
    if channels <= _AREA_CHANNELS or (whole_ratios and channels <= _CV_CN_MAX):
        out = cv2.resize(np.ascontiguousarray(image), (width, height),
                         interpolation=cv2.INTER_AREA)
        return out.reshape(shape)
    out = np.empty(shape, image.dtype)
    for start in range(0, channels, _AREA_CHANNELS):
        chunk = np.ascontiguousarray(image[..., start:start + _AREA_CHANNELS])
        part = cv2.resize(chunk, (width, height), interpolation=cv2.INTER_AREA)
        out[..., start:start + _AREA_CHANNELS] = part.reshape((height, width, -1))
    return out


def check_image(image):
    """Validate an engine image and return it as float32.

    Every engine function that takes a photo checks it here, so they all
    accept and refuse the same images with the same error.

    Parameters
    ----------
    image : (H, W, 3) ndarray
        RGB values in [0, 1], of a floating-point dtype (convert 8- or 16-bit
        images with :func:`to_float`).

    Returns
    -------
    (H, W, 3) float32 ndarray
        ``image`` itself when it already is float32 (not copied).

    Raises
    ------
    ImageError
        If it is not an array of that shape and a floating-point dtype, or a
        value is not finite or outside [0, 1].
    """
    if not isinstance(image, np.ndarray):
        raise ImageError(f"image must be a numpy array, got {type(image).__name__}")
    if image.ndim != 3 or image.shape[2] != 3 or min(image.shape[:2]) < 1:
        raise ImageError(f"image must have shape (H, W, 3), got {image.shape}")
    if not np.issubdtype(image.dtype, np.floating):
        raise ImageError(f"image must be float in [0, 1] (see painter.to_float), got dtype "
                         f"{image.dtype}")
    image = image.astype(np.float32, copy=False)
    if not np.isfinite(image).all() or image.min() < 0 or image.max() > 1:
        raise ImageError("image values must be finite and lie in [0, 1]")
    return image
