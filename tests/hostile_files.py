"""Hostile image files, built byte by byte in memory (small, fast to make).

``tiff_pages(n)``: a TIFF of ``n`` one-pixel pages (every IFD is 106 bytes);
``gif_frames(n)``: a GIF of ``n`` one-pixel frames (15 bytes each);
``tiff_strips(rows)``: a 1-pixel-wide TIFF of ``rows`` one-row strips.
``ReadSpy`` is a file object that records how far into the file anything read.
"""

from __future__ import annotations

import io
import struct

__all__ = ["tiff_pages", "gif_frames", "tiff_strips", "ReadSpy"]

_SHORT, _LONG = 3, 4


def _ifd(entries, next_offset):
    out = struct.pack("<H", len(entries))
    for tag, kind, count, value in entries:
        packed = struct.pack("<HH", value, 0) if kind == _SHORT and count == 1 else \
            struct.pack("<I", value)
        out += struct.pack("<HHI", tag, kind, count) + packed
    return out + struct.pack("<I", next_offset)


def _page_entries(width, height, strip_offset, rows_per_strip, strip_bytes, count=1):
    return [(256, _SHORT, 1, width), (257, _LONG, 1, height), (258, _SHORT, 1, 8),
            (259, _SHORT, 1, 1), (262, _SHORT, 1, 1), (273, _LONG, count, strip_offset),
            (278, _LONG, 1, rows_per_strip), (279, _LONG, count, strip_bytes)]


def tiff_pages(n):
    """Little-endian TIFF of ``n`` 1x1 8-bit grey pages sharing one pixel byte."""
    ifd_size = len(_ifd(_page_entries(1, 1, 8, 1, 1), 0))
    out = bytearray(b"II*\x00" + struct.pack("<I", 9) + b"\x80")
    for i in range(n):
        start = 9 + i * ifd_size
        out += _ifd(_page_entries(1, 1, 8, 1, 1), start + ifd_size if i + 1 < n else 0)
    return bytes(out)


def tiff_strips(rows):
    """A 1 x ``rows`` grey TIFF stored as ``rows`` strips of one row each."""
    offsets_at = 9
    counts_at = offsets_at + 4 * rows
    ifd_at = counts_at + 4 * rows
    out = bytearray(b"II*\x00" + struct.pack("<I", ifd_at) + b"\x80")
    out += struct.pack(f"<{rows}I", *([8] * rows))
    out += struct.pack(f"<{rows}I", *([1] * rows))
    out += _ifd(_page_entries(1, rows, offsets_at, 1, counts_at, count=rows), 0)
    return bytes(out)


def gif_frames(n):
    """A GIF89a of ``n`` 1x1 frames (two-colour global table)."""
    head = b"GIF89a" + struct.pack("<HH", 1, 1) + b"\x80\x00\x00" + b"\x00\x00\x00\xff\xff\xff"
    frame = b"," + struct.pack("<HHHH", 0, 0, 1, 1) + b"\x00" + b"\x02\x02\x44\x01\x00"
    return head + frame * n + b";"


class ReadSpy(io.BytesIO):
    """A BytesIO that records the furthest byte read and the number of reads."""

    def __init__(self, data):
        super().__init__(data)
        self.furthest = 0
        self.reads = 0

    def read(self, size=-1):
        chunk = super().read(size)
        self.reads += 1
        self.furthest = max(self.furthest, self.tell())
        return chunk
