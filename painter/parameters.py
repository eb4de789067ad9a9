"""Declaring a painter's parameters once: names, ranges, defaults, search ranges, docs.

Every painting algorithm keeps its parameters in a frozen dataclass derived
from :class:`ParameterSet`, each field declared with :func:`param`::

    @dataclass(frozen=True)
    class MyParams(ParameterSet):
        size: float = param(8.0, 1.0, 64.0, "strokes", "Stroke size",
                            "Brush diameter in pixels.", ga=(2.0, 32.0), unit="px")

That one declaration gives validation (a :class:`~painter.errors.StyleError`
naming the field), JSON (:meth:`ParameterSet.to_dict` / ``from_dict``), the
descriptions user interfaces build their controls from
(:func:`parameters_of`, :class:`Parameter`), the JSON Schema of the API and
the genes of the interactive search (``ga_min`` .. ``ga_max``).

A field is a real number, an integer, or an integer that picks one of
several named behaviours (``choices``; such a field also accepts the names).
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass, fields

from .errors import StyleError

__all__ = ["Parameter", "ParameterSet", "param", "parameters_of", "LEVELS"]


#: How much of the controls a parameter belongs to: ``basic`` ones are shown,
#: ``advanced`` ones folded away until asked for.
LEVELS = ("basic", "advanced")


def param(default, lo, hi, group, label, help, *, ga=None, integer=False, unit="",
          choices=None, scale="linear", notation="", level="basic"):
    """Declare a parameter field of a :class:`ParameterSet`.

    Parameters
    ----------
    default : float or int
    lo, hi : float
        Valid range (inclusive).
    group : str
        Section of the controls (e.g. ``"strokes"``, ``"colour"``).
    label, help : str
        Short name and one or two sentences for people.
    ga : (float, float), optional
        Range explored by the search; default the valid range.
    integer : bool
        Whether values are integers.
    unit : str
        Unit shown after the value (``"px"``, ``"°"``).
    choices : tuple of str, optional
        Names of the integer values ``lo..hi`` of a choice field.
    scale : {'linear', 'log'}
        How a slider should map its position to the value: ``log`` spends as
        much of it on each doubling of ``value - lo + offset``, where
        ``offset`` is 0 for a range with ``lo > 0``, else 1 for integers
        (lengths counted in points) and a thousandth of the range for reals.
    notation : str
        The symbol the source paper uses (``"d_w"``, ``"f_c"``), shown as a
        hint beside the plain ``label``; empty when there is none.
    level : {'basic', 'advanced'}
        ``advanced`` parameters are folded away in the controls.
    """
    if choices is not None and (not integer or len(choices) != hi - lo + 1):
        raise ValueError(f"choices {choices!r} must name every integer in [{lo}, {hi}]")
    if scale not in ("linear", "log"):
        raise ValueError(f"scale must be 'linear' or 'log', got {scale!r}")
    if level not in LEVELS:
        raise ValueError(f"level must be one of {', '.join(LEVELS)}, got {level!r}")
    if unit == "px" and lo < 0:
        raise ValueError(f"a size in px cannot go below 0, got lo={lo!r}")
    return dataclasses.field(default=default, metadata={
        "range": (lo, hi), "ga_range": ga if ga is not None else (lo, hi),
        "group": group, "label": label, "help": help, "integer": integer,
        "unit": unit, "choices": tuple(choices) if choices else None, "scale": scale,
        "notation": notation, "level": level,
    })


@dataclass(frozen=True)
class Parameter:
    """The description of one parameter, as interfaces and search read it."""

    name: str
    default: float
    min: float
    max: float
    ga_min: float
    ga_max: float
    group: str
    label: str
    help: str
    integer: bool = False
    unit: str = ""
    choices: tuple | None = None
    scale: str = "linear"
    notation: str = ""
    level: str = "basic"

    def to_dict(self):
        """JSON-compatible dict (``choices`` a list or None)."""
        out = dataclasses.asdict(self)
        out["choices"] = list(self.choices) if self.choices else None
        return out

    def schema(self):
        """JSON Schema of one value."""
        number = {"type": "integer" if self.integer else "number",
                  "minimum": self.min, "maximum": self.max, "default": self.default,
                  "description": self.help}
        if self.choices:
            return {"oneOf": [number, {"type": "string", "enum": list(self.choices)}],
                    "description": self.help}
        return number

    def check(self, value, what="parameter"):
        """Validate and normalise one value (names of choices become integers).

        Raises
        ------
        StyleError
            Naming the parameter, for a wrong type, a non-finite value or a
            value outside ``[min, max]``.
        """
        name = self.name
        if self.choices and isinstance(value, str):
            if value not in self.choices:
                raise StyleError(f"{what} {name!r} must be one of "
                                 f"{', '.join(self.choices)}, got {value!r}", field=name)
            return int(self.min) + self.choices.index(value)
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            kind = "an integer" if self.integer else "a number"
            raise StyleError(f"{what} {name!r} must be {kind}, got {value!r}", field=name)
        if not math.isfinite(value):
            raise StyleError(f"{what} {name!r} must be finite, got {value!r}", field=name)
        if self.integer:
            if float(value) != int(value):
                raise StyleError(f"{what} {name!r} must be an integer, got {value!r}",
                                 field=name)
            value = int(value)
        else:
            value = float(value)
        if not self.min <= value <= self.max:
            raise StyleError(f"{what} {name!r} must lie in [{self.min}, {self.max}], "
                             f"got {value!r}", field=name)
        return value


def parameters_of(cls):
    """The :class:`Parameter` descriptions of a :class:`ParameterSet` class.

    Returns
    -------
    tuple of Parameter
        In declaration order.
    """
    out = []
    for f in fields(cls):
        m = f.metadata
        out.append(Parameter(
            name=f.name, default=f.default, min=m["range"][0], max=m["range"][1],
            ga_min=m["ga_range"][0], ga_max=m["ga_range"][1], group=m["group"],
            label=m["label"], help=m["help"], integer=m["integer"], unit=m["unit"],
            choices=m["choices"], scale=m["scale"], notation=m["notation"],
            level=m["level"]))
    return tuple(out)


class ParameterSet:
    """Base of the frozen parameter dataclasses of painters.

    Subclasses are ``@dataclass(frozen=True)`` with every field declared by
    :func:`param`; they may set :attr:`kind` (used in error messages) and
    override :meth:`_check_joint` for constraints between fields.
    """

    #: How error messages name a field ("style field 'opacity' must ...").
    kind = "parameter"

    def __post_init__(self):
        for p in parameters_of(type(self)):
            object.__setattr__(self, p.name, p.check(getattr(self, p.name), self.kind))
        self._check_joint()

    def _check_joint(self):
        """Raise :class:`StyleError` if fields contradict each other."""

    def replace(self, **changes):
        """Return a copy with ``changes`` applied (validated)."""
        unknown = sorted(set(changes) - {f.name for f in fields(self)})
        if unknown:
            raise StyleError(f"unknown {self.kind} {unknown[0]!r}", field=unknown[0])
        return dataclasses.replace(self, **changes)

    def scaled(self, factor):
        """The parameters for the same painting made ``factor`` times as large.

        Every size in pixels (``unit="px"``) is multiplied by ``factor``,
        rounded for integers and clamped to its range; everything else is
        kept.  A preview painted at a quarter of a painting's size with
        ``scaled(0.25)`` has strokes of the same size relative to the picture.
        Subclasses whose fields constrain each other override
        :meth:`_fit_scaled` to keep the result valid.

        Parameters
        ----------
        factor : float
            Positive and finite.

        Returns
        -------
        ParameterSet
            Of the same class.
        """
        if isinstance(factor, bool) or not isinstance(factor, numbers.Real) or \
                not math.isfinite(factor) or factor <= 0:
            raise ValueError(f"factor must be a positive finite number, got {factor!r}")
        values = self.to_dict()
        for p in parameters_of(type(self)):
            if p.unit != "px" or p.choices:
                continue
            value = min(p.max, max(p.min, values[p.name] * float(factor)))
            values[p.name] = int(round(value)) if p.integer else value
        return type(self)(**self._fit_scaled(values))

    def _fit_scaled(self, values):
        """Adjust the values :meth:`scaled` computed so they satisfy
        :meth:`_check_joint` (default: as they are)."""
        return values

    def to_dict(self):
        """The values as a plain JSON-compatible dict, in declaration order."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_dict(cls, data, *, base=None):
        """Build from a dict, optionally as overrides of ``base``.

        Parameters
        ----------
        data : dict
            Values; unknown keys are an error, missing ones come from
            ``base`` (default: the declared defaults).
        base : instance of this class, optional

        Raises
        ------
        StyleError
            Naming the unknown or invalid field.
        """
        if not isinstance(data, dict):
            raise StyleError(f"{cls.kind}s must be given as a JSON object, got "
                             f"{type(data).__name__}")
        names = {f.name for f in fields(cls)}
        for key in data:
            if key not in names:
                raise StyleError(f"unknown {cls.kind} {key!r}", field=str(key))
        values = (base if base is not None else cls()).to_dict()
        values.update(data)
        return cls(**values)

    @classmethod
    def parameter_info(cls):
        """Every field's description as a dict (see :meth:`Parameter.to_dict`)."""
        return [p.to_dict() for p in parameters_of(cls)]

    @classmethod
    def schema(cls):
        """JSON Schema (draft 2020-12) of a full or partial parameter object."""
        return {"type": "object", "additionalProperties": False,
                "properties": {p.name: p.schema() for p in parameters_of(cls)}}
