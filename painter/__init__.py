"""Painterly's painting engine: photographs into stroke-based paintings.

The pipeline, one package per stage (see ARCHITECTURE.md):

==========================  =================================================
``painter.imageio``         decode (guarded) and encode images
``painter.fields``          gradients, tensor edge field, diffusion, design
                            elements, line integral convolution
``painter.style``           :class:`Style` parameters, presets, per-pixel
                            style maps propagated by heat diffusion
``painter.regions``         region maps and segmentation
``painter.strokes``         stroke sets, planning, tracing, colour, splines
``painter.order``           stroke ordering (random, RGB, HSV; Kagaya §5.3)
``painter.render``          textured stroke rasteriser, lighting, SVG
``painter.painters``        the painting algorithms, one subpackage each,
                            behind one registry; :class:`Painting` results
``painter.search``          parameter spaces, GA operators, sessions
``painter.video``           video painting: clips, optical flow, living
                            stroke lists, keyframes, resumable jobs, chunks
==========================  =================================================

Example
-------
>>> import painter
>>> from skimage import data
>>> image = painter.to_float(data.astronaut()[::4, ::4])
>>> result = painter.paint(image, painter.get_preset("impressionist").style, seed=1)
>>> result.canvas.shape
(128, 128, 3)
"""

import importlib

__all__ = [
    "paint", "Painting", "Style", "Preset", "PRESETS", "get_preset",
    "Stroke", "StrokeSet", "ShapeSet", "EdgeField", "edge_field",
    "Ordering", "parse_ordering", "order_strokes",
    "load_image", "inspect_image", "normalize_upload", "encode_png", "resize_to_max",
    "to_float", "to_uint8",
    "PainterError", "ImageError", "UnsupportedImageFormat", "ImageTooLarge",
    "ImageDecodeError", "StyleError", "SeedError", "PaintingCancelled",
]

# Public names are loaded on first use, so that `import painter` stays cheap
# (the CLI prints its help without compiling anything).
_LOCATIONS = {
    "paint": "painters.layered", "Painting": "painters",
    "Style": "style", "Preset": "style", "PRESETS": "style", "get_preset": "style",
    "Stroke": "strokes", "StrokeSet": "strokes", "ShapeSet": "strokes",
    "EdgeField": "fields", "edge_field": "fields",
    "Ordering": "order", "parse_ordering": "order", "order_strokes": "order",
    "load_image": "imageio", "inspect_image": "imageio", "normalize_upload": "imageio",
    "encode_png": "imageio", "resize_to_max": "imageio", "to_float": "imageio",
    "to_uint8": "imageio",
    "PainterError": "errors", "ImageError": "errors", "UnsupportedImageFormat": "errors",
    "ImageTooLarge": "errors", "ImageDecodeError": "errors", "StyleError": "errors",
    "SeedError": "errors", "PaintingCancelled": "errors",
}


def __getattr__(name):
    try:
        module = _LOCATIONS[name]
    except KeyError:
        raise AttributeError(f"module 'painter' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
