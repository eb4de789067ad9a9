"""Video input and output: clips in, MP4 and PNG frames out.

A clip enters the engine through :func:`load_video` only, with the same
manners as images (:mod:`painter.imageio`): every limit is checked on what
the container *declares* before anything is decoded, and again while
decoding, since headers lie (decoding stops at the first frame past the
cap).  Accepted sources:

* a video file or its bytes: MP4, WebM, MOV (anything OpenCV's FFmpeg
  opens, through :class:`cv2.VideoCapture`), and animated GIF (Pillow);
* a folder of frames or a zip of frames (PNG, JPEG, WebP, BMP, TIFF; in
  name order), each frame passing :mod:`painter.imageio`'s guards;
* a still image, which becomes a clip of ``still_frames`` identical frames.

Output: :func:`write_video` writes an MP4, H.264 (``avc1``) where the
wheel's FFmpeg has an encoder for it and MPEG-4 Part 2 (``mp4v``) otherwise,
and says which; :func:`frames_zip` packs a PNG frame sequence.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import os
import tempfile
import zipfile
from dataclasses import dataclass

import cv2
import numpy as np
from PIL import Image, ImageSequence

from ..errors import (
    ImageError,
    PainterError,
    UnsupportedVideoFormat,
    VideoDecodeError,
    VideoError,
    VideoTooLarge,
)
from ..imageio import encode_png, inspect_image, load_image, resized_shape, to_uint8

__all__ = ["VideoLimits", "VideoInfo", "Clip", "load_video", "probe_video", "still_clip",
           "write_video", "frames_zip", "VIDEO_CODECS", "FRAME_SUFFIXES"]

#: Codecs :func:`write_video` tries, in order: H.264, then MPEG-4 Part 2.
VIDEO_CODECS = ("avc1", "mp4v")
#: File names read as frames in a folder or zip.
FRAME_SUFFIXES = (".png", ".jpg", ".jpeg", ".webp", ".bmp", ".tif", ".tiff")
_IMAGE_MAGIC = (b"\x89PNG", b"\xff\xd8\xff", b"BM", b"II*\x00", b"MM\x00*")
_DEFAULT_FPS = 24.0


@dataclass(frozen=True)
class VideoLimits:
    """Caps on a clip, checked before decoding (declared) and while decoding.

    Attributes
    ----------
    max_frames : int
        Most frames accepted.
    max_seconds : float
        Longest duration, ``frames / fps``.
    max_pixels : int
        Largest ``width * height`` of one frame.
    max_pixels_per_second : float
        Largest ``width * height * fps``: the decoding and painting rate.
    """

    max_frames: int = 900
    max_seconds: float = 120.0
    max_pixels: int = 1920 * 1080
    max_pixels_per_second: float = 1920 * 1080 * 30.0

    def __post_init__(self):
        for name in ("max_frames", "max_seconds", "max_pixels", "max_pixels_per_second"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or isinstance(value, bool) or value <= 0:
                raise VideoError(f"{name} must be a positive number, got {value!r}")

    def check(self, *, width, height, frames, fps, declared=True):
        """Raise :class:`VideoTooLarge` if a clip of this size is over a limit."""
        what = "declares" if declared else "has"
        if width * height > self.max_pixels:
            raise VideoTooLarge(f"the clip {what} {width}x{height} frames, more than the "
                                f"{self.max_pixels} pixels allowed per frame")
        if frames > self.max_frames:
            raise VideoTooLarge(f"the clip {what} {frames} frames, more than the "
                                f"{self.max_frames} allowed")
        if fps > 0 and frames / fps > self.max_seconds:
            raise VideoTooLarge(f"the clip {what} {frames / fps:.1f} s, longer than the "
                                f"{self.max_seconds:g} s allowed")
        if width * height * fps > self.max_pixels_per_second:
            raise VideoTooLarge(f"the clip {what} {width}x{height} at {fps:g} fps, more than "
                                f"the {self.max_pixels_per_second:.0f} pixels per second "
                                "allowed")


@dataclass(frozen=True)
class VideoInfo:
    """What a clip declares: ``width``, ``height``, ``frames``, ``fps`` and its ``kind``
    (``"video"``, ``"gif"``, ``"frames"`` or ``"still"``) and ``codec`` (FourCC or format)."""

    width: int
    height: int
    frames: int
    fps: float
    kind: str
    codec: str = ""

    def to_dict(self):
        return {"width": self.width, "height": self.height, "frames": self.frames,
                "fps": self.fps, "kind": self.kind, "codec": self.codec,
                "duration": round(self.frames / self.fps, 3) if self.fps else None}


class Clip:
    """Decoded frames of a clip.

    Parameters
    ----------
    frames : (T, H, W, 3) uint8 ndarray
        RGB frames (kept as 8 bits: a minute at 640 x 360 is 1 GB as floats).
    fps : float
        Frames per second (> 0).
    info : VideoInfo, optional
        What the source declared.
    """

    def __init__(self, frames, *, fps, info=None):
        frames = np.asarray(frames)
        if frames.ndim != 4 or frames.shape[-1] != 3 or frames.dtype != np.uint8:
            raise VideoError(f"frames must be a (T, H, W, 3) uint8 array, got "
                             f"{frames.shape} {frames.dtype}")
        if len(frames) == 0:
            raise VideoDecodeError("the clip has no frame")
        if not np.isfinite(fps) or fps <= 0:
            raise VideoError(f"fps must be a positive number, got {fps!r}")
        self.frames = frames
        self.fps = float(fps)
        self.info = info
        self._digest = None

    @classmethod
    def from_float(cls, frames, *, fps):
        """A clip from float frames in [0, 1] (a sequence of (H, W, 3) arrays)."""
        return cls(np.stack([to_uint8(np.asarray(f, np.float32)) for f in frames]), fps=fps)

    def __len__(self):
        return len(self.frames)

    @property
    def shape(self):
        """``(H, W)`` of every frame."""
        return tuple(self.frames.shape[1:3])

    def frame(self, index):
        """Frame ``index`` as an (H, W, 3) float32 image in [0, 1]."""
        return self.frames[index].astype(np.float32) * np.float32(1 / 255)

    def digest(self):
        """A hex digest of the pixels and frame rate: the key of the clip's stored flow."""
        if self._digest is None:
            h = hashlib.blake2b(digest_size=16)
            h.update(np.asarray(self.frames.shape, np.int64).tobytes())
            h.update(np.float64(self.fps).tobytes())
            h.update(np.ascontiguousarray(self.frames).data)
            self._digest = h.hexdigest()
        return self._digest

    def resized(self, max_size):
        """The clip with every frame shrunk so its longest side is at most ``max_size``."""
        h, w = self.shape
        nh, nw = resized_shape((h, w), max_size)
        if (nh, nw) == (h, w):
            return self
        frames = np.stack([cv2.resize(f, (nw, nh), interpolation=cv2.INTER_AREA)
                           for f in self.frames])
        return Clip(frames, fps=self.fps, info=self.info)

    def __repr__(self):
        h, w = self.shape
        return f"Clip({len(self)} frames, {w}x{h}, {self.fps:g} fps)"


def still_clip(image, frames, *, fps=_DEFAULT_FPS):
    """A clip of ``frames`` identical copies of a still ``image`` ((H, W, 3) float32)."""
    if isinstance(frames, bool) or not isinstance(frames, (int, np.integer)) or frames < 1:
        raise VideoError(f"still_frames must be a positive integer, got {frames!r}")
    frame = to_uint8(np.asarray(image, np.float32))
    return Clip(np.repeat(frame[None], int(frames), axis=0), fps=fps,
                info=VideoInfo(frame.shape[1], frame.shape[0], int(frames), float(fps), "still"))


# ------------------------------------------------------------------ input
def _read_source(source):
    """(bytes or None, path or None) of a source."""
    if isinstance(source, (bytes, bytearray, memoryview)):
        data = bytes(source)
        if not data:
            raise UnsupportedVideoFormat("empty video data")
        return data, None
    if isinstance(source, (str, os.PathLike)):
        path = os.fspath(source)
        if not os.path.exists(path):
            raise VideoDecodeError(f"no such file or folder: {path!r}")
        return None, path
    raise VideoError(f"a clip is bytes, a path or a folder, got {type(source).__name__}")


def _head(data, path):
    if data is not None:
        return data[:16]
    with open(path, "rb") as fh:
        return fh.read(16)


def _kind(head):
    if head.startswith(b"PK\x03\x04") or head.startswith(b"PK\x05\x06"):
        return "zip"
    if head.startswith((b"GIF87a", b"GIF89a")):
        return "gif"
    if head.startswith(_IMAGE_MAGIC) or (head[:4] == b"RIFF" and head[8:12] == b"WEBP"):
        return "image"
    return "video"


def _check_frame_count(n, limits):
    if n > limits.max_frames:
        raise VideoTooLarge(f"the clip has more than {limits.max_frames} frames")


def _fit(frames, max_size):
    return frames if max_size is None else frames.resized(max_size)


def _frames_from_images(named, limits, fps, kind):
    """Decode (name, bytes-or-path) frames after checking every header."""
    if not named:
        raise VideoDecodeError("the folder or zip holds no frame (PNG, JPEG, WebP, BMP or "
                               "TIFF files)")
    _check_frame_count(len(named), limits)
    first = None
    for name, src in named:
        try:
            info = inspect_image(src, max_pixels=limits.max_pixels)
        except ImageError as exc:
            raise VideoDecodeError(f"frame {name!r}: {exc}") from None
        if first is None:
            first = info
            limits.check(width=info.width, height=info.height, frames=len(named), fps=fps)
        elif (info.width, info.height) != (first.width, first.height):
            raise VideoDecodeError(f"frame {name!r} is {info.width}x{info.height}, the first "
                                   f"frame {first.width}x{first.height}")
    frames = np.empty((len(named), first.height, first.width, 3), np.uint8)
    for i, (name, src) in enumerate(named):
        try:
            frames[i] = to_uint8(load_image(src, max_pixels=limits.max_pixels))
        except ImageError as exc:
            raise VideoDecodeError(f"frame {name!r}: {exc}") from None
    return Clip(frames, fps=fps, info=VideoInfo(first.width, first.height, len(named), fps,
                                                kind, first.format))


def _from_folder(path, limits, fps):
    names = sorted(n for n in os.listdir(path) if n.lower().endswith(FRAME_SUFFIXES))
    _check_frame_count(len(names), limits)
    return _frames_from_images([(n, os.path.join(path, n)) for n in names], limits, fps,
                               "frames")


def _from_zip(data, path, limits, fps):
    try:
        with zipfile.ZipFile(io.BytesIO(data) if data is not None else path) as zf:
            members = sorted((i for i in zf.infolist()
                              if not i.is_dir() and i.filename.lower().endswith(FRAME_SUFFIXES)
                              and not os.path.basename(i.filename).startswith(".")),
                             key=lambda i: i.filename)
            _check_frame_count(len(members), limits)
            budget = limits.max_frames * limits.max_pixels * 4   # generous compressed bound
            if sum(i.file_size for i in members) > budget:
                raise VideoTooLarge("the zip's frames are larger than the limits allow")
            named = [(i.filename, zf.read(i)) for i in members]
    except zipfile.BadZipFile as exc:
        raise VideoDecodeError(f"not a readable zip of frames: {exc}") from None
    return _frames_from_images(named, limits, fps, "frames")


def _from_gif(data, path, limits, max_size):
    try:
        with Image.open(io.BytesIO(data) if data is not None else path, formats=["GIF"]) as im:
            n = getattr(im, "n_frames", 1)
            duration = im.info.get("duration") or 0
            fps = 1000.0 / duration if duration and duration > 0 else 10.0
            limits.check(width=im.width, height=im.height, frames=n, fps=fps)
            frames = []
            for k, frame in enumerate(ImageSequence.Iterator(im)):
                _check_frame_count(k + 1, limits)
                frames.append(np.asarray(frame.convert("RGB"), np.uint8))
            size = (im.width, im.height)
    except PainterError:
        raise
    except Exception as exc:      # Pillow's errors on truncated or corrupt GIFs vary
        raise VideoDecodeError(f"cannot decode the GIF: {exc}") from None
    return Clip(np.stack(frames), fps=fps,
                info=VideoInfo(size[0], size[1], len(frames), fps, "gif", "GIF"))


def _fourcc(cap):
    code = int(cap.get(cv2.CAP_PROP_FOURCC)) & 0xFFFFFFFF
    text = "".join(chr((code >> (8 * i)) & 0xFF) for i in range(4))
    return text if text.isprintable() and text.strip("\x00") else ""


def _container(head):
    """The container a file's first bytes name (MP4/MOV, WebM/Matroska, AVI), or None."""
    if head[4:8] in (b"ftyp", b"moov", b"mdat", b"wide", b"free"):
        return "MP4/MOV"
    if head.startswith(b"\x1a\x45\xdf\xa3"):
        return "WebM/Matroska"
    if head[:4] == b"RIFF" and head[8:12] == b"AVI ":
        return "AVI"
    return None


def _open_capture(path):
    cap = cv2.VideoCapture(path, cv2.CAP_FFMPEG)
    if not cap.isOpened():
        cap.release()
        with open(path, "rb") as fh:
            container = _container(fh.read(16))
        if container is not None:
            raise VideoDecodeError(f"the {container} file holds no frame that can be decoded: "
                                   "it is empty, truncated or corrupt, or its codec is not "
                                   "supported")
        raise UnsupportedVideoFormat(
            "not a video that can be decoded (MP4, WebM, MOV or GIF; or a folder or zip of "
            "frames): the container or codec is unknown, or the file is truncated or corrupt")
    return cap


def _capture_info(cap):
    w = int(cap.get(cv2.CAP_PROP_FRAME_WIDTH))
    h = int(cap.get(cv2.CAP_PROP_FRAME_HEIGHT))
    n = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
    fps = float(cap.get(cv2.CAP_PROP_FPS))
    if not np.isfinite(fps) or fps <= 0 or fps > 1000:
        fps = _DEFAULT_FPS
    return VideoInfo(w, h, max(n, 0), fps, "video", _fourcc(cap))


def _from_capture(path, limits):
    cap = _open_capture(path)
    try:
        info = _capture_info(cap)
        if info.width <= 0 or info.height <= 0:
            raise VideoDecodeError("the clip declares no frame size")
        limits.check(width=info.width, height=info.height, frames=info.frames, fps=info.fps)
        frames = []
        while True:
            ok, bgr = cap.read()
            if not ok:
                break
            if len(frames) >= limits.max_frames:       # frame cap + 1: the header lied
                raise VideoTooLarge(f"the clip has more than {limits.max_frames} frames")
            if bgr.shape[:2] != (info.height, info.width):
                raise VideoDecodeError(f"frame {len(frames)} is {bgr.shape[1]}x{bgr.shape[0]}, "
                                       f"the clip declares {info.width}x{info.height}")
            frames.append(cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB))
    finally:
        cap.release()
    if not frames:
        raise VideoDecodeError("no frame of the clip could be decoded (zero frames, or the "
                               "file is truncated or corrupt)")
    if info.frames > 1 and len(frames) < info.frames // 2:
        raise VideoDecodeError(f"the clip is truncated: it declares {info.frames} frames but "
                               f"only {len(frames)} decode")
    limits.check(width=info.width, height=info.height, frames=len(frames), fps=info.fps,
                 declared=False)
    return Clip(np.stack(frames), fps=info.fps,
                info=VideoInfo(info.width, info.height, len(frames), info.fps, "video",
                               info.codec))


def _with_path(data, path, fn):
    """Run ``fn(path)`` on a real file: OpenCV decodes files, not bytes."""
    if path is not None:
        return fn(path)
    fd, tmp = tempfile.mkstemp(suffix=".video")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        return fn(tmp)
    finally:
        os.unlink(tmp)


def load_video(source, *, limits=None, max_size=None, fps=None, still_frames=24):
    """Decode a clip.

    Parameters
    ----------
    source : bytes, str or os.PathLike
        A video file (MP4, WebM, MOV, GIF) or its bytes, a folder of frames,
        a zip of frames (bytes or path) or a still image.
    limits : VideoLimits, optional
        Caps checked on the declared size before decoding and on the decoded
        frames (default :class:`VideoLimits`).
    max_size : int, optional
        Shrink every frame so that its longest side is at most this.
    fps : float, optional
        Frame rate of a folder, zip or still image (default 24); a video's
        own rate is kept.
    still_frames : int, optional
        Frames of the clip made from a still image.

    Returns
    -------
    Clip

    Raises
    ------
    UnsupportedVideoFormat
        Empty data, or bytes that are neither a video OpenCV can open nor
        frames nor an image.
    VideoTooLarge
        Over a limit (declared, or found while decoding).
    VideoDecodeError
        Missing file, zero frames, a truncated or corrupt clip, frames of
        different sizes.
    """
    limits = VideoLimits() if limits is None else limits
    if not isinstance(limits, VideoLimits):
        raise VideoError(f"limits must be a VideoLimits, got {type(limits).__name__}")
    rate = _DEFAULT_FPS if fps is None else float(fps)
    if not np.isfinite(rate) or rate <= 0:
        raise VideoError(f"fps must be a positive number, got {fps!r}")
    data, path = _read_source(source)
    if path is not None and os.path.isdir(path):
        return _fit(_from_folder(path, limits, rate), max_size)
    kind = _kind(_head(data, path))
    if kind == "zip":
        return _fit(_from_zip(data, path, limits, rate), max_size)
    if kind == "gif":
        clip = _from_gif(data, path, limits, max_size)
        if len(clip) == 1:
            return _fit(still_clip(clip.frame(0), still_frames, fps=rate), max_size)
        return _fit(clip, max_size)
    if kind == "image":
        try:
            info = inspect_image(data if data is not None else path,
                                 max_pixels=limits.max_pixels)
            limits.check(width=info.width, height=info.height, frames=still_frames, fps=rate)
            image = load_image(data if data is not None else path, max_pixels=limits.max_pixels)
        except ImageError as exc:
            raise VideoDecodeError(f"still image: {exc}") from None
        return _fit(still_clip(image, still_frames, fps=rate), max_size)
    return _fit(_with_path(data, path, lambda p: _from_capture(p, limits)), max_size)


def probe_video(source, *, limits=None):
    """What a video file declares, without decoding its frames (containers via
    OpenCV; GIFs, folders and zips via their headers).  Checks the limits.

    Returns
    -------
    VideoInfo
    """
    limits = VideoLimits() if limits is None else limits
    data, path = _read_source(source)
    if path is not None and os.path.isdir(path) or _kind(_head(data, path)) != "video":
        clip = load_video(source, limits=limits)
        return clip.info
    def probe(p):
        cap = _open_capture(p)
        try:
            info = _capture_info(cap)
        finally:
            cap.release()
        limits.check(width=info.width, height=info.height, frames=info.frames, fps=info.fps)
        return info
    return _with_path(data, path, probe)


# ----------------------------------------------------------------- output
@contextlib.contextmanager
def _quiet_stderr():
    """Silence FFmpeg's own messages (written to fd 2) while an encoder is tried."""
    try:
        saved = os.dup(2)
    except OSError:
        yield
        return
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 2)
            yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def _open_writer(path, fps, size):
    for i, codec in enumerate(VIDEO_CODECS):
        with _quiet_stderr() if i < len(VIDEO_CODECS) - 1 else contextlib.nullcontext():
            writer = cv2.VideoWriter(path, cv2.VideoWriter_fourcc(*codec), float(fps), size)
        if writer.isOpened():
            return writer, codec
        writer.release()
    raise VideoError(f"cannot open an MP4 writer for {path!r} (tried {', '.join(VIDEO_CODECS)})")


class VideoSink:
    """Write frames to an MP4 one at a time; :attr:`codec` says which codec was used
    (``"avc1"`` H.264 when the wheel's FFmpeg has it, else ``"mp4v"``)."""

    def __init__(self, path, *, fps):
        self.path = os.fspath(path)
        self.fps = float(fps)
        self.codec = None
        self.frames = 0
        self._writer = None

    def write(self, frame):
        """Append an (H, W, 3) float32 frame in [0, 1] (or uint8)."""
        frame = np.asarray(frame)
        u8 = frame if frame.dtype == np.uint8 else to_uint8(frame.astype(np.float32))
        if self._writer is None:
            self._writer, self.codec = _open_writer(self.path, self.fps,
                                                    (u8.shape[1], u8.shape[0]))
        self._writer.write(cv2.cvtColor(u8, cv2.COLOR_RGB2BGR))
        self.frames += 1

    def close(self):
        if self._writer is not None:
            self._writer.release()
            self._writer = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def write_video(frames, path, *, fps):
    """Write frames ((H, W, 3) float32 or uint8, an iterable) to an MP4 at ``path``.

    Returns
    -------
    str
        The codec used: ``"avc1"`` (H.264) or ``"mp4v"`` (MPEG-4 Part 2).
    """
    with VideoSink(path, fps=fps) as sink:
        for frame in frames:
            sink.write(frame)
    if sink.codec is None:
        raise VideoError("no frame to write")
    return sink.codec


def frames_zip(frames, *, prefix="frame_"):
    """Zip PNG frames: ``frames`` yields (H, W, 3) float32 images or PNG bytes.

    Returns
    -------
    bytes
        A zip (stored, PNGs are compressed already) of ``frame_000000.png`` ...;
        every entry dated 1980-01-01, so the same frames give the same bytes.
    """
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_STORED) as zf:
        for i, frame in enumerate(frames):
            png = frame if isinstance(frame, (bytes, bytearray)) else encode_png(frame)
            entry = zipfile.ZipInfo(f"{prefix}{i:06d}.png", date_time=(1980, 1, 1, 0, 0, 0))
            zf.writestr(entry, bytes(png), compress_type=zipfile.ZIP_STORED)
    return buf.getvalue()
