"""The painter registry: every painting algorithm behind one entry point.

A painting algorithm lives in its own subpackage of :mod:`painter.painters`
and declares itself there as ``PAINTER = PainterSpec(...)``: its name, what
it looks like, its parameters (a :class:`~painter.parameters.ParameterSet`
dataclass, declared once), its named presets, the keyword options it
understands and the function that paints.  The registry finds every such
subpackage by itself, so a new painter needs no edit anywhere else: the CLI
(``painterly paint --painter NAME``), the HTTP API (``"painter": NAME``,
``GET /api/v1/painters``), the studio's style panel and the interactive
search's parameter spaces all read this registry.

Every painter paints through :meth:`PainterSpec.paint` (or
:func:`paint_with`) with a ``seed``, an optional ``progress(fraction,
stage)`` callback (raising from it cancels the painting) and returns a
:class:`~painter.painters.result.Painting`.
"""

from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from ..errors import StyleError
from ..parameters import ParameterSet, parameters_of

__all__ = ["PainterSpec", "PainterPreset", "get_painter", "painter_names", "available_painters",
           "paint_with", "OPTIONS"]

#: Keyword options a painter may accept besides its parameters, and what they are.
OPTIONS = {
    "ordering": "stroke order within a layer or group (painter.order.parse_ordering)",
    "lighting": "apply the lighting post-process (bool)",
    "regions": "(H, W) int region labels or a RegionMap that strokes stay inside",
    "field": "a designed EdgeField that strokes follow",
    "style_map": "per-pixel parameters (painter.style.StyleMap), e.g. one style per region",
    "density": "(H, W) map in [0, 1] that replaces the photo's darkness as what the marks "
               "follow (e.g. a salience map)",
    "salience_model": "the salience classifier: a built-in name, a model file or a "
                      "painter.salience.SalienceModel (painter.salience.load_model)",
    "weights": "(H, W) float weight image in [0, 1]: how much detail each pixel asks for",
}


@dataclass(frozen=True)
class PainterPreset:
    """A named parameter set of a painter, as :attr:`PainterSpec.presets` holds them."""

    name: str
    label: str
    description: str
    source: str
    params: ParameterSet


@dataclass(frozen=True)
class PainterSpec:
    """One painting algorithm as the registry knows it.

    Attributes
    ----------
    name : str
        Identifier used by the CLI, the API and saved sessions.
    label, description, source : str
        For people: a short name, the look it gives, where it comes from.
    params : type
        Its :class:`~painter.parameters.ParameterSet` dataclass.
    run : callable
        ``run(image, params, *, seed, progress, **options) -> Painting`` with
        ``params`` an instance of ``params`` (already validated).
    presets : mapping of str to preset
        Named parameter sets; each has ``name``, ``label``, ``description``,
        ``source`` and ``params`` (an instance of ``params``).
    options : frozenset of str
        The keys of :data:`OPTIONS` that ``run`` accepts.
    default_preset : str or None
        The preset a painting starts from when the request names none (the
        CLI and the API); None starts from the parameters' defaults.
    rank : int
        Position in listings (lower first).
    estimate_strokes : callable
        ``estimate_strokes(params, shape) -> int``: an upper bound of the
        strokes (or shapes) a painting of an image of ``shape`` ``(H, W)``
        with ``params`` (an instance of ``params``) can have, from the
        parameters and the size alone and in microseconds (no image is
        looked at).  Required: the server refuses a painting whose bound is
        over its limit before any work (see :meth:`stroke_bound`).
    replayable : bool
        Whether its strokes are drawn by one raster pass
        (:func:`painter.render.raster.render_strokes` with the params' texture
        and lighting, :mod:`painter.render.replay`), so that a re-render at a
        larger size or stroke by stroke (a time-lapse) is the same painting.
        False for a painter that draws its strokes its own way (oil stamps)
        or whose marks are shapes (stippling, mosaic).
    fits : callable or None
        ``fits(params, shape)``: raises :class:`StyleError` (naming the
        parameter) when ``params`` cannot paint an image of ``shape``
        ``(H, W)``, e.g. a partition of more rectangles than pixels; None
        when every valid parameter set paints every image.  The API calls it
        before queueing a painting (see :meth:`check_fit`).
    """

    name: str
    label: str
    description: str
    source: str
    params: type
    run: Callable = field(repr=False)
    estimate_strokes: Callable = field(repr=False)
    presets: Mapping = field(default_factory=dict)
    options: frozenset = frozenset()
    default_preset: str | None = None
    rank: int = 100
    fits: Callable | None = field(default=None, repr=False)
    replayable: bool = True

    def __post_init__(self):
        if not (isinstance(self.params, type) and issubclass(self.params, ParameterSet)):
            raise TypeError(f"painter {self.name!r}: params must be a ParameterSet class")
        if not callable(self.estimate_strokes):
            raise TypeError(f"painter {self.name!r}: estimate_strokes must be a function "
                            "estimate_strokes(params, shape) -> int")
        unknown = set(self.options) - set(OPTIONS)
        if unknown:
            raise ValueError(f"painter {self.name!r}: unknown options {sorted(unknown)}")
        if self.default_preset is not None and self.default_preset not in self.presets:
            raise ValueError(f"painter {self.name!r}: default preset "
                             f"{self.default_preset!r} is not one of its presets")

    @property
    def parameters(self):
        """tuple of :class:`~painter.parameters.Parameter`, in declaration order."""
        return parameters_of(self.params)

    def make_params(self, values=None, *, preset=None):
        """Validated parameters from a preset and/or a (partial) dict.

        Parameters
        ----------
        values : dict or instance of ``params``, optional
            Values overriding the preset's (or the defaults).
        preset : str, optional
            Name of one of :attr:`presets` to start from.

        Raises
        ------
        StyleError
            For an unknown preset or a bad parameter, naming it.
        """
        base = self.get_preset(preset).params if preset is not None else self.params()
        if values is None:
            return base
        if isinstance(values, self.params):
            return values
        return self.params.from_dict(values, base=base)

    def check_fit(self, params, shape):
        """Raise :class:`StyleError` if ``params`` cannot paint an image of ``shape``.

        Parameters
        ----------
        params : dict or instance of ``params``
        shape : (int, int)
            ``(H, W)`` of the image as it will be painted.
        """
        if self.fits is not None:
            self.fits(self.make_params(params), tuple(int(v) for v in shape[:2]))

    def stroke_bound(self, params, shape):
        """The most strokes (or shapes) ``params`` can paint on an image of ``shape``.

        Parameters
        ----------
        params : dict or instance of ``params``
        shape : (int, int)
            ``(H, W)`` of the image as it will be painted, both positive.

        Returns
        -------
        int
            An upper bound (:attr:`estimate_strokes`), as a Python int.
        """
        h, w = (int(v) for v in shape[:2])
        if h < 1 or w < 1:
            raise ValueError(f"shape must be two positive sizes, got {shape!r}")
        return int(self.estimate_strokes(self.make_params(params), (h, w)))

    def get_preset(self, name):
        """The preset called ``name``; a :class:`StyleError` lists the known ones."""
        try:
            return self.presets[name]
        except (KeyError, TypeError):
            known = ", ".join(self.presets) or "none"
            raise StyleError(f"unknown preset {name!r} for painter {self.name!r}; known "
                             f"presets: {known}", field="preset") from None

    def paint(self, image, params=None, *, seed, progress=None, preset=None, **options):
        """Paint ``image``; see :func:`paint_with`."""
        unknown = sorted(set(options) - set(self.options))
        if unknown:
            raise StyleError(f"painter {self.name!r} does not take the option "
                             f"{unknown[0]!r} (it takes: {', '.join(sorted(self.options)) or 'none'})",
                             field=unknown[0])
        params = self.make_params(params, preset=preset)
        result = self.run(image, params, seed=seed, progress=progress, **options)
        result.painter = self.name
        return result

    def to_dict(self):
        """JSON description: parameters with their schema, presets, options."""
        return {
            "name": self.name, "label": self.label, "description": self.description,
            "source": self.source,
            "parameters": [p.to_dict() for p in self.parameters],
            "schema": self.params.schema(),
            "defaults": self.params().to_dict(),
            "presets": [{"name": p.name, "label": p.label, "description": p.description,
                         "source": p.source, "params": p.params.to_dict()}
                        for p in self.presets.values()],
            "options": sorted(self.options),
            "default_preset": self.default_preset,
            "replayable": self.replayable,
        }


def _discover():
    from .. import painters
    found = {}
    for info in pkgutil.iter_modules(painters.__path__):
        if not info.ispkg:
            continue
        module = importlib.import_module(f"{painters.__name__}.{info.name}")
        spec = getattr(module, "PAINTER", None)
        if isinstance(spec, PainterSpec):
            if spec.name in found:
                raise RuntimeError(f"two painters are called {spec.name!r}")
            found[spec.name] = spec
    return dict(sorted(found.items(), key=lambda kv: (kv[1].rank, kv[0])))


def _import_named(name):
    """The painter ``name`` from the subpackage of the same name, without the others.

    A painter is usually declared in ``painter.painters.<its name>``; importing
    only that subpackage keeps a process that paints with one painter (the
    CLI, a worker's first job) from importing and loading the kernels of all
    of them.  None when there is no such subpackage or it declares another
    name: :func:`available_painters` then looks through all of them.
    """
    from .. import painters

    if not isinstance(name, str) or not name.isidentifier():
        return None
    if not any(info.ispkg and info.name == name
               for info in pkgutil.iter_modules(painters.__path__)):
        return None
    spec = getattr(importlib.import_module(f"{painters.__name__}.{name}"), "PAINTER", None)
    return spec if isinstance(spec, PainterSpec) and spec.name == name else None


def available_painters():
    """Every registered painter, in listing order.

    The subpackages of :mod:`painter.painters` are listed anew on each call
    (cheap: modules import once), so nothing is cached at module level.

    Returns
    -------
    dict of str to PainterSpec
    """
    return _discover()


def painter_names():
    """Names of the registered painters, in listing order."""
    return tuple(available_painters())


def get_painter(name):
    """The :class:`PainterSpec` called ``name``.

    Raises
    ------
    StyleError
        If there is no such painter; the message lists the known names.
    """
    if isinstance(name, PainterSpec):
        return name
    spec = _import_named(name)
    if spec is not None:
        return spec
    painters = available_painters()
    try:
        return painters[name]
    except (KeyError, TypeError):
        raise StyleError(f"unknown painter {name!r}; known painters: "
                         f"{', '.join(painters)}", field="painter") from None


def paint_with(painter, image, params=None, *, seed, progress=None, preset=None, **options):
    """Paint ``image`` with a registered painter.

    Parameters
    ----------
    painter : str or PainterSpec
        Which algorithm (see :func:`painter_names`).
    image : (H, W, 3) float32 ndarray
        RGB photo in [0, 1], indexed ``[row, col]``.  Not modified.
    params : dict or ParameterSet, optional
        The painter's parameters, full or partial (over ``preset`` or the
        defaults).
    seed : int, numpy.random.Generator or None
        Every random choice; the same seed and inputs give the same bytes.
    progress : callable, optional
        ``progress(fraction, stage)``; raising from it cancels.
    preset : str, optional
        One of the painter's presets to start from.
    **options
        The painter's keyword options (:attr:`PainterSpec.options`).

    Returns
    -------
    Painting

    Raises
    ------
    StyleError
        For an unknown painter, preset, parameter or option.
    PaintingCancelled
        If ``progress`` raised.
    """
    return get_painter(painter).paint(image, params, seed=seed, progress=progress,
                                      preset=preset, **options)
