"""Tests for painter.imageio: decoding guards, conversions, PNG output, resizing."""

import io
import pathlib
import struct
import tracemalloc
import zipfile
import zlib
from pathlib import Path

import cv2
import numpy as np
import PIL
import pytest
from hostile_files import ReadSpy, gif_frames, tiff_pages, tiff_strips
from PIL import Image, ImageCms, ImageFile, PngImagePlugin
from skimage import data

from painter import imageio
from painter.errors import (
    ImageDecodeError,
    ImageError,
    ImageTooLarge,
    PainterError,
    UnsupportedImageFormat,
)
from painter.imageio import (
    ImageInfo,
    check_upload,
    encode_png,
    inspect_image,
    load_image,
    normalize_upload,
    resize_area,
    resize_to_max,
    resized_shape,
    to_float,
    to_uint8,
)

GRACE_HOPPER = pathlib.Path(__file__).parent / "data" / "grace_hopper.jpg"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
PILLOW_VERSION = tuple(int(part) for part in PIL.__version__.split(".")[:2])


def encode(image, fmt, **params):
    """Encode a uint8 array or PIL image with Pillow, in memory."""
    if isinstance(image, np.ndarray):
        image = Image.fromarray(image)
    buffer = io.BytesIO()
    image.save(buffer, fmt, **params)
    return buffer.getvalue()


def png_chunk(kind, payload):
    crc = struct.pack(">I", zlib.crc32(kind + payload))
    return struct.pack(">I", len(payload)) + kind + payload + crc


def crafted_png(width, height, extra=b""):
    """A PNG whose IHDR declares width x height, with a tiny IDAT (correct CRCs)."""
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (
        PNG_SIGNATURE
        + png_chunk(b"IHDR", ihdr)
        + extra
        + png_chunk(b"IDAT", zlib.compress(b"\0" * 64))
        + png_chunk(b"IEND", b"")
    )


GRACE_HOPPER = Path(__file__).parent / "data" / "grace_hopper.jpg"


def assert_bare_png(png):
    """The PNG holds nothing but IHDR, IDAT... and IEND (no metadata chunks)."""
    assert png.startswith(PNG_SIGNATURE)
    kinds, pos = [], len(PNG_SIGNATURE)
    while pos < len(png):
        (length,) = struct.unpack(">I", png[pos : pos + 4])
        kinds.append(png[pos + 4 : pos + 8].decode("ascii"))
        pos += 12 + length
    assert kinds[0] == "IHDR" and kinds[-1] == "IEND"
    assert set(kinds[1:-1]) == {"IDAT"}


def decode_png(png):
    return np.asarray(Image.open(io.BytesIO(png)))


@pytest.fixture(scope="module")
def astronaut():
    return data.astronaut()


@pytest.fixture(scope="module")
def chelsea():
    return data.chelsea()


# -- decoding ---------------------------------------------------------------


@pytest.mark.parametrize(
    "fmt, params, exact",
    [
        ("PNG", {}, True),
        ("BMP", {}, True),
        ("TIFF", {}, True),
        ("TIFF", {"compression": "tiff_lzw"}, True),
        ("WEBP", {"lossless": True}, True),
        ("WEBP", {"quality": 90}, False),
        ("JPEG", {"quality": 95}, False),
    ],
)
def test_roundtrip_formats(chelsea, fmt, params, exact):
    image = load_image(encode(chelsea, fmt, **params))
    assert image.shape == chelsea.shape
    assert image.dtype == np.float32
    assert 0.0 <= image.min() and image.max() <= 1.0
    if exact:
        np.testing.assert_array_equal(to_uint8(image), chelsea)
    else:
        assert np.abs(image - to_float(chelsea)).mean() < 0.03


def test_gif_first_frame_only():
    red = np.zeros((6, 8, 3), np.uint8)
    red[..., 0] = 255
    blue = np.zeros_like(red)
    blue[..., 2] = 255
    frames = [Image.fromarray(blue), Image.fromarray(red[..., ::-1] // 2)]
    gif = encode(Image.fromarray(red), "GIF", save_all=True, append_images=frames)
    info = inspect_image(gif)
    assert info == ImageInfo("GIF", 8, 6, 3)
    np.testing.assert_array_equal(to_uint8(load_image(gif)), red)


def test_sources_bytes_path_file(tmp_path, astronaut):
    png = encode(astronaut, "PNG")
    path = tmp_path / "astronaut.png"
    path.write_bytes(png)
    expected = load_image(png)
    assert expected.shape == (512, 512, 3)
    np.testing.assert_array_equal(load_image(path), expected)
    np.testing.assert_array_equal(load_image(str(path)), expected)
    np.testing.assert_array_equal(load_image(bytearray(png)), expected)
    with open(path, "rb") as handle:
        np.testing.assert_array_equal(load_image(handle), expected)
        assert not handle.closed


def test_missing_path_names_the_path(tmp_path):
    missing = tmp_path / "nowhere.png"
    with pytest.raises(ImageDecodeError, match="nowhere.png"):
        load_image(missing)
    with pytest.raises(ImageDecodeError):
        inspect_image(str(tmp_path))


def test_source_of_wrong_type():
    with pytest.raises(TypeError, match="source"):
        load_image(42)


def test_exif_orientation_applied():
    stored = np.zeros((20, 40, 3), np.uint8)
    stored[:, :20] = (255, 0, 0)  # left half red
    stored[:, 20:] = (0, 0, 255)  # right half blue
    exif = Image.Exif()
    exif[0x0112] = 6  # display = stored rotated 90 degrees clockwise
    jpeg = encode(stored, "JPEG", quality=95, exif=exif)

    assert inspect_image(jpeg) == ImageInfo("JPEG", 40, 20, 1)
    image = load_image(jpeg)
    assert image.shape == (40, 20, 3)
    top, bottom = image[:16].mean(axis=(0, 1)), image[24:].mean(axis=(0, 1))
    assert top[0] > 0.9 and top[2] < 0.1  # left went to the top
    assert bottom[2] > 0.9 and bottom[0] < 0.1

    png, width, height = normalize_upload(jpeg)
    assert (width, height) == (20, 40)
    assert Image.open(io.BytesIO(png)).size == (20, 40)


def test_rgba_composited_over_white():
    rgba = np.zeros((2, 3, 4), np.uint8)
    rgba[0, 0] = (255, 0, 0, 255)  # opaque red
    rgba[0, 1] = (0, 255, 0, 0)  # fully transparent
    rgba[0, 2] = (0, 0, 0, 128)  # half-transparent black
    rgba[1] = (0, 0, 255, 255)
    image = load_image(encode(rgba, "PNG"))
    assert image.shape == (2, 3, 3)
    np.testing.assert_allclose(image[0, 0], [1, 0, 0])
    np.testing.assert_allclose(image[0, 1], [1, 1, 1])
    np.testing.assert_allclose(image[0, 2], [0.5, 0.5, 0.5], atol=1 / 255)
    np.testing.assert_allclose(image[1], [[0, 0, 1]] * 3)


def test_palette_transparency_over_white():
    palette_image = Image.new("P", (4, 4), 0)
    palette_image.putpalette([0, 0, 0, 255, 0, 0] + [0] * 762)
    palette_image.putpixel((0, 0), 1)
    png = encode(palette_image, "PNG", transparency=0)
    image = load_image(png)
    np.testing.assert_allclose(image[0, 0], [1, 0, 0])
    np.testing.assert_allclose(image[3, 3], [1, 1, 1])


@pytest.mark.parametrize(
    "mode, fmt",
    [
        ("1", "PNG"), ("L", "PNG"), ("LA", "PNG"), ("P", "GIF"), ("I;16", "PNG"),
        ("I;16", "TIFF"), ("I", "TIFF"), ("F", "TIFF"), ("CMYK", "JPEG"), ("CMYK", "TIFF"),
        ("YCbCr", "TIFF"), ("LA", "WEBP"),
    ],
)
def test_modes_become_float_rgb(mode, fmt):
    data = encode(Image.new(mode, (5, 3)), fmt)
    if (mode, fmt) == ("YCbCr", "TIFF") and PILLOW_VERSION < (13, 0):
        # Pillow before 13 cannot read back its own uncompressed YCbCr TIFFs
        # (at any size): the engine reports them as undecodable, no crash.
        with pytest.raises(ImageDecodeError):
            load_image(data)
        return
    image = load_image(data)
    assert image.shape == (3, 5, 3)
    assert image.dtype == np.float32
    assert 0.0 <= image.min() and image.max() <= 1.0


def test_sixteen_bit_grayscale_keeps_precision():
    gray = np.array([[0, 1, 32768, 65535]], np.uint16)
    image = load_image(encode(Image.fromarray(gray), "PNG"))
    np.testing.assert_allclose(image[0, :, 0], gray[0] / 65535, rtol=1e-6)
    np.testing.assert_array_equal(image[..., 0], image[..., 2])


def test_cmyk_white_and_black():
    cmyk = Image.new("CMYK", (2, 1), (0, 0, 0, 0))
    cmyk.putpixel((1, 0), (0, 0, 0, 255))
    image = load_image(encode(cmyk, "TIFF"))
    np.testing.assert_allclose(image[0], [[1, 1, 1], [0, 0, 0]])


# -- hostile input ----------------------------------------------------------


def _zip_with_png_header():
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as archive:
        archive.writestr("payload.txt", "not an image")
    return PNG_SIGNATURE + buffer.getvalue()


def _truncated_png():
    png = encode(data.astronaut(), "PNG")
    return png[: len(png) // 2]


HOSTILE = {
    "empty": (b"", UnsupportedImageFormat),
    "random": (np.random.default_rng(0).bytes(4096), UnsupportedImageFormat),
    "svg": (
        b'<?xml version="1.0"?><svg xmlns="http://www.w3.org/2000/svg" width="9" height="9"/>',
        UnsupportedImageFormat,
    ),
    "pdf": (b"%PDF-1.4\n1 0 obj << /Type /Catalog >> endobj\ntrailer << /Root 1 0 R >>\n%%EOF\n",
            UnsupportedImageFormat),
    "ppm (not allowed)": (encode(np.zeros((4, 4, 3), np.uint8), "PPM"), UnsupportedImageFormat),
    "ico (not allowed)": (encode(np.zeros((16, 16, 3), np.uint8), "ICO"), UnsupportedImageFormat),
    "zip with png header": (_zip_with_png_header(), UnsupportedImageFormat),
    "gif header then png": (b"GIF89a" + encode(np.zeros((4, 4, 3), np.uint8), "PNG"), ImageError),
    "zero width": (crafted_png(0, 10), UnsupportedImageFormat),
    "bomb 100000x100000": (crafted_png(100_000, 100_000), ImageTooLarge),
    "bomb 6000x5000": (crafted_png(6000, 5000), ImageTooLarge),
    "truncated png": (_truncated_png(), ImageDecodeError),
    "corrupt idat": (
        PNG_SIGNATURE
        + png_chunk(b"IHDR", struct.pack(">IIBBBBB", 64, 64, 8, 2, 0, 0, 0))
        + png_chunk(b"IDAT", b"\xff" * 100)
        + png_chunk(b"IEND", b""),
        ImageDecodeError,
    ),
}


@pytest.mark.parametrize("name", list(HOSTILE))
def test_hostile_input_rejected_with_engine_errors(name):
    payload, error = HOSTILE[name]
    tracemalloc.start()
    try:
        for function in (load_image, normalize_upload, check_upload):
            with pytest.raises(error) as caught:
                function(payload)
            assert isinstance(caught.value, PainterError)
            message = str(caught.value)
            assert message.endswith(".") and "\n" not in message
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 50 * 2**20


@pytest.mark.parametrize(
    "name", ["empty", "random", "svg", "zip with png header", "bomb 100000x100000"]
)
def test_inspect_rejects_hostile_headers(name):
    payload, error = HOSTILE[name]
    with pytest.raises(error):
        inspect_image(payload)


def test_pixel_cap_checked_before_decoding(monkeypatch, astronaut):
    def refuse(self):
        raise AssertionError("pixels decoded before the size check")

    png = encode(astronaut, "PNG")
    monkeypatch.setattr(ImageFile.ImageFile, "load", refuse)
    for function in (inspect_image, load_image, normalize_upload, check_upload):
        with pytest.raises(ImageTooLarge, match="512x512"):
            function(png, max_pixels=512 * 512 - 1)
    with pytest.raises(ImageTooLarge, match="30,000,000"):
        load_image(crafted_png(6000, 5000))


def test_pixel_cap_boundary(astronaut):
    png = encode(astronaut, "PNG")
    assert inspect_image(png, max_pixels=512 * 512).width == 512
    assert load_image(png, max_pixels=512 * 512).shape == (512, 512, 3)
    for bad in (0, -5, 2.5, True, "100"):
        with pytest.raises(ValueError, match="max_pixels"):
            load_image(png, max_pixels=bad)


def test_pillow_global_limit_untouched():
    before = Image.MAX_IMAGE_PIXELS
    with pytest.raises(ImageTooLarge):
        load_image(crafted_png(100_000, 100_000), max_pixels=10**12)
    assert Image.MAX_IMAGE_PIXELS == before


def test_absurd_frame_counts_rejected(monkeypatch):
    actl = png_chunk(b"acTL", struct.pack(">II", 1_000_000, 0))
    with pytest.raises(ImageTooLarge, match="frames"):
        inspect_image(crafted_png(4, 4, extra=actl))
    frames = [Image.new("RGB", (4, 4), (i * 60, 0, 0)) for i in range(4)]
    gif = encode(frames[0], "GIF", save_all=True, append_images=frames[1:])
    monkeypatch.setattr(imageio, "MAX_FRAMES", 3)
    with pytest.raises(ImageTooLarge, match="4 frames"):
        load_image(gif)


def test_polyglots_keep_only_the_image():
    red = np.zeros((4, 4, 3), np.uint8)
    red[..., 0] = 255
    png_with_zip = encode(red, "PNG") + _zip_with_png_header()[len(PNG_SIGNATURE) :]
    clean, width, height = normalize_upload(png_with_zip)
    assert (width, height) == (4, 4)
    assert b"PK\x03\x04" not in clean
    embedded_png = encode(np.zeros((2, 2, 3), np.uint8), "PNG")
    gif = encode(red, "GIF", comment=embedded_png)
    assert b"IHDR" in gif
    np.testing.assert_array_equal(to_uint8(load_image(gif)), red)
    clean, _, _ = normalize_upload(gif)
    assert clean.count(b"IHDR") == 1


# -- normalize_upload -------------------------------------------------------


def test_normalize_upload_strips_metadata(astronaut):
    icc = ImageCms.ImageCmsProfile(ImageCms.createProfile("sRGB")).tobytes()
    exif = Image.Exif()
    exif[0x010E] = "secret description"
    exif[0x0112] = 1
    text = PngImagePlugin.PngInfo()
    text.add_text("Comment", "secret comment")
    text.add_itxt("Author", "secret author")
    rgba = np.dstack([astronaut, np.full(astronaut.shape[:2], 200, np.uint8)])
    uploads = [
        encode(astronaut, "JPEG", exif=exif, icc_profile=icc),
        encode(rgba, "PNG", exif=exif, icc_profile=icc, pnginfo=text),
        encode(astronaut, "WEBP", exif=exif, icc_profile=icc),
        encode(astronaut, "TIFF", exif=exif),
    ]
    for upload in uploads:
        png, width, height = normalize_upload(upload)
        assert (width, height) == (512, 512)
        assert_bare_png(png)
        assert b"secret" not in png
        reopened = Image.open(io.BytesIO(png))
        assert reopened.mode == "RGB"
        assert "exif" not in reopened.info and "icc_profile" not in reopened.info
        assert not reopened.text


def test_normalize_upload_pixels_match_load_image(chelsea):
    png = encode(chelsea, "PNG")
    clean, width, height = normalize_upload(png)
    assert (width, height) == (451, 300)
    np.testing.assert_array_equal(decode_png(clean), chelsea)
    np.testing.assert_array_equal(load_image(clean), load_image(png))


# -- encode_png and dtype conversions --------------------------------------


def test_encode_png_roundtrips_uint8_exactly(astronaut):
    png = encode_png(astronaut)
    assert png == encode_png(astronaut.copy())
    assert_bare_png(png)
    np.testing.assert_array_equal(decode_png(png), astronaut)


def test_encode_png_float_gray_and_rgba(astronaut):
    as_float = to_float(astronaut)
    assert encode_png(as_float) == encode_png(as_float)
    np.testing.assert_array_equal(decode_png(encode_png(as_float)), astronaut)
    gray = np.linspace(0, 1, 12, dtype=np.float32).reshape(3, 4)
    reopened = Image.open(io.BytesIO(encode_png(gray)))
    assert reopened.mode == "L"
    np.testing.assert_array_equal(np.asarray(reopened), to_uint8(gray))
    rgba = np.zeros((2, 2, 4), np.uint8)
    assert Image.open(io.BytesIO(encode_png(rgba))).mode == "RGBA"


@pytest.mark.parametrize("level", [0, 1, 6, 9])
def test_encode_png_every_level_is_lossless_and_bare(level):
    photo = np.asarray(Image.open(GRACE_HOPPER).convert("RGB"))[:61, :83]
    rgba = np.dstack([photo, photo[..., 1]])
    for pixels, mode in ((photo, "RGB"), (rgba, "RGBA"), (photo[..., 0], "L")):
        png = encode_png(pixels, compress_level=level)
        assert png == encode_png(pixels.copy(), compress_level=level)
        assert_bare_png(png)
        reopened = Image.open(io.BytesIO(png))
        assert reopened.mode == mode and reopened.size == (83, 61)
        np.testing.assert_array_equal(np.asarray(reopened), pixels)


def test_encode_png_levels_trade_size_for_speed(astronaut):
    sizes = [len(encode_png(astronaut, compress_level=level)) for level in (0, 1, 9)]
    assert sizes[0] > sizes[1] > sizes[2]
    assert sizes[0] >= astronaut.size


@pytest.mark.parametrize(
    "bad", [np.zeros((4, 4, 2)), np.zeros(4), np.zeros((0, 4, 3)), np.zeros((2, 2, 3), np.int64)]
)
def test_encode_png_rejects_bad_arrays(bad):
    with pytest.raises(ValueError):
        encode_png(bad)


def test_to_uint8_rounds_and_clips():
    values = np.array([0.0, 0.4 / 255, 0.6 / 255, 0.5, 1.0, 1.5, -0.2, np.nan], np.float32)
    np.testing.assert_array_equal(to_uint8(values), [0, 0, 1, 128, 255, 255, 0, 0])
    np.testing.assert_array_equal(to_uint8(np.array([0, 257, 65535], np.uint16)), [0, 1, 255])
    np.testing.assert_array_equal(to_uint8(np.array([True, False])), [255, 0])


def test_to_float_scales_and_roundtrips(astronaut):
    original = astronaut.copy()
    as_float = to_float(astronaut)
    assert as_float.dtype == np.float32 and as_float.shape == astronaut.shape
    assert as_float.min() == 0.0 and as_float.max() == 1.0
    np.testing.assert_array_equal(to_uint8(as_float), astronaut)
    np.testing.assert_array_equal(astronaut, original)
    levels = np.arange(256, dtype=np.uint8)
    np.testing.assert_array_equal(to_uint8(to_float(levels)), levels)
    np.testing.assert_allclose(to_float(np.array([0, 65535], np.uint16)), [0.0, 1.0])
    assert to_float(np.array([0.25], np.float64)).dtype == np.float32


@pytest.mark.parametrize("function", [to_uint8, to_float])
def test_conversions_reject_other_dtypes(function):
    with pytest.raises(ValueError, match="int32"):
        function(np.zeros(3, np.int32))


# -- resize_to_max -----------------------------------------------------------


def test_resize_to_max_shrinks_longest_side(chelsea):
    image = to_float(chelsea)  # 300 x 451
    small = resize_to_max(image, 100)
    assert small.shape == (67, 100, 3)
    assert small.dtype == np.float32
    assert abs(small.mean() - image.mean()) < 0.01
    tall = resize_to_max(np.ones((90, 30), np.uint8), 45)
    assert tall.shape == (45, 15) and tall.dtype == np.uint8
    np.testing.assert_array_equal(tall, 1)
    assert resize_to_max(np.zeros((1000, 1, 3), np.float32), 10).shape == (10, 1, 3)
    assert resize_to_max(np.zeros((8, 8, 1), np.float32), 4).shape == (4, 4, 1)


def test_resize_to_max_never_upscales(chelsea):
    same = resize_to_max(chelsea, 451)
    assert same is not chelsea
    np.testing.assert_array_equal(same, chelsea)
    same[0, 0] = 0
    assert resize_to_max(chelsea, 10_000).shape == chelsea.shape


def test_resize_to_max_leaves_input_alone(chelsea):
    original = chelsea.copy()
    resize_to_max(chelsea, 50)
    np.testing.assert_array_equal(chelsea, original)


@pytest.mark.parametrize("shape, size", [((400, 600, 3), 160), ((451, 300, 3), 97),
                                         ((333, 517, 3), 100), ((90, 30), 45)])
def test_resize_to_max_keeps_floats_within_their_range(shape, size):
    for dtype in (np.float32, np.float64):
        for image in (np.ones(shape, dtype), np.zeros(shape, dtype),
                      np.random.default_rng(2).random(shape).astype(dtype)):
            small = resize_to_max(image, size)
            assert image.min() <= small.min() and small.max() <= image.max()
    photo = np.clip(np.random.default_rng(3).random(shape) * 1.5, 0, 1).astype(np.float32)
    if len(shape) == 3:
        imageio.check_image(resize_to_max(photo, size))    # still an engine image


@pytest.mark.parametrize("bad", [0, -3, 12.5, "64", None, True])
def test_resize_to_max_rejects_bad_max_size(bad):
    with pytest.raises(ValueError, match="max_size"):
        resize_to_max(np.zeros((4, 4, 3), np.float32), bad)


@pytest.mark.parametrize("shape", [(300, 451), (517, 333), (61, 90), (1000, 1), (7, 7)])
@pytest.mark.parametrize("max_size", [1, 16, 64, 200, 1000])
def test_resized_shape_is_the_shape_resize_to_max_gives(shape, max_size):
    """Issue 10: the studio's working size, the field previews and resize_to_max
    each rounded the reduced shape themselves; they now share resized_shape."""
    image = np.zeros(shape + (3,), np.float32)
    got = resized_shape(shape, max_size)
    assert got == resize_to_max(image, max_size).shape[:2]
    assert max(got) == min(max_size, max(shape)) and min(got) >= 1
    assert all(isinstance(side, int) for side in got)


@pytest.mark.parametrize("shape, max_size, name", [
    ((4, 4), 0, "max_size"), ((4, 4), 2.5, "max_size"), ((0, 4), 8, "shape height"),
    ((4, -1), 8, "shape width"), ((4,), 8, "shape"), (None, 8, "shape"),
    ((4.0, 4), 8, "shape height")])
def test_resized_shape_names_a_bad_value(shape, max_size, name):
    with pytest.raises(ValueError, match=name):
        resized_shape(shape, max_size)


# ------------------------------------------------------- one image check
def _engine_entry_points():
    """Every engine function that takes a photo, called on a given image."""
    import painter
    from painter.fields import field_preview
    from painter.fields.design import design_field, design_preview
    from painter.painters.segmentation import prepare
    from painter.regions import felzenszwalb, mean_shift, segment, slic

    style = painter.get_preset("van-gogh").style
    return {
        "paint": lambda im: painter.paint(im, style, seed=0),
        "segment": lambda im: segment(im),
        "mean_shift": lambda im: mean_shift(im),
        "slic": lambda im: slic(im),
        "felzenszwalb": lambda im: felzenszwalb(im),
        "segpaint.prepare": lambda im: prepare(im, max_size=16),
        "design_field": lambda im: design_field(im),
        "design_preview": lambda im: design_preview(im, max_size=16),
        "field_preview": lambda im: field_preview(
            im, np.ones(np.shape(im)[:2] + (2,), np.float32)),
    }


def _images():
    good = np.random.default_rng(0).random((9, 11, 3))
    nan = good.astype(np.float32)
    nan[2, 3, 1] = np.nan
    return {
        "float64": good,
        "float32": good.astype(np.float32),
        "float16": good.astype(np.float16),
        "uint8": to_uint8(good),
        "uint8 of 0 and 1": (good > 0.5).astype(np.uint8),
        "uint16": (good * 65535).astype(np.uint16),
        "int64": (good > 0.5).astype(np.int64),
        "bool": good > 0.5,
        "above 1": good * 2,
        "negative": good - 0.5,
        "nan": nan,
        "grey": good[..., 0],
        "rgba": np.dstack([good, np.ones((9, 11))]),
        "empty": np.zeros((0, 4, 3)),
        "list": good.tolist(),
    }


def _outcome(call, image):
    try:
        call(image)
    except Exception as exc:  # noqa: BLE001 - the outcome is what is compared
        return type(exc), str(exc)
    return None


@pytest.mark.parametrize("name, image", list(_images().items()), ids=list(_images()))
def test_engine_entry_points_accept_and_refuse_images_like_check_image(name, image):
    expected = _outcome(imageio.check_image, image)
    assert expected is None or expected[0] is ImageError
    for entry, call in _engine_entry_points().items():
        assert _outcome(call, image) == expected, (entry, name)


def test_check_image_refuses_integer_images_naming_the_dtype():
    for dtype in (np.uint8, np.uint16, np.int32, np.bool_):
        with pytest.raises(ImageError, match=np.dtype(dtype).name):
            imageio.check_image(np.zeros((4, 4, 3), dtype))
    image = np.random.default_rng(1).random((4, 4, 3))
    assert imageio.check_image(image).dtype == np.float32
    single = image.astype(np.float32)
    assert imageio.check_image(single) is single


@pytest.mark.parametrize("channels", [5, 22])
def test_resize_to_max_takes_any_channel_count_at_odd_sizes(channels):
    # 451 -> 100 is not a whole-number ratio, where OpenCV 5 resamples at
    # most four channels per call.
    image = np.random.default_rng(0).random((300, 451, channels), dtype=np.float32)
    small = resize_to_max(image, 100)
    assert small.shape == (67, 100, channels)
    np.testing.assert_allclose(small.mean(axis=(0, 1)), image.mean(axis=(0, 1)), atol=0.01)


# -- resize_area -------------------------------------------------------------

ODD_RATIO_SIZES = [((300, 451), (226, 150)), ((517, 333), (167, 259)), ((100, 151), (30, 21))]


@pytest.mark.parametrize("channels", [1, 2, 5, 8, 13, 22])
@pytest.mark.parametrize("shape, size", ODD_RATIO_SIZES)
def test_resize_area_resamples_every_channel_on_its_own(channels, shape, size):
    image = np.random.default_rng(channels).random(shape + (channels,), dtype=np.float32)
    before = image.copy()
    out = resize_area(image, size)
    assert out.shape == (size[1], size[0], channels) and out.dtype == np.float32
    np.testing.assert_array_equal(image, before)
    for c in range(channels):
        alone = cv2.resize(np.ascontiguousarray(image[..., c]), size,
                           interpolation=cv2.INTER_AREA)
        np.testing.assert_array_equal(out[..., c], alone)


@pytest.mark.parametrize("channels", [1, 3, 4, 6, 22])
def test_resize_area_is_opencv_where_opencv_takes_the_array(channels):
    # Whole-number ratios take any channel count in OpenCV, and at most four
    # channels take any ratio: there, the result is OpenCV's own, bit for bit.
    image = np.random.default_rng(1).random((96, 128, channels), dtype=np.float32)
    cases = [(64, 48), (32, 24)] + ([(45, 31)] if channels <= 4 else [])
    for size in cases:
        expected = cv2.resize(image, size, interpolation=cv2.INTER_AREA)
        np.testing.assert_array_equal(resize_area(image, size),
                                      expected.reshape(resize_area(image, size).shape))


def test_resize_area_keeps_2d_and_trailing_axes_and_dtype():
    gray = np.arange(35 * 23, dtype=np.uint8).reshape(35, 23)
    assert resize_area(gray, (11, 17)).shape == (17, 11)
    assert resize_area(gray, (11, 17)).dtype == np.uint8
    single = np.ones((35, 23, 1), np.float32)
    np.testing.assert_array_equal(resize_area(single, (11, 17)), np.ones((17, 11, 1)))
    wide = np.ones((35, 23, 7), np.uint8) * np.arange(7, dtype=np.uint8)
    np.testing.assert_array_equal(resize_area(wide, (11, 17)), wide[:17, :11])


@pytest.mark.parametrize("bad", [(0, 4), (4, -1), (2.5, 4), "4x4", (4,), None])
def test_resize_area_rejects_bad_sizes(bad):
    with pytest.raises(ValueError, match="size"):
        resize_area(np.zeros((8, 8, 6), np.float32), bad)


@pytest.mark.parametrize("bad", [np.zeros((0, 4, 6)), np.zeros(5), np.zeros((2, 2, 2, 2))])
def test_resize_area_rejects_bad_images(bad):
    with pytest.raises(ValueError, match="shape"):
        resize_area(bad, (2, 2))


# ------------------------------------------------ frame counting with a cap
@pytest.fixture
def no_pillow_frame_walk(monkeypatch):
    """Pillow's n_frames walks every TIFF/GIF frame: make it fail if used."""
    from PIL import GifImagePlugin, TiffImagePlugin

    def walk(self):
        raise AssertionError("n_frames was read")

    for cls in (TiffImagePlugin.TiffImageFile, GifImagePlugin.GifImageFile):
        monkeypatch.setattr(cls, "n_frames", property(walk))


@pytest.mark.parametrize("make, frame_bytes", [(tiff_pages, 106), (gif_frames, 15)])
def test_many_frames_are_refused_after_counting_cap_plus_one(no_pillow_frame_walk, make,
                                                             frame_bytes):
    data = make(5_000)
    spy = ReadSpy(data)
    with pytest.raises(ImageTooLarge, match="at least 101 frames, more than the limit of 100"):
        inspect_image(spy, max_frames=100)
    # Only the headers of the first 101 frames were read, not the file.
    assert spy.furthest <= 32 + 102 * frame_bytes < len(data) // 40
    with pytest.raises(ImageTooLarge, match="frames"):
        load_image(make(5_000))                     # the default cap, MAX_FRAMES


@pytest.mark.parametrize("make", [tiff_pages, gif_frames])
def test_frame_counts_within_the_cap_are_exact(no_pillow_frame_walk, make):
    for n in (1, 3, 100):
        assert inspect_image(make(n), max_frames=100).frames == n
    assert load_image(make(100), max_frames=100).shape == (1, 1, 3)


def test_count_frames_matches_pillow_and_stops_at_loops():
    from painter.imageio import count_frames

    frames = [Image.new("RGB", (5, 3), (i * 40, 0, 0)) for i in range(6)]
    for fmt in ("TIFF", "GIF", "PNG", "WEBP"):
        with Image.open(io.BytesIO(encode(frames[0], fmt, save_all=True,
                                          append_images=frames[1:]))) as im:
            assert count_frames(im, cap=100) == im.n_frames == 6
            assert count_frames(im, cap=2) == 3
    # An IFD pointing back to the first: a loop, counted once.
    looped = bytearray(tiff_pages(2))
    looped[-4:] = struct.pack("<I", 9)
    assert inspect_image(bytes(looped)).frames == 2


def test_a_tiff_of_too_many_strips_is_refused_before_pillow_reads_them(monkeypatch):
    from PIL import TiffImagePlugin

    assert load_image(tiff_strips(50)).shape == (50, 1, 3)
    monkeypatch.setattr(imageio, "MAX_TILES", 40)
    opened = []
    monkeypatch.setattr(TiffImagePlugin.TiffImageFile, "_open",
                        lambda self: opened.append(1) or (_ for _ in ()).throw(SyntaxError))
    for source in (tiff_strips(50), ReadSpy(tiff_strips(50))):
        with pytest.raises(ImageTooLarge, match="50 strips or tiles"):
            load_image(source)
    assert opened == []                    # refused from the IFD, before Pillow parsed it


@pytest.mark.parametrize("bad", [0, -1, 2.5, True])
def test_max_frames_must_be_positive(bad):
    with pytest.raises(ValueError, match="max_frames"):
        inspect_image(gif_frames(1), max_frames=bad)


# -- check_upload -----------------------------------------------------------


def _jpeg_with_orientation(pixels, orientation):
    exif = Image.Exif()
    exif[0x0112] = orientation
    buffer = io.BytesIO()
    Image.fromarray(pixels).save(buffer, format="JPEG", exif=exif.tobytes(), quality=95)
    return buffer.getvalue()


def test_check_upload_reports_the_oriented_size_and_a_small_thumbnail():
    photo = np.asarray(Image.open(GRACE_HOPPER).convert("RGB"))
    jpeg = _jpeg_with_orientation(photo, 6)
    checked = check_upload(jpeg, thumbnail_size=101)
    assert (checked.format, checked.media_type, checked.orientation) == ("JPEG", "image/jpeg", 6)
    h, w = photo.shape[:2]
    assert (checked.width, checked.height) == (h, w)           # turned a quarter
    assert checked.browser_ready
    thumb = load_image(checked.thumbnail)
    assert max(thumb.shape[:2]) == 101 and thumb.shape[0] < thumb.shape[1]
    # The thumbnail is the oriented photo, reduced.
    oriented = resize_area(load_image(jpeg), thumb.shape[:2][::-1])
    assert np.abs(thumb - oriented).mean() < 0.03


def test_check_upload_rotated_png_is_not_browser_ready():
    pixels = np.zeros((20, 40, 3), np.uint8)
    exif = Image.Exif()
    exif[0x0112] = 8
    buffer = io.BytesIO()
    Image.fromarray(pixels).save(buffer, format="PNG", exif=exif.tobytes())
    checked = check_upload(buffer.getvalue())
    assert (checked.width, checked.height, checked.orientation) == (20, 40, 8)
    assert not checked.browser_ready
    assert check_upload(encode_png(pixels)).browser_ready


def test_check_upload_thumbnail_size_is_checked(astronaut):
    with pytest.raises(ValueError, match="thumbnail_size"):
        check_upload(encode(astronaut, "PNG"), thumbnail_size=0)
