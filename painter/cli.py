"""Command line of the painting engine: ``painterly paint``, ``paint-video``, ``painters``,
``presets``, ``salience`` and ``train-salience``.

``painterly paint --painter NAME`` paints with any registered painter
(:mod:`painter.painters.registry`; ``layered`` by default), its parameters
given by ``--preset``, ``--params FILE.json`` and ``--set KEY=VALUE``, or all of
a studio project's settings by ``--project FILE.json`` (:mod:`painter.project`).  With
``--painter salience``, ``--generations N`` runs the genetic search of
:mod:`painter.painters.salience.evolve` instead of one pass.
``painterly salience`` writes a photo's salience map (and its classes);
``painterly train-salience`` trains a salience model from photos and label
masks (:data:`MASK_HELP`).

Every failure the user can cause (a missing or bad file, an unknown preset, a
bad value) prints one line on stderr and exits with status 2.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from .errors import PainterError

__all__ = ["main", "build_parser"]

EXIT_USAGE = 2

#: The label-mask convention of ``train-salience``.
MASK_HELP = ("one label PNG per image, of its size, single-channel 8-bit: 0 = unlabelled "
             "(ignored), 1 = not salient, 2 = the first class of --classes, 3 = the second, "
             "and so on")


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def build_parser(prog="painterly"):
    parser = _Parser(prog=prog, description="Turn photographs into stroke-based paintings.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    p = sub.add_parser("paint", help="paint an image")
    p.add_argument("input", nargs="?", default=None,
                   help="photo to paint (PNG, JPEG, WebP, BMP, TIFF or GIF); with --project, "
                        "default the project's photo")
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
    p.add_argument("--project", default=None, metavar="FILE.json",
                   help="paint a project file (the studio's export): its painter, style, "
                        "regions, elements and options; --set, --seed, --max-size, "
                        "--ordering and --no-lighting override it")
    p.add_argument("--seed", type=int, default=None, help="random seed (default 0)")
    p.add_argument("--max-size", type=int, default=None, metavar="PX",
                   help="shrink the photo so its longest side is at most PX")
    p.add_argument("--ordering", default="random",
                   help="stroke order: random, salience (least salient first), rgb-min, rgb-max "
                        "or hsv:H(min)S(min)V(min)[@deg]")
    p.add_argument("--svg", default=None, metavar="F", help="also write the strokes as SVG")
    p.add_argument("--strokes", default=None, metavar="F", help="also write the stroke JSON")
    p.add_argument("--no-lighting", action="store_true", help="skip the lighting post-process")
    p.add_argument("--salience-model", default=None, metavar="NAME_OR_FILE",
                   help="salience painter: the salience model (built-in name or .npz file; "
                        "default: the built-in 'default')")
    p.add_argument("--generations", type=int, default=None, metavar="N",
                   help="salience painter: run the genetic search for at most N generations "
                        "(default: one pass)")
    p.add_argument("--population", type=int, default=50, metavar="P",
                   help="salience painter with --generations: paintings per generation "
                        "(default 50, at least 4)")
    p.add_argument("--ga-state", default=None, metavar="FILE.npz",
                   help="salience painter with --generations: store the search after every "
                        "generation in FILE; if FILE exists, resume from it (its parameters "
                        "and population size apply)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    s = sub.add_parser("salience", help="write the salience map of a photo",
                       description="Measure the salience of a photo (rarity x visibility x "
                                   "feature class) and write it as a grey PNG.")
    s.add_argument("input", help="photo")
    s.add_argument("-o", "--output", required=True, help="salience map (grey PNG)")
    s.add_argument("--classes", default=None, metavar="F",
                   help="also write the feature classes as a colour PNG (edge red, ridge "
                        "green, corner blue, ..., not salient black; brightness = salience)")
    s.add_argument("--model", default="default", metavar="NAME_OR_FILE",
                   help="salience model: built-in name or .npz / .json file (default: default)")
    s.add_argument("--jnd", type=float, default=None, help="just noticeable difference τ")
    s.add_argument("--jnd-spread", type=float, default=None, help="its spread σ")
    s.add_argument("--max-size", type=int, default=None, metavar="PX",
                   help="shrink the photo so its longest side is at most PX")
    s.add_argument("--stretch", action="store_true",
                   help="scale the map so its largest value is white")
    t = sub.add_parser("train-salience", help="train a salience model from labelled photos",
                       description="Train a salience model. Masks: " + MASK_HELP + ".")
    t.add_argument("images", nargs="+", metavar="IMAGE", help="training photos")
    t.add_argument("--masks", nargs="+", required=True, metavar="MASK",
                   help="label masks, one per image in the same order: " + MASK_HELP)
    t.add_argument("-o", "--output", required=True, help="model file to write (.npz)")
    t.add_argument("--classes", default="edge,ridge,corner",
                   help="comma-separated class names for mask values 2, 3, ... "
                        "(default edge,ridge,corner)")
    t.add_argument("--name", default=None, help="model name (default: the output's stem)")
    t.add_argument("--clusters", type=int, default=8, help="cluster centres per class")
    t.add_argument("--samples", type=int, default=3000,
                   help="examples per class and image")
    t.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    v = sub.add_parser("paint-video", help="paint a video with living strokes")
    v.add_argument("input", help="clip to paint: MP4, WebM, MOV, GIF, a folder or zip of "
                                 "frames, or a still image")
    v.add_argument("-o", "--output", required=True, help="where to write the painting: an MP4, or a WebM (VP8, "
                        "plays in browsers) when the name ends in .webm")
    vgroup = v.add_mutually_exclusive_group()
    vgroup.add_argument("--preset", default=None, help="the layered painter's preset "
                                                       "(default impressionist)")
    vgroup.add_argument("--params", "--style", dest="params", default=None,
                        metavar="FILE.json", help="style parameters as JSON")
    v.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override one style parameter (repeatable)")
    v.add_argument("--keyframes", default=None, metavar="FILE.json",
                   help="styles, region maps and design elements at keyframes (README)")
    v.add_argument("--video-set", action="append", default=[], metavar="KEY=VALUE",
                   help="a video option: capacity, lifetime, bottom_lifetime, "
                        "coverage_threshold, field_window, flow (repeatable)")
    v.add_argument("--frames-dir", default=None, metavar="DIR",
                   help="also write the painted frames as PNGs into DIR")
    v.add_argument("--zip", default=None, metavar="F", help="also write the PNG frames as a zip")
    v.add_argument("--strokes-dir", default=None, metavar="DIR",
                   help="also write every frame's stroke JSON into DIR")
    v.add_argument("--work-dir", default=None, metavar="DIR",
                   help="keep frames, state and flow in DIR; run again to resume")
    v.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    v.add_argument("--max-size", type=int, default=None, metavar="PX",
                   help="shrink frames so their longest side is at most PX")
    v.add_argument("--max-frames", type=int, default=None, metavar="N",
                   help="refuse clips of more than N frames (default 900)")
    v.add_argument("--still-frames", type=int, default=24, metavar="N",
                   help="frames made from a still image (default 24)")
    v.add_argument("--fps", type=float, default=None,
                   help="frame rate of a folder, zip or still image (default 24)")
    v.add_argument("--ordering", default="random", help="order of each frame's new strokes")
    v.add_argument("--no-lighting", action="store_true", help="skip the lighting post-process")
    v.add_argument("--quiet", action="store_true", help="no progress bar")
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
    from .painters.registry import get_painter
    from .rng import check_seed

    if args.project:
        return _paint_project(args)
    if args.input is None:
        raise _UsageError("a photo to paint is required (or --project FILE.json)")
    if args.seed is None:
        args.seed = 0
    spec = get_painter(args.painter)
    params = _params_from_args(args, spec)
    t0 = time.perf_counter()
    image = _load_photo(args.input, args.max_size)
    check_seed(args.seed, name="--seed")
    if args.generations is not None and spec.name != "salience":
        raise _UsageError(f"--generations is for the salience painter, not {spec.name!r}")
    if args.generations is None and (args.population != 50 or args.ga_state):
        raise _UsageError(f"{'--population' if args.population != 50 else '--ga-state'} "
                          "needs --generations")
    if args.salience_model is not None and "salience_model" not in spec.options:
        raise _UsageError(f"painter {spec.name!r} does not take --salience-model")
    bar = _Bar(not args.quiet and sys.stderr.isatty())
    try:
        if args.generations is not None:
            result = _evolve(args, image, params, bar)
        else:
            result = _paint_once(args, spec, image, params, bar)
    finally:
        bar.close()
    return _write_painting(args, spec, result, t0)


def _paint_project(args):
    """``paint --project FILE.json [photo]``: the project's painting (painter.project)."""
    import dataclasses

    from . import imageio
    from .project import paint_project, parse_project
    from .rng import check_seed

    given = [flag for flag, used in (("--painter", args.painter != "layered"),
                                      ("--preset", args.preset is not None),
                                      ("--params", args.params is not None),
                                      ("--generations", args.generations is not None),
                                      ("--ga-state", args.ga_state is not None))
             if used]
    if given:
        raise _UsageError(f"{given[0]} cannot be combined with --project (the project names "
                          "its painter and style; use --set to change a parameter)")
    project = parse_project(_read_json(args.project, "project file"),
                            require_photo=args.input is None)
    changes = dict(project.params)
    for item in args.set:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise _UsageError(f"--set expects KEY=VALUE, got {item!r}")
        changes[key.strip()] = _parse_value(value.strip())
    options = dict(project.options)
    if args.ordering != "random":
        options["ordering"] = args.ordering
    if args.no_lighting:
        options["lighting"] = False
    project = dataclasses.replace(project, params=changes, options=options)
    t0 = time.perf_counter()
    if args.input is not None:
        image = _load_photo(args.input)
    else:
        try:
            image = imageio.load_image(project.photo)
        except PainterError as exc:
            raise _UsageError(f"{args.project}: photo: {exc}") from None
    if args.max_size is not None and args.max_size < 1:
        raise _UsageError(f"--max-size must be a positive integer, got {args.max_size}")
    if args.seed is not None:
        check_seed(args.seed, name="--seed")
    bar = _Bar(not args.quiet and sys.stderr.isatty())
    try:
        result = paint_project(project, image, seed=args.seed, max_size=args.max_size,
                               progress=bar)
    finally:
        bar.close()
    from .painters.registry import get_painter
    return _write_painting(args, get_painter(project.painter), result, t0)


def _evolve(args, image, params, bar):
    from .painters.salience import evolve

    if args.generations < 1:
        raise _UsageError(f"--generations must be at least 1, got {args.generations}")
    if args.population < 4:
        raise _UsageError(f"--population must be at least 4, got {args.population}")

    import os

    state = None
    if args.ga_state and os.path.exists(args.ga_state):
        from .painters.salience import GAState
        try:
            with open(args.ga_state, "rb") as fh:
                state = GAState.from_bytes(fh.read())
        except OSError as exc:
            raise _UsageError(f"cannot read {args.ga_state!r}: {exc.strerror}") from None

    def report(state):
        if args.ga_state:
            _write(args.ga_state, state.to_bytes())
        if not args.quiet and not sys.stderr.isatty():
            s = state.history[-1]
            print(f"generation {s.generation}: best {s.best:.5f}, mean {s.mean:.5f}",
                  file=sys.stderr)

    return evolve(image, params, generations=args.generations, population=args.population,
                  seed=args.seed, model=args.salience_model or "default", state=state,
                  lighting=not args.no_lighting, progress=bar,
                  on_generation=report).painting


def _paint_once(args, spec, image, params, bar):
    options = {"ordering": args.ordering, "lighting": not args.no_lighting}
    asked = {"ordering": args.ordering != "random", "lighting": args.no_lighting}
    for name, flag in (("ordering", "--ordering"), ("lighting", "--no-lighting")):
        if asked[name] and name not in spec.options:
            raise _UsageError(f"painter {spec.name!r} does not take {flag}")
    if args.salience_model is not None:
        options["salience_model"] = args.salience_model
    return spec.paint(image, params, seed=args.seed, progress=bar,
                      **{k: v for k, v in options.items() if k in spec.options})


def _write_painting(args, spec, result, t0):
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


def _load_photo(path, max_size=None):
    from . import imageio

    try:
        image = imageio.load_image(path)
    except PainterError as exc:
        raise _UsageError(f"{path}: {exc}") from None
    if max_size is not None:
        if max_size < 1:
            raise _UsageError(f"--max-size must be a positive integer, got {max_size}")
        image = imageio.resize_to_max(image, max_size)
    return image


def _read_json(path, what):
    try:
        with open(path, encoding="utf-8") as fh:
            return json.load(fh)
    except OSError as exc:
        raise _UsageError(f"cannot read {what} {path!r}: {exc.strerror}") from None
    except ValueError as exc:
        raise _UsageError(f"{what} {path!r} is not valid JSON: {exc}") from None


def _paint_video(args):
    import os

    from .errors import PainterError
    from .painters.registry import get_painter
    from .rng import check_seed
    from .video import FlowStore, VideoLimits, VideoOptions, compute_flow, load_video
    from .video.job import assemble_video, paint_to_directory, read_frames
    from .video.keyframes import keyframes_from_json
    from .video.painter import paint_frames

    spec = get_painter("layered")
    style = _params_from_args(args, spec)
    check_seed(args.seed, name="--seed")
    changes = {}
    for item in args.video_set:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise _UsageError(f"--video-set expects KEY=VALUE, got {item!r}")
        changes[key.strip()] = _parse_value(value.strip())
    if isinstance(changes.get("flow"), str):
        from .video.painter import FLOW_CHOICES
        if changes["flow"] not in FLOW_CHOICES:
            raise _UsageError(f"--video-set flow must be one of {', '.join(FLOW_CHOICES)}")
        changes["flow"] = FLOW_CHOICES.index(changes["flow"])
    options = VideoOptions.from_dict(changes)
    for name in ("max_size", "max_frames", "still_frames"):
        value = getattr(args, name)
        if value is not None and value < 1:
            raise _UsageError(f"--{name.replace('_', '-')} must be a positive integer, "
                              f"got {value}")
    limits = VideoLimits() if args.max_frames is None else VideoLimits(max_frames=args.max_frames)
    t0 = time.perf_counter()
    try:
        clip = load_video(args.input, limits=limits, max_size=args.max_size, fps=args.fps,
                          still_frames=args.still_frames)
    except PainterError as exc:
        raise _UsageError(f"{args.input}: {exc}") from None
    keyframes = None
    if args.keyframes:
        keyframes = keyframes_from_json(_read_json(args.keyframes, "keyframes file"),
                                        base=style, shape=clip.shape,
                                        base_dir=os.path.dirname(os.path.abspath(args.keyframes)))
    bar = _Bar(not args.quiet and sys.stderr.isatty())
    kwargs = {"seed": args.seed, "keyframes": keyframes, "options": options,
              "ordering": args.ordering, "lighting": not args.no_lighting}
    try:
        if args.work_dir:
            store = FlowStore(os.path.join(args.work_dir, "flow"))
            flow = store.get(clip, method=options.flow_method) if len(clip) > 1 else None
            paint_to_directory(clip, args.work_dir, style, flow=flow, progress=bar,
                               strokes=bool(args.strokes_dir), **kwargs)
            frames = read_frames(args.work_dir, 0, len(clip))
        else:
            flow = compute_flow(clip, method=options.flow_method) if len(clip) > 1 else None
            frames = []
            from .imageio import to_uint8
            for f in paint_frames(clip, style, flow=flow, progress=bar, **kwargs):
                frames.append(to_uint8(f.canvas))
                if args.strokes_dir:
                    _write(os.path.join(args.strokes_dir, f"frame_{f.index:06d}.json"),
                           f.strokes.to_json().encode(), mkdir=True)
            import numpy as np
            frames = np.stack(frames)
    finally:
        bar.close()
    if args.work_dir and args.strokes_dir:
        import shutil
        os.makedirs(args.strokes_dir, exist_ok=True)
        for name in sorted(os.listdir(os.path.join(args.work_dir, "strokes"))):
            shutil.copy(os.path.join(args.work_dir, "strokes", name), args.strokes_dir)
    try:
        codec = assemble_video(frames, fps=clip.fps, mp4=args.output, zip_path=args.zip)
    except PainterError as exc:
        raise _UsageError(str(exc)) from None
    if args.frames_dir:
        from .imageio import encode_png
        for k, frame in enumerate(frames):
            _write(os.path.join(args.frames_dir, f"frame_{k:06d}.png"),
                   encode_png(frame.astype("float32") / 255), mkdir=True)
    if not args.quiet:
        from .video.io import CODEC_NAMES
        seconds = time.perf_counter() - t0
        h, w = clip.shape
        print(f"painted {len(frames)} frames of {w}x{h} in {seconds:.1f} s "
              f"({len(frames) / seconds:.2f} frames/s), codec {codec} "
              f"({CODEC_NAMES.get(codec, codec)}) -> {args.output}",
              file=sys.stderr)
    return 0


def _write(path, data, *, mkdir=False):
    import os
    try:
        if mkdir:
            os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
        with open(path, "wb") as fh:
            fh.write(data)
    except OSError as exc:
        raise _UsageError(f"cannot write {path!r}: {exc.strerror}") from None


def _salience(args):
    import numpy as np

    from .imageio import encode_png
    from .salience import JND, JND_SPREAD, class_image, load_model, measure_salience

    model = load_model(args.model)
    image = _load_photo(args.input, args.max_size)
    t0 = time.perf_counter()
    result = measure_salience(image, model=model,
                              jnd=JND if args.jnd is None else args.jnd,
                              jnd_spread=JND_SPREAD if args.jnd_spread is None
                              else args.jnd_spread)
    sal = result.salience
    if args.stretch:
        sal = sal / max(float(sal.max()), 1e-6)
    _write(args.output, encode_png(np.repeat(sal[..., None], 3, axis=2)))
    if args.classes:
        _write(args.classes, encode_png(class_image(result)))
    h, w = sal.shape
    print(f"salience of {w}x{h} with model {result.model!r} "
          f"({', '.join(result.class_names)}) in {time.perf_counter() - t0:.2f} s, "
          f"mean {float(result.salience.mean()):.3f} -> {args.output}", file=sys.stderr)
    return 0


def _read_mask(path):
    import numpy as np
    from PIL import Image

    try:
        with Image.open(path) as im:
            im.load()
            mode = im.mode
            arr = np.asarray(im)
    except (OSError, ValueError) as exc:
        raise _UsageError(f"cannot read mask {path!r}: {exc}") from None
    if arr.ndim == 3:
        if arr.shape[2] == 4:
            arr = arr[..., :3]
        if not (np.all(arr[..., 0] == arr[..., 1]) and np.all(arr[..., 0] == arr[..., 2])):
            raise _UsageError(f"mask {path!r} must be a single-channel label image (mode "
                              f"{mode}); {MASK_HELP}")
        arr = arr[..., 0]
    return arr.astype(np.int32)


def _train_salience(args):
    import os

    from .rng import check_seed
    from .salience import SalienceError, train_model

    check_seed(args.seed, name="--seed")
    if len(args.masks) != len(args.images):
        raise _UsageError(f"--masks needs one mask per image: {len(args.images)} images, "
                          f"{len(args.masks)} masks")
    classes = tuple(c.strip() for c in args.classes.split(",") if c.strip())
    if not classes:
        raise _UsageError(f"--classes needs at least one name, got {args.classes!r}")
    images = [_load_photo(p) for p in args.images]
    masks = [_read_mask(p) for p in args.masks]
    for img_path, mask_path, img, mask in zip(args.images, args.masks, images, masks):
        if mask.shape != img.shape[:2]:
            raise _UsageError(f"mask {mask_path!r} is {mask.shape[1]}x{mask.shape[0]}, but "
                              f"image {img_path!r} is {img.shape[1]}x{img.shape[0]}")
    name = args.name or os.path.splitext(os.path.basename(args.output))[0]
    try:
        model = train_model(images, masks, classes=classes, name=name,
                            clusters=args.clusters, samples=args.samples, seed=args.seed)
    except SalienceError as exc:
        raise _UsageError(str(exc)) from None
    _write(args.output, model.to_bytes())
    print(f"trained {model!r} on {len(images)} images -> {args.output}", file=sys.stderr)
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
    args = build_parser().parse_args(argv)
    try:
        if args.command == "paint":
            return _paint(args)
        if args.command == "paint-video":
            return _paint_video(args)
        if args.command == "painters":
            return _painters(args)
        if args.command == "salience":
            return _salience(args)
        if args.command == "train-salience":
            return _train_salience(args)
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
