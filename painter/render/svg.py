"""Export a stroke set as an SVG 1.1 drawing.

Each stroke becomes one ``<path>`` whose curve is exactly the stroke's
clamped B-spline, written as cubic Bezier segments
(:func:`painter.strokes.spline.strokes_to_bezier`), stroked with the brush width,
colour and opacity, round caps and round joins.  A dab (one control point, or
several that all coincide) is a zero-length path ``M x y L x y`` whose round
caps draw a disc.  The SVG shows the strokes' shapes and colours, not the
raster renderer's bristle texture or lighting.

Pixel ``[row, col]`` of the raster renderer has its centre at
``x = col, y = row``; in SVG that pixel covers ``[col, col + 1]``, so the
strokes sit in a group translated by half a pixel and path coordinates are
the stroke coordinates themselves.

The background is the canvas the strokes were painted on: one colour (a
``<rect>``), or a ground image such as the segmentation painter's region
colours.  A ground image is written exactly, pixel for pixel, at its 8-bit
colours: every colour becomes one ``<path>`` made of axis-aligned rectangles
(runs of equal pixels along a row, merged down the rows they repeat in), drawn
with ``shape-rendering="crispEdges"`` so that neighbouring rectangles leave no
seams.

The text is deterministic: coordinates and widths with 2 decimals, opacity
with 3, colours as ``#rrggbb``.
"""

from __future__ import annotations

import numpy as np

from ..imageio import to_uint8
from ..strokes.spline import strokes_to_bezier

__all__ = ["strokes_to_svg", "iter_svg"]

#: Strokes written per piece by :func:`iter_svg`.
SVG_CHUNK = 20_000

_TAIL = ('" fill="none" stroke="#%s" stroke-opacity="%.3f" stroke-width="%.2f" '
         'stroke-linecap="round" stroke-linejoin="round"/>\n')
_HEX = np.array([f"{i:02x}" for i in range(256)], dtype=object)


def _hex_colours(rgb):
    """(N, 3) floats in [0, 1] -> (N,) object array of 'rrggbb'."""
    q = np.rint(np.clip(np.nan_to_num(rgb, nan=0.0), 0.0, 1.0) * 255.0).astype(np.int64)
    return _HEX[q[:, 0]] + _HEX[q[:, 1]] + _HEX[q[:, 2]]


def _clean(values, decimals):
    """Round for printing without ever producing '-0.00'."""
    return np.round(np.asarray(values, dtype=np.float64), decimals) + 0.0


def _ground_runs(rgb8):
    """Rectangles of equal colour covering an (H, W, 3) uint8 image exactly.

    Returns ``(x, y, width, height, code)`` int64 arrays, ``code`` the colour
    as ``0xRRGGBB``: the runs of equal pixels along each row, a run merged
    with the one right below it when that has the same extent and colour.
    """
    h, w = rgb8.shape[:2]
    code = (rgb8[..., 0].astype(np.int64) << 16) | (rgb8[..., 1].astype(np.int64) << 8) \
        | rgb8[..., 2].astype(np.int64)
    starts = np.ones((h, w), bool)
    starts[:, 1:] = code[:, 1:] != code[:, :-1]
    row, x0 = np.nonzero(starts)
    ends = np.ones((h, w), bool)
    ends[:, :-1] = starts[:, 1:]
    x1 = np.nonzero(ends)[1] + 1
    colour = code[row, x0]
    # Runs with the same extent and colour in consecutive rows form one rectangle.
    order = np.lexsort((row, colour, x1, x0))
    row, x0, x1, colour = row[order], x0[order], x1[order], colour[order]
    new = np.ones(len(row), bool)
    new[1:] = ((x0[1:] != x0[:-1]) | (x1[1:] != x1[:-1]) | (colour[1:] != colour[:-1])
               | (row[1:] != row[:-1] + 1))
    first = np.flatnonzero(new)
    height = np.diff(np.append(first, len(row)))
    return x0[first], row[first], (x1 - x0)[first], height, colour[first]


def _background(background, w, h):
    """The SVG elements of the background: a colour or a ground image."""
    bg = np.asarray(background)
    if bg.dtype.kind not in "iuf":
        raise ValueError(f"background must be an RGB colour or a ground image, got "
                         f"{background!r:.60}")
    if bg.shape == (3,):
        bg = bg.astype(np.float64)
        if not np.all(np.isfinite(bg)) or np.any((bg < 0) | (bg > 1)):
            raise ValueError(f"background must be three numbers in [0, 1], got {background!r}")
        return f'<rect x="0" y="0" width="{w}" height="{h}" fill="#{_hex_colours(bg[None])[0]}"/>\n'
    if bg.shape != (h, w, 3):
        raise ValueError(f"background must be an RGB colour or an ({h}, {w}, 3) ground "
                         f"image, got shape {bg.shape}")
    if bg.dtype != np.uint8:
        if not np.issubdtype(bg.dtype, np.floating):
            raise ValueError(f"a ground image must be float in [0, 1] or uint8, got dtype "
                             f"{bg.dtype}")
        if not np.all(np.isfinite(bg)) or bg.min() < 0 or bg.max() > 1:
            raise ValueError("a ground image must have finite values in [0, 1]")
    rgb8 = to_uint8(bg)
    if (rgb8 == rgb8[0, 0]).all():
        return _background(rgb8[0, 0] / 255.0, w, h)
    x, y, width, height, code = _ground_runs(rgb8)
    by_colour = np.lexsort((x, y, code))
    x, y, width, height, code = (a[by_colour] for a in (x, y, width, height, code))
    cut = np.flatnonzero(np.diff(code)) + 1
    parts = ['<g shape-rendering="crispEdges">\n']
    for lo, hi in zip(np.concatenate([[0], cut]).tolist(), np.append(cut, len(code)).tolist()):
        rects = "".join(f"M{a} {b}h{c}v{d}h{-c}z" for a, b, c, d in
                        zip(x[lo:hi].tolist(), y[lo:hi].tolist(), width[lo:hi].tolist(),
                            height[lo:hi].tolist()))
        parts.append(f'<path fill="#{int(code[lo]):06x}" d="{rects}"/>\n')
    parts.append("</g>\n")
    return "".join(parts)


def strokes_to_svg(strokes, *, background=(1.0, 1.0, 1.0)):
    """Write strokes as an SVG 1.1 document.

    Parameters
    ----------
    strokes : StrokeSet
        Strokes in drawing order; ``strokes.width`` x ``strokes.height`` is
        the image size.
    background : (3,) sequence of float, or (H, W, 3) ndarray, optional
        What the strokes were painted on: an RGB colour in [0, 1], or a
        ground image of the painting's size (float in [0, 1] or uint8),
        written exactly at its 8-bit colours (see the module docstring).

    Returns
    -------
    str
        The document: ``width``, ``height`` and ``viewBox="0 0 W H"`` of the
        image, the background (a ``<rect>``, or for a ground image with more
        than one colour a ``<g>`` of one ``<path>`` per colour), then one
        ``<path>`` per stroke in drawing order (later paths paint over
        earlier ones).

    Raises
    ------
    ValueError
        If ``background`` is neither three numbers in [0, 1] nor an image of
        the painting's size with values in [0, 1].
    """
    return "".join(iter_svg(strokes, background=background, chunk=max(len(strokes), 1)))


def iter_svg(strokes, *, background=(1.0, 1.0, 1.0), chunk=SVG_CHUNK):
    """The SVG of :func:`strokes_to_svg` as pieces of text, a few strokes at a time.

    Joined, the pieces are exactly :func:`strokes_to_svg`'s document; each
    holds at most ``chunk`` strokes' paths, so writing them to a file as they
    come keeps the memory of an export at that of ``chunk`` strokes however
    many the painting has.

    Parameters
    ----------
    strokes : StrokeSet
        Strokes in drawing order.
    background : (3,) sequence of float, or (H, W, 3) ndarray, optional
        As for :func:`strokes_to_svg`.
    chunk : int, optional
        Strokes per piece, positive.

    Yields
    ------
    str
        The head (document, background and group opening), then the paths of
        strokes ``[i, i + chunk)`` for ``i = 0, chunk, ...``, then the foot.

    Raises
    ------
    ValueError
        For a bad ``background`` (before anything is yielded) or ``chunk``.
    """
    chunk = int(chunk)
    if chunk < 1:
        raise ValueError(f"chunk must be a positive number of strokes, got {chunk!r}")
    w, h = int(strokes.width), int(strokes.height)
    head = (f'<?xml version="1.0" encoding="UTF-8"?>\n'
            f'<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="{w}" height="{h}" '
            f'viewBox="0 0 {w} {h}">\n'
            f'{_background(background, w, h)}'
            f'<g transform="translate(0.5 0.5)">\n')
    return _pieces(head, strokes, chunk)


def _pieces(head, strokes, chunk):
    yield head
    for start in range(0, len(strokes), chunk):
        yield _paths(strokes.take_range(start, start + chunk))
    yield "</g>\n</svg>\n"


def _paths(strokes):
    """The ``<path>`` elements of a (non-empty) stroke set, in order."""
    n = len(strokes)
    bez, seg_off = strokes_to_bezier(strokes.points, strokes.offsets)
    nseg = np.diff(seg_off)
    # A dab: one control point, or several that all coincide.
    starts = strokes.offsets[:-1]
    pts = strokes.points
    dab = ((np.maximum.reduceat(pts, starts) == np.minimum.reduceat(pts, starts)).all(axis=1))
    # Numbers per stroke: the start point, then 3 points per Bezier segment
    # (a dab: its centre again, "M x y L x y").
    nnum = np.where(dab, 4, 2 + 6 * nseg)
    num_off = np.zeros(n + 1, np.int64)
    np.cumsum(nnum, out=num_off[1:])
    nums = np.empty(num_off[-1], np.float64)
    nums[num_off[:-1]] = bez[seg_off[:-1], 0, 0]
    nums[num_off[:-1] + 1] = bez[seg_off[:-1], 0, 1]
    seg_stroke = np.repeat(np.arange(n), nseg)
    local = np.arange(len(bez)) - seg_off[:-1][seg_stroke]
    seg_vals = bez[:, 1:, :].reshape(-1, 6)
    curve = ~dab[seg_stroke]
    pos = num_off[:-1][seg_stroke] + 2 + 6 * local
    nums[(pos[curve, None] + np.arange(6)).ravel()] = seg_vals[curve].ravel()
    dab_seg = seg_off[:-1][dab]
    nums[(num_off[:-1][dab, None] + 2 + np.arange(2)).ravel()] = bez[dab_seg, 0, :].ravel()
    nums = _clean(nums, 2)

    # One printf template per stroke (it depends only on the segment count
    # and on dab or curve), filled by a single %-formatting of all values.
    kind = np.where(dab, 0, nseg)
    kinds, inverse = np.unique(kind, return_inverse=True)
    templates = np.array(
        ['<path d="M %.2f %.2f L %.2f %.2f' + _TAIL if k == 0 else
         '<path d="M %.2f %.2f C' + " %.2f" * (6 * int(k)) + _TAIL for k in kinds.tolist()],
        dtype=object)[inverse.ravel()]
    # Values in template order: each stroke's numbers, colour, opacity, width.
    per = nnum + 3
    val_off = np.zeros(n + 1, np.int64)
    np.cumsum(per, out=val_off[1:])
    values = np.empty(val_off[-1], dtype=object)
    num_stroke = np.repeat(np.arange(n), nnum)
    values[np.arange(num_off[-1]) + (val_off[:-1] - num_off[:-1])[num_stroke]] = nums
    tail = val_off[1:] - 3
    values[tail] = _hex_colours(strokes.color[:, :3].astype(np.float64))
    values[tail + 1] = _clean(np.clip(np.nan_to_num(strokes.color[:, 3], nan=0.0), 0, 1), 3)
    values[tail + 2] = _clean(2.0 * strokes.radius.astype(np.float64), 2)
    return "".join(templates.tolist()) % tuple(values.tolist())
