"""Parameter spaces: genomes, vectors in [0, 1]^D, to a painter's parameters and back.

The search (:mod:`painter.search.operators`, :mod:`painter.search.session`)
sees only a space's :attr:`~ParameterSpace.names`, :meth:`~ParameterSpace.encode`
and :meth:`~ParameterSpace.decode`; :meth:`ParameterSpace.for_painter` builds
one over any painter of :mod:`painter.painters.registry`.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from ..errors import StyleError
from ..parameters import ParameterSet, parameters_of
from ..rng import check_random_state
from ..style.parameters import Style
from .checks import check_count, check_real

__all__ = ["ParameterSpace"]

# Style fields never evolved by default: the light direction changes how a
# painting is lit, not its style, and is the viewer's choice.
_STYLE_EXCLUDED = ("light_azimuth",)


@dataclass(frozen=True)
class ParameterSpace:
    """A map between genomes, shape ``(D,)`` float64 in [0, 1], and parameters.

    Build one with :meth:`for_painter` (or :meth:`segmentation`,
    :meth:`for_style`); the search only
    uses :attr:`names` (the genome's length and meaning), :meth:`encode` and
    :meth:`decode`.

    Attributes
    ----------
    kind : str
        Which painter the parameters belong to: ``'style'`` (the layered
        painter), ``'segmentation'``, or another registered painter's name.
    names : tuple of str
        Parameter names, one per gene.
    low, high : tuple of float
        Parameter values at gene 0 and gene 1 (linear in between).
    integer : tuple of bool
        Whether each parameter is rounded to an integer on decode.
    bounds : tuple of (float, float)
        Valid range of each parameter; decoded values are clipped to it.
    base : ParameterSet or None
        The parameters supplying every field not evolved (None for the
        segmentation space, which evolves all eight).
    """

    kind: str
    names: tuple
    low: tuple
    high: tuple
    integer: tuple
    bounds: tuple
    base: Style | None = None

    # ------------------------------------------------------ constructors
    @classmethod
    def segmentation(cls):
        """The eight parameters p1..p8 of seed 000 §3.1, each in [0, 1].

        The mapping is the identity: gene i is parameter p(i+1).

        Returns
        -------
        ParameterSpace
            With ``names == painter.painters.segmentation.PARAMETER_NAMES``, the fields of
            :class:`~painter.painters.segmentation.SegmentationParams`.
        """
        from ..painters.segmentation.painter import PARAMETER_NAMES

        d = len(PARAMETER_NAMES)
        return cls(kind="segmentation", names=PARAMETER_NAMES,
                   low=(0.0,) * d, high=(1.0,) * d, integer=(False,) * d,
                   bounds=((0.0, 1.0),) * d)

    @classmethod
    def for_style(cls, base, *, names=None):
        """Fields of a :class:`~painter.style.parameters.Style`, over their ``ga_range``.

        Parameters
        ----------
        base : Style
            The style to start from (typically a preset's); it supplies the
            fields that are not evolved, and its own values are always
            representable (see Notes).
        names : sequence of str, optional
            Fields to evolve.  Default: every field whose ``ga_range`` has
            ``lo < hi``, except ``light_azimuth``, in declaration order.

        Returns
        -------
        ParameterSpace
            Whose :meth:`decode` returns a valid :class:`Style`.

        Raises
        ------
        StyleError
            If ``base`` is not a Style, or a name is unknown, repeated, or
            has an empty search range.

        Notes
        -----
        Gene ``g`` maps to ``lo + g * (hi - lo)``, where ``[lo, hi]`` is the
        field's ``ga_range`` widened to contain ``base``'s value (several
        presets lie outside the declared ranges, e.g. van-gogh's
        ``threshold = 0``); integer fields are rounded and every value is
        clipped to the field's valid ``range`` on decode.
        """
        if not isinstance(base, Style):
            raise StyleError(f"base must be a Style, got {type(base).__name__}")
        return cls._over(Style, base, names, kind="style", excluded=_STYLE_EXCLUDED)

    @classmethod
    def for_painter(cls, painter, *, base=None, names=None):
        """The space of a registered painter's parameters, over their GA ranges.

        Parameters
        ----------
        painter : str or PainterSpec
            A painter of :mod:`painter.painters.registry`.
        base : ParameterSet, optional
            Its parameters to start from (a preset's); default its defaults.
        names : sequence of str, optional
            Parameters to evolve; default every one with a search range.

        Returns
        -------
        ParameterSpace
            ``segmentation()`` and ``for_style()`` for the two painters whose
            sessions predate the registry (their stored form is unchanged);
            for any other painter, a space whose :meth:`decode` returns an
            instance of the painter's parameter class.
        """
        from ..painters.registry import get_painter

        spec = get_painter(painter)
        base = spec.make_params(base)
        if spec.name == "layered":
            return cls.for_style(base, names=names)
        if spec.name == "segmentation" and names is None and base == spec.params():
            return cls.segmentation()
        return cls._over(spec.params, base, names, kind=spec.name)

    @classmethod
    def _over(cls, params_cls, base, names, *, kind, excluded=()):
        meta = {p.name: p for p in parameters_of(params_cls)}
        if names is None:
            names = tuple(n for n, p in meta.items()
                          if p.ga_min < p.ga_max and n not in excluded)
        else:
            if isinstance(names, str):
                raise StyleError(f"names must be a sequence of field names, got {names!r}")
            names = tuple(names)
            if not names:
                raise StyleError("names must name at least one parameter")
        low, high, integer, bounds = [], [], [], []
        for name in names:
            if name not in meta:
                raise StyleError(f"unknown {params_cls.kind} {name!r}", field=name)
            if names.count(name) > 1:
                raise StyleError(f"{params_cls.kind} {name!r} is named twice", field=name)
            p = meta[name]
            value = getattr(base, name)
            lo = min(float(p.ga_min), float(value))
            hi = max(float(p.ga_max), float(value))
            if not lo < hi:
                raise StyleError(f"{params_cls.kind} {name!r} has an empty search range "
                                 f"[{lo}, {hi}]", field=name)
            low.append(lo)
            high.append(hi)
            integer.append(bool(p.integer))
            bounds.append((float(p.min), float(p.max)))
        return cls(kind=kind, names=names, low=tuple(low), high=tuple(high),
                   integer=tuple(integer), bounds=tuple(bounds), base=base)

    # ------------------------------------------------------------- API
    @property
    def dim(self):
        """Number of genes ``D``."""
        return len(self.names)

    def decode(self, genome):
        """Map a genome to parameters.

        Parameters
        ----------
        genome : (D,) array_like of float
            Finite values; values outside [0, 1] are clipped.

        Returns
        -------
        dict or Style
            ``{name: float}`` for the segmentation space; a valid
            :class:`Style` (``base.replace(...)``) for a style space, after
            rounding integer fields, clipping to each field's range and
            projecting onto the style's joint constraints (``min_length`` is
            lowered to ``max_length``; ``layers`` is lowered until the finest
            brush radius is at least 0.5 px).

        Raises
        ------
        ValueError
            If the genome has the wrong length or non-finite values.
        """
        g = self._check_genome(genome)
        raw = np.asarray(self.low) + g * (np.asarray(self.high) - np.asarray(self.low))
        values = {}
        for name, v, is_int, (lo, hi) in zip(self.names, raw.tolist(), self.integer,
                                             self.bounds):
            v = min(max(v, lo), hi)
            values[name] = int(round(v)) if is_int else float(v)
        if self.base is None:          # the full segmentation space: plain values
            return values
        if self.kind == "style":
            return self.base.replace(**self._repair(values))
        return self.base.replace(**values)

    def encode(self, params):
        """Map parameters to a genome.

        Parameters
        ----------
        params : dict or Style
            For the segmentation space, a dict with every name.  For a style
            space, a Style or a dict of style fields (fields of ``names``
            that it omits take ``base``'s values).

        Returns
        -------
        (D,) ndarray of float64
            In [0, 1]; values outside the mapped range are clipped.

        Raises
        ------
        ValueError
            If a parameter is missing, unknown or not a finite number.
        """
        if isinstance(params, ParameterSet):
            params = params.to_dict()
        if not isinstance(params, dict):
            raise ValueError(f"parameters must be a dict or a Style, got "
                             f"{type(params).__name__}")
        if self.base is not None:
            known = set(self.base.to_dict())
            unknown = sorted(set(params) - known)
            if unknown:
                raise StyleError(f"unknown {self.base.kind} {unknown[0]!r}",
                                 field=unknown[0])
            params = {**self.base.to_dict(), **params}
        else:
            unknown = sorted(set(params) - set(self.names))
            if unknown:
                raise ValueError(f"unknown parameter {unknown[0]!r}; expected "
                                 f"{', '.join(self.names)}")
        out = np.empty(self.dim, dtype=np.float64)
        for i, name in enumerate(self.names):
            if name not in params:
                raise ValueError(f"parameter {name!r} is missing")
            v = params[name]
            if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v):
                raise ValueError(f"parameter {name!r} must be a finite number, got {v!r}")
            out[i] = (float(v) - self.low[i]) / (self.high[i] - self.low[i])
        return np.clip(out, 0.0, 1.0)

    def seed_population(self, rng, size, *, around=None, spread=0.15):
        """Draw a starting population.

        Parameters
        ----------
        rng : int, numpy.random.Generator or None
            Random source (see :func:`painter.rng.check_random_state`).
        size : int
            Number of individuals ``P`` (>= 1).
        around : (D,) array_like, optional
            Centre of a Gaussian cloud (e.g. ``space.encode(preset.style)``).
            Without it, genomes are uniform in [0, 1]^D.
        spread : float
            Standard deviation of the cloud per gene.

        Returns
        -------
        (P, D) ndarray of float64
            In [0, 1].
        """
        size = check_count(size, "size")
        rng = check_random_state(rng)
        if around is None:
            return rng.random((size, self.dim))
        centre = self._check_genome(around)
        check_real(spread, "spread")
        cloud = centre + spread * rng.standard_normal((size, self.dim))
        return np.clip(cloud, 0.0, 1.0)

    def to_dict(self):
        """JSON-compatible description, inverse of :meth:`from_dict`."""
        if self.base is None:
            return {"kind": "segmentation"}
        return {"kind": self.kind, "base": self.base.to_dict(), "names": list(self.names)}

    @classmethod
    def from_dict(cls, data):
        """Rebuild a space from :meth:`to_dict`'s output.

        Raises
        ------
        ValueError
            If ``data`` does not describe a space.
        """
        if not isinstance(data, dict) or not isinstance(data.get("kind"), str):
            raise ValueError(f"not a parameter space description: {data!r}")
        if data["kind"] == "segmentation" and "base" not in data:
            return cls.segmentation()
        if data["kind"] == "style":
            return cls.for_style(Style.from_dict(data["base"]), names=data["names"])
        from ..painters.registry import get_painter

        try:
            spec = get_painter(data["kind"])
            return cls._over(spec.params, spec.params.from_dict(data["base"]),
                             data["names"], kind=spec.name)
        except (KeyError, StyleError) as exc:
            raise ValueError(f"not a parameter space description: {exc}") from None

    # --------------------------------------------------------- helpers
    def _check_genome(self, genome):
        g = np.asarray(genome, dtype=np.float64)
        if g.shape != (self.dim,):
            raise ValueError(f"a genome of this space has shape ({self.dim},), got {g.shape}")
        if not np.all(np.isfinite(g)):
            raise ValueError(f"a genome must be finite, got {g.tolist()}")
        return np.clip(g, 0.0, 1.0)

    def _repair(self, values):
        """Project decoded style values onto the Style's joint constraints."""
        base = self.base
        get = lambda n: values.get(n, getattr(base, n))  # noqa: E731
        if get("min_length") > get("max_length"):
            if "min_length" in values:
                values["min_length"] = get("max_length")
            else:
                values["max_length"] = get("min_length")
        size, layers = get("stroke_size"), get("layers")
        if size / 2 ** layers < 0.5:
            if "layers" in values:
                values["layers"] = max(1, int(math.floor(math.log2(2.0 * size))))
                layers = values["layers"]
            if size / 2 ** layers < 0.5:
                values["stroke_size"] = 0.5 * 2 ** layers
        return values
