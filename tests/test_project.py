"""The project file format (painter.project) and ``painterly paint --project``."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import painter
from painter.cli import main
from painter.project import (
    FORMAT,
    PROJECT_SCHEMA,
    ProjectError,
    encode_base64,
    paint_project,
    parse_project,
    project_inputs,
)
from painter.regions import RegionMap

HOPPER = Path(__file__).parent / "data" / "grace_hopper.jpg"
SHAPE = (61, 83)          # (H, W): odd and not square


@pytest.fixture(scope="module")
def photo():
    import cv2

    image = painter.load_image(HOPPER.read_bytes())
    return cv2.resize(image, (SHAPE[1], SHAPE[0]), interpolation=cv2.INTER_AREA)


def _labels():
    labels = np.zeros(SHAPE, np.int32)
    labels[:, SHAPE[1] // 2:] = 1                  # right half: region 1
    return RegionMap.from_labels(labels).to_label_png()


def _document(image, **changes):
    doc = {"format": FORMAT, "version": 1, "name": "Hopper",
           "photo": {"media_type": "image/png", "width": SHAPE[1], "height": SHAPE[0],
                     "data": encode_base64(painter.encode_png(image))},
           "painter": "layered", "preset": "impressionist", "params": {"layers": 2},
           "options": {"seed": 4, "max_size": 83, "ordering": "random", "lighting": False},
           "regions": {"labels": encode_base64(_labels()), "mode": "labels",
                       "regions": [{"id": 0, "name": "left", "color": [1, 0, 0]},
                                   {"id": 1, "name": "right", "color": [0, 0, 1]}],
                       "styles": {"1": {"preset": "pointillist", "params": {"layers": 1}}}},
           "elements": [{"kind": "regular", "x": 20, "y": 30, "rotation": 45, "radius": 15}]}
    doc.update(changes)
    return doc


def test_parse_checks_the_format(photo):
    project = parse_project(_document(photo), require_photo=True)
    assert project.photo_size == (SHAPE[1], SHAPE[0]) and project.labels
    assert "data" not in project.document["photo"]
    assert "labels" not in project.document["regions"]
    for changes, field in (({"format": "x"}, "format"), ({"version": 2}, "version"),
                           ({"version": "1"}, "version"), ({"params": {"a": None}}, "params.a"),
                           ({"options": {"seed": -1}}, "options.seed"),
                           ({"extra": 1}, "extra"), ({"elements": [3]}, "elements[0]"),
                           ({"photo": {"data": "%%"}}, "photo.data")):
        with pytest.raises(ProjectError) as info:
            parse_project(_document(photo, **changes))
        assert info.value.field == field, (changes, info.value)
    with pytest.raises(ProjectError, match="photo"):
        parse_project(_document(photo, photo=None), require_photo=True)
    assert PROJECT_SCHEMA["properties"]["version"]["maximum"] == 1


def test_inputs_check_the_painter_and_take_the_design_to_another_size(photo):
    project = parse_project(_document(photo))
    inputs = project_inputs(project, SHAPE)
    assert inputs.params.layers == 2 and inputs.region_styles[1].layers == 1
    assert inputs.region_map.shape == SHAPE and inputs.region_map.count == 2
    # A photo twice the size: labels and elements follow it.
    big = project_inputs(project, (2 * SHAPE[0], 2 * SHAPE[1]))
    assert big.region_map.shape == (2 * SHAPE[0], 2 * SHAPE[1])
    assert big.elements[0].x == pytest.approx(2 * 20 + 0.5, abs=0.01)
    with pytest.raises(ProjectError) as info:
        project_inputs(parse_project(_document(photo, params={"opacity": 7})), SHAPE)
    assert info.value.field == "params.opacity"
    with pytest.raises(ProjectError) as info:
        project_inputs(parse_project(_document(photo, painter="nope")), SHAPE)
    assert info.value.field == "painter"


def test_regions_change_the_painting(photo):
    doc = _document(photo, elements=[])
    # The right half is painted brighter; the left half keeps the picture's style.
    doc["regions"]["styles"] = {"0": {}, "1": {"params": {"shift_value": 0.4}}}
    styled = paint_project(parse_project(doc), photo).canvas
    plain = paint_project(parse_project(_document(photo, regions=None, elements=[])),
                          photo).canvas
    assert styled.shape[:2] == SHAPE
    lift = styled.astype(np.float64).mean(axis=2) - plain.astype(np.float64).mean(axis=2)
    right, left = lift[:, SHAPE[1] // 2 + 6:].mean(), lift[:, :SHAPE[1] // 2 - 6].mean()
    assert right > 0.05 and abs(left) < 0.3 * right, (left, right)


def test_cli_paints_a_project(tmp_path, photo, capsys):
    path = tmp_path / "project.json"
    path.write_text(json.dumps(_document(photo)))
    out = tmp_path / "out.png"
    assert main(["paint", "--project", str(path), "-o", str(out), "--quiet"]) == 0
    painted = painter.load_image(out.read_bytes())
    assert painted.shape[:2] == SHAPE
    decoded = painter.load_image(painter.encode_png(photo))     # the photo the file holds
    expected = paint_project(parse_project(_document(photo)), decoded).to_png()
    assert np.array_equal(painted, painter.load_image(expected))
    # Another photo, smaller, with a --set over the project's parameters and a seed.
    other = tmp_path / "other.png"
    other.write_bytes(painter.encode_png(photo[::2, ::2]))
    out2 = tmp_path / "out2.png"
    assert main(["paint", str(other), "--project", str(path), "-o", str(out2), "--quiet",
                 "--set", "opacity=0.5", "--seed", "9"]) == 0
    assert painter.load_image(out2.read_bytes()).shape[:2] == photo[::2, ::2].shape[:2]


def test_cli_refuses_bad_projects(tmp_path, photo, capsys):
    out = str(tmp_path / "out.png")
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(_document(photo, version=7)))
    assert main(["paint", "--project", str(bad), "-o", out]) == 2
    assert "version 7" in capsys.readouterr().err
    bad.write_text("{not json")
    assert main(["paint", "--project", str(bad), "-o", out]) == 2
    assert "not valid JSON" in capsys.readouterr().err
    good = tmp_path / "good.json"
    good.write_text(json.dumps(_document(photo)))
    assert main(["paint", "--project", str(good), "-o", out, "--preset", "van-gogh"]) == 2
    assert "--preset cannot be combined" in capsys.readouterr().err
    assert main(["paint", "-o", out]) == 2
    assert "photo to paint is required" in capsys.readouterr().err
