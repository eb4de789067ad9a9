"""Command line of the painting engine: ``painterly paint``, ``painters`` and ``presets``.

``painterly paint --painter NAME`` paints with any registered painter
(:mod:`painter.painters.registry`; ``layered`` by default), its parameters
given by ``--preset``, ``--params FILE.json`` and ``--set KEY=VALUE``.

Every failure the user can cause (a missing or bad file, an unknown preset, a
bad value) prints one line on stderr and exits with status 2.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

__all__ = ["main", "build_parser"]

EXIT_USAGE = 2


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def build_parser(prog="painterly"):
    parser = _Parser(prog=prog, description="Turn photographs into stroke-based paintings.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    p = sub.add_parser("paint", help="paint an image")
    p.add_argument("input", help="photo to paint (PNG, JPEG, WebP, BMP, TIFF or GIF)")
    p.add_argument("-o", "--output", required=True, help="where to write the painting (PNG)")
    p.add_argument("--painter", default="layered",
                   help="painting algorithm (see `painterly painters`; default layered)")
    group = p.add_mutually_exclusive_group()
    group.add_argument("--preset", default=None,
                       help="the painter's preset to start from (see `painterly presets`)")
    group.add_argument("--params", "--style", dest="params", default=None, metavar="FILE.json",
                       help="parameters as JSON (full or partial; for the layered painter "
                            "over the impressionist preset)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override one parameter (repeatable)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--max-size", type=int, default=None, metavar="PX",
                   help="shrink the photo so its longest side is at most PX")
    p.add_argument("--ordering", default="random",
                   help="stroke order: random, rgb-min, rgb-max or hsv:H(min)S(min)V(min)[@deg]")
    p.add_argument("--svg", default=None, metavar="F", help="also write the strokes as SVG")
    p.add_argument("--strokes", default=None, metavar="F", help="also write the stroke JSON")
    p.add_argument("--no-lighting", action="store_true", help="skip the lighting post-process")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    sub.add_parser("presets", help="list the presets of every painter")
    q = sub.add_parser("painters", help="list the painters and their parameters")
    q.add_argument("--json", action="store_true", help="as JSON (what GET /api/v1/painters gives)")
    return parser


def _parse_value(text):
    try:
        return json.loads(text)
    except ValueError:
        return text


def _params_from_args(args, spec):
    """The painter's validated parameters from --preset, --params and --set."""
    default = spec.default_preset
    if args.params:
        try:
            with open(args.params, encoding="utf-8") as fh:
                data = json.load(fh)
        except OSError as exc:
            raise _UsageError(f"cannot read parameter file {args.params!r}: "
                              f"{exc.strerror}") from None
        except ValueError as exc:
            raise _UsageError(f"parameter file {args.params!r} is not valid JSON: "
                              f"{exc}") from None
        params = spec.make_params(_as_object(data, args.params), preset=default)
    else:
        params = spec.make_params(preset=args.preset or default)
    changes = {}
    for item in args.set:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise _UsageError(f"--set expects KEY=VALUE, got {item!r}")
        changes[key.strip()] = _parse_value(value.strip())
    return spec.params.from_dict(changes, base=params) if changes else params


def _as_object(data, path):
    if not isinstance(data, dict):
        raise _UsageError(f"parameter file {path!r} must hold a JSON object, got "
                          f"{type(data).__name__}")
    return data


class _UsageError(Exception):
    pass


class _Bar:
    """tqdm progress bar on stderr driven by the engine's progress callback."""

    def __init__(self, enabled):
        self.bar = None
        if enabled:
            from tqdm import tqdm
            self.bar = tqdm(total=100, file=sys.stderr, unit="%", leave=False,
                            bar_format="{desc:<24} {bar} {n_fmt}% [{elapsed}]")

    def __call__(self, fraction, stage):
        if self.bar is not None:
            self.bar.set_description_str(stage)
            self.bar.update(int(round(fraction * 100)) - self.bar.n)

    def close(self):
        if self.bar is not None:
            self.bar.close()


def _paint(args):
    from . import imageio
    from .errors import PainterError
    from .painters.registry import get_painter
    from .rng import check_seed

    spec = get_painter(args.painter)
    params = _params_from_args(args, spec)
    t0 = time.perf_counter()
    try:
        image = imageio.load_image(args.input)
    except PainterError as exc:
        raise _UsageError(f"{args.input}: {exc}") from None
    if args.max_size is not None:
        if args.max_size < 1:
            raise _UsageError(f"--max-size must be a positive integer, got {args.max_size}")
        image = imageio.resize_to_max(image, args.max_size)
    check_seed(args.seed, name="--seed")
    bar = _Bar(not args.quiet and sys.stderr.isatty())
    try:
        options = {"ordering": args.ordering, "lighting": not args.no_lighting}
        asked = {"ordering": args.ordering != "random", "lighting": args.no_lighting}
        for name, flag in (("ordering", "--ordering"), ("lighting", "--no-lighting")):
            if asked[name] and name not in spec.options:
                raise _UsageError(f"painter {spec.name!r} does not take {flag}")
        result = spec.paint(image, params, seed=args.seed, progress=bar,
                            **{k: v for k, v in options.items() if k in spec.options})
    finally:
        bar.close()
    outputs = [(args.output, result.to_png())]
    if args.svg:
        outputs.append((args.svg, result.to_svg().encode("utf-8")))
    if args.strokes:
        outputs.append((args.strokes, result.strokes_json().encode("utf-8")))
    for path, data in outputs:
        try:
            with open(path, "wb") as fh:
                fh.write(data)
        except OSError as exc:
            raise _UsageError(f"cannot write {path!r}: {exc.strerror}") from None
    h, w = result.canvas.shape[:2]
    if not args.quiet:
        marks = "strokes" if result.shapes is None else "shapes"
        print(f"painted {w}x{h} with {spec.name}, {result.stroke_count} {marks} in "
              f"{result.timings['total']:.2f} s (process {time.perf_counter() - t0:.2f} s) "
              f"-> {args.output}", file=sys.stderr)
    return 0


def _presets():
    from .painters.registry import available_painters

    for spec in available_painters().values():
        if not spec.presets:
            continue
        width = max(len(n) for n in spec.presets)
        print(f"{spec.name}:")
        for p in spec.presets.values():
            print(f"  {p.name:<{width}}  {p.label}: {p.description} [{p.source}]")
    return 0


def _painters(args):
    from .painters.registry import available_painters

    painters = available_painters()
    if args.json:
        print(json.dumps({"painters": [s.to_dict() for s in painters.values()]}, indent=2))
        return 0
    for spec in painters.values():
        print(f"{spec.name}  {spec.label}: {spec.description} [{spec.source}]")
        for p in spec.parameters:
            kind = ("|".join(p.choices) if p.choices else
                    f"{'int' if p.integer else 'number'} {p.min:g}..{p.max:g}")
            print(f"    {p.name:<18} {kind:<20} default {p.default!s:<6} {p.label}")
        if spec.options:
            print(f"    options: {', '.join(sorted(spec.options))}")
    return 0


def main(argv=None):
    """Run the command line; returns the exit status."""
    from .errors import PainterError

    args = build_parser().parse_args(argv)
    try:
        if args.command == "paint":
            return _paint(args)
        if args.command == "painters":
            return _painters(args)
        return _presets()
    except (PainterError, _UsageError) as exc:
        print(f"painterly: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("painterly: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:            # e.g. `painterly painters | head`
        import os
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
