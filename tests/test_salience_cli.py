"""`painterly salience`, `painterly train-salience` and `paint --painter salience`."""

import numpy as np
import pytest
from PIL import Image

import painter
from painter.cli import main
from painter.salience import load_model


@pytest.fixture()
def photo(tmp_path, photo_at):
    img = photo_at((57, 74), "astronaut")
    path = tmp_path / "in.png"
    path.write_bytes(painter.encode_png(img))
    return path, img


def test_salience_writes_map_and_classes(tmp_path, photo, capsys):
    path, img = photo
    out, cls = tmp_path / "map.png", tmp_path / "cls.png"
    assert main(["salience", str(path), "-o", str(out), "--classes", str(cls)]) == 0
    sal = painter.load_image(out.read_bytes())
    assert sal.shape == (57, 74, 3)
    assert np.array_equal(sal[..., 0], sal[..., 1])
    assert painter.load_image(cls.read_bytes()).shape == (57, 74, 3)
    assert "edge, ridge, corner" in capsys.readouterr().err
    # the map is the engine's (to 8 bits)
    from painter.salience import measure_salience
    want = measure_salience(painter.load_image(path.read_bytes())).salience
    assert np.abs(sal[..., 0] - want).max() <= 1 / 255 + 1e-6


def _label_png(path, mask):
    Image.fromarray(mask.astype(np.uint8), mode="L").save(path)


def test_train_salience_then_use_the_model(tmp_path, photo, capsys):
    path, img = photo
    mask = np.zeros(img.shape[:2], np.uint8)
    mask[:10] = 1
    mask[20:25, 10:60] = 2
    mask[40:44, 30:34] = 3
    _label_png(tmp_path / "m.png", mask)
    model = tmp_path / "mine.npz"
    assert main(["train-salience", str(path), "--masks", str(tmp_path / "m.png"),
                 "-o", str(model), "--classes", "stripe,blob"]) == 0
    loaded = load_model(str(model))
    assert loaded.classes == ("stripe", "blob") and loaded.name == "mine"
    out = tmp_path / "map.png"
    assert main(["salience", str(path), "-o", str(out), "--model", str(model)]) == 0
    assert "stripe, blob" in capsys.readouterr().err
    paint_out = tmp_path / "p.png"
    assert main(["paint", str(path), "-o", str(paint_out), "--painter", "salience",
                 "--salience-model", str(model), "--quiet"]) == 0


def test_paint_with_generations(tmp_path, photo, capsys):
    path, _ = photo
    out = tmp_path / "p.png"
    assert main(["paint", str(path), "-o", str(out), "--painter", "salience",
                 "--generations", "2", "--population", "4", "--set", "strokes=800"]) == 0
    err = capsys.readouterr().err
    assert "generation 2: best" in err
    assert painter.load_image(out.read_bytes()).shape == (57, 74, 3)


def test_ga_state_file_resumes(tmp_path, photo, capsys):
    path, _ = photo
    common = ["paint", str(path), "--painter", "salience", "--population", "4",
              "--set", "strokes=600", "--seed", "5"]
    state = tmp_path / "ga.npz"
    assert main(common + ["-o", str(tmp_path / "a.png"), "--generations", "1",
                          "--ga-state", str(state)]) == 0
    assert state.exists()
    assert main(common + ["-o", str(tmp_path / "b.png"), "--generations", "3",
                          "--ga-state", str(state)]) == 0
    err = capsys.readouterr().err
    assert "generation 3: best" in err and err.count("generation 0:") == 1
    assert main(common + ["-o", str(tmp_path / "c.png"), "--generations", "3"]) == 0
    assert (tmp_path / "b.png").read_bytes() == (tmp_path / "c.png").read_bytes()
    state.write_bytes(b"garbage")
    assert main(common + ["-o", str(tmp_path / "d.png"), "--generations", "3",
                          "--ga-state", str(state)]) == 2
    assert "not a salience GA state" in capsys.readouterr().err


@pytest.mark.parametrize("argv, needle", [
    (["salience", "{photo}", "-o", "x.png", "--model", "unknown-model"], "unknown-model"),
    (["salience", "{photo}", "-o", "x.png", "--jnd", "0"], "jnd"),
    (["salience", "missing.png", "-o", "x.png"], "missing.png"),
    (["paint", "{photo}", "-o", "x.png", "--painter", "salience", "--generations", "0"],
     "--generations must be at least 1, got 0"),
    (["paint", "{photo}", "-o", "x.png", "--painter", "salience", "--generations", "2",
      "--population", "3"], "--population must be at least 4, got 3"),
    (["paint", "{photo}", "-o", "x.png", "--generations", "2"], "salience painter"),
    (["paint", "{photo}", "-o", "x.png", "--painter", "salience", "--ga-state", "s.npz"],
     "--ga-state needs --generations"),
    (["paint", "{photo}", "-o", "x.png", "--painter", "salience", "--salience-model",
      "nope"], "'nope'"),
    (["paint", "{photo}", "-o", "x.png", "--painter", "salience", "--ordering", "rgb-min"],
     "--ordering"),
    (["train-salience", "{photo}", "--masks", "{small_mask}", "-o", "m.npz"], "13x9"),
    (["train-salience", "{photo}", "--masks", "{photo}", "-o", "m.npz"], "single-channel"),
    (["train-salience", "{photo}", "{photo}", "--masks", "{small_mask}", "-o", "m.npz"],
     "one mask per image"),
    (["train-salience", "{photo}", "--masks", "{empty_mask}", "-o", "m.npz"],
     "no training example"),
])
def test_cli_errors_exit_2(tmp_path, photo, capsys, monkeypatch, argv, needle):
    monkeypatch.chdir(tmp_path)
    path, img = photo
    _label_png(tmp_path / "small.png", np.ones((9, 13)))
    _label_png(tmp_path / "empty.png", np.ones(img.shape[:2]))
    argv = [a.format(photo=path, small_mask=tmp_path / "small.png",
                     empty_mask=tmp_path / "empty.png") for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err
