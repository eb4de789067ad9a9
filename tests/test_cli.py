import json
import subprocess
import sys

import numpy as np
import pytest

import painter
from painter.cli import main


@pytest.fixture()
def photo(tmp_path, astronaut_small):
    path = tmp_path / "in.png"
    path.write_bytes(painter.encode_png(astronaut_small))
    return path


@pytest.fixture()
def photo_any(tmp_path, astronaut_any):
    """The astronaut as a PNG file, on each test canvas (square, then odd)."""
    path = tmp_path / "in.png"
    path.write_bytes(painter.encode_png(astronaut_any))
    return path, astronaut_any.shape[:2]


def test_paint_writes_png_svg_and_json(tmp_path, photo_any, capsys):
    photo, (height, width) = photo_any
    out, svg, js = tmp_path / "out.png", tmp_path / "out.svg", tmp_path / "s.json"
    code = main(["paint", str(photo), "-o", str(out), "--preset", "van-gogh", "--seed", "3",
                 "--svg", str(svg), "--strokes", str(js), "--set", "opacity=0.8",
                 "--max-size", "64"])
    assert code == 0
    img = painter.load_image(out.read_bytes())
    # The longest side shrinks to 64 and the aspect ratio is kept.
    assert img.shape[2] == 3 and max(img.shape[:2]) == 64
    assert abs(img.shape[1] / img.shape[0] - width / height) < 0.05 * width / height
    assert svg.read_text().startswith("<?xml") or "<svg" in svg.read_text()
    doc = json.loads(js.read_text())
    assert (doc["width"], doc["height"]) == (img.shape[1], img.shape[0])
    assert all(s["color"][3] == 0.8 for s in doc["strokes"])


def test_style_file_and_no_lighting(tmp_path, photo_any):
    photo, shape = photo_any
    style = tmp_path / "style.json"
    style.write_text(json.dumps({"stroke_size": 8, "layers": 2}))
    out = tmp_path / "o.png"
    assert main(["paint", str(photo), "-o", str(out), "--style", str(style),
                 "--no-lighting", "--quiet"]) == 0
    assert painter.load_image(out.read_bytes()).shape[:2] == shape


@pytest.mark.parametrize("argv,needle", [
    (["paint", "missing.png", "-o", "x.png"], "missing.png"),
    (["paint", "{photo}", "-o", "x.png", "--preset", "cubist"], "cubist"),
    (["paint", "{photo}", "-o", "x.png", "--set", "opacity=7"], "opacity"),
    (["paint", "{photo}", "-o", "x.png", "--set", "nonsense"], "KEY=VALUE"),
    (["paint", "{photo}", "-o", "x.png", "--ordering", "hsv:Q(min)"], "Q"),
    (["paint", "{bad}", "-o", "x.png"], "bad.png"),
])
def test_errors_are_one_line_exit_2(argv, needle, photo, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    bad = tmp_path / "bad.png"
    bad.write_bytes(b"\x89PNG\r\n\x1a\n garbage")
    argv = [a.format(photo=photo, bad=bad) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and len(err.splitlines()) == 1 and "Traceback" not in err


def test_presets_lists_all(capsys):
    assert main(["presets"]) == 0
    out = capsys.readouterr().out
    for name in painter.PRESETS:
        assert name in out


def test_console_script_runs_as_a_process(photo, tmp_path):
    out = tmp_path / "p.png"
    proc = subprocess.run([sys.executable, "-m", "server.commands", "paint", str(photo), "-o",
                           str(out), "--quiet"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert out.stat().st_size > 100
    proc = subprocess.run([sys.executable, "-m", "server.commands", "paint", str(photo),
                           "-o", str(out), "--seed", "x"], capture_output=True, text=True)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr


def test_every_registered_painter_paints_from_the_command_line(tmp_path, photo_any):
    from painter.painters.registry import available_painters
    photo, (height, width) = photo_any
    for name, spec in available_painters().items():
        out, js = tmp_path / f"{name}.png", tmp_path / f"{name}.json"
        p = spec.parameters[0]
        value = p.max if p.default != p.max else p.min
        assert main(["paint", str(photo), "-o", str(out), "--painter", name, "--seed", "2",
                     "--set", f"{p.name}={value}", "--strokes", str(js), "--quiet"]) == 0
        assert painter.load_image(out.read_bytes()).shape[:2] == (height, width)
        assert json.loads(js.read_text())["width"] == width


def test_segmentation_painter_with_chosen_parameters(tmp_path, photo):
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    params = tmp_path / "p.json"
    params.write_text(json.dumps({"pleasure": 0.95, "arousal": 0.1, "jaggedness": 1}))
    assert main(["paint", str(photo), "-o", str(a), "--painter", "segmentation",
                 "--params", str(params), "--quiet"]) == 0
    assert main(["paint", str(photo), "-o", str(b), "--painter", "segmentation",
                 "--quiet"]) == 0
    assert a.read_bytes() != b.read_bytes()


@pytest.mark.parametrize("argv, needle", [
    (["--painter", "cubist"], "unknown painter 'cubist'"),
    (["--painter", "segmentation", "--set", "wobble=1"], "unknown segmentation parameter"),
    (["--painter", "segmentation", "--set", "pleasure=2"], "'pleasure' must lie in"),
    (["--painter", "segmentation", "--preset", "van-gogh"], "unknown preset 'van-gogh'"),
])
def test_painter_errors_are_one_line_exit_2(argv, needle, photo, tmp_path, capsys):
    assert main(["paint", str(photo), "-o", str(tmp_path / "x.png"), *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and len(err.splitlines()) == 1


def test_painters_lists_parameters_and_json(capsys):
    assert main(["painters"]) == 0
    out = capsys.readouterr().out
    assert "layered" in out and "segmentation" in out and "direction_source" in out
    assert main(["painters", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    names = [p["name"] for p in doc["painters"]]
    assert names[:1] == ["layered"] and "segmentation" in names


def test_paint_with_the_salience_ordering(tmp_path, photo, capsys):
    out, js = tmp_path / "out.png", tmp_path / "s.json"
    assert main(["paint", str(photo), "-o", str(out), "--ordering", "salience",
                 "--max-size", "48", "--strokes", str(js)]) == 0
    from painter.order import stroke_salience
    from painter.salience import measure_salience

    doc = json.loads(js.read_text())
    image = painter.load_image(photo.read_bytes())
    from painter.imageio import resize_to_max

    sal = measure_salience(resize_to_max(image, 48)).salience
    first = [s for s in doc["strokes"] if s["layer"] == doc["strokes"][0]["layer"]]
    points = np.concatenate([np.asarray(s["points"], np.float32) for s in first])
    offsets = np.cumsum([0] + [len(s["points"]) for s in first])
    keys = stroke_salience(points, offsets, sal)   # (JSON points are rounded to 0.001 px)
    assert len(keys) > 10 and np.mean(np.diff(keys) >= 0) > 0.95
    capsys.readouterr()
    assert main(["paint", str(photo), "-o", str(out), "--ordering", "salient"]) == 2
    assert "salient" in capsys.readouterr().err
