"""Video painting: clips in and out, flow, living strokes, keyframes, resume, chunks, CLI."""

import io
import json
import math
import zipfile

import cv2
import numpy as np
import pytest
from video_synth import mean_change, noisy_static_frames, pan_frames, photo, write_mp4

import painter
from painter.errors import (
    PaintingCancelled,
    UnsupportedVideoFormat,
    VideoDecodeError,
    VideoError,
    VideoTooLarge,
)
from painter.fields.design.elements import DesignElement
from painter.strokes.strokeset import StrokeSet
from painter.video import (
    Clip,
    Keyframes,
    VideoLimits,
    VideoOptions,
    compute_flow,
    load_video,
    paint_frames,
    paint_to_directory,
    paint_video,
    plan_chunks,
    probe_video,
    stroke_image,
)
from painter.video.chunks import (
    assemble_chunks,
    blend_frames,
    paint_chunked,
    scene_cuts,
)
from painter.video.flow import FlowStore
from painter.video.io import frames_zip, still_clip, write_video
from painter.video.keyframes import (
    ElementKey,
    RegionTrack,
    StyleKey,
    keyframes_from_json,
    region_ellipses,
)
from painter.video.living import StrokeState, binning_grid, cell_index, cull_strokes

STYLE = painter.get_preset("impressionist").style.replace(stroke_size=8)


@pytest.fixture(scope="module")
def pan_clip():
    """64 x 48, 8 frames, the content moving by (-2, -1) px per frame."""
    return Clip(pan_frames((48, 64), 8, dx=2, dy=1), fps=10)


@pytest.fixture(scope="module")
def pan_flow(pan_clip):
    return compute_flow(pan_clip)


@pytest.fixture(scope="module")
def pan_painted(pan_clip, pan_flow):
    return list(paint_frames(pan_clip, STYLE, seed=3, flow=pan_flow))


@pytest.fixture()
def mp4(tmp_path):
    return write_mp4(tmp_path / "pan.mp4", pan_frames((48, 64), 8))


# ------------------------------------------------------------------ input
def test_load_mp4_reads_every_frame(mp4):
    clip = load_video(mp4)
    assert len(clip) == 8 and clip.shape == (48, 64) and clip.fps == pytest.approx(10)
    assert clip.info.kind == "video" and clip.info.codec
    # lossy, but the same picture
    assert np.abs(clip.frames.astype(int) - pan_frames((48, 64), 8)).mean() < 12
    assert load_video(mp4.read_bytes()).frames.shape == clip.frames.shape
    info = probe_video(mp4)
    assert (info.width, info.height, info.frames) == (64, 48, 8)


def test_folder_zip_gif_and_still(tmp_path):
    frames = pan_frames((30, 41), 5)
    folder = tmp_path / "frames"
    folder.mkdir()
    for k, f in enumerate(frames):
        (folder / f"f{k:03d}.png").write_bytes(painter.encode_png(f / np.float32(255)))
    (folder / "notes.txt").write_text("ignored")
    clip = load_video(folder, fps=12)
    assert np.array_equal(clip.frames, frames) and clip.fps == 12
    z = frames_zip(f / np.float32(255) for f in frames)
    assert np.array_equal(load_video(z).frames, frames)
    from PIL import Image
    buf = io.BytesIO()
    ims = [Image.fromarray(f) for f in frames]
    ims[0].save(buf, format="GIF", save_all=True, append_images=ims[1:], duration=50)
    gif = load_video(buf.getvalue())
    assert len(gif) == 5 and gif.fps == pytest.approx(20) and gif.info.kind == "gif"
    still = load_video(painter.encode_png(frames[0] / np.float32(255)), still_frames=6)
    assert len(still) == 6 and np.array_equal(still.frames[5], frames[0])
    assert load_video(folder, max_size=20).shape == (15, 20)


def test_bad_clips_get_clear_errors(tmp_path, mp4):
    data = mp4.read_bytes()
    with pytest.raises(UnsupportedVideoFormat, match="not a video"):
        load_video(b"\x00garbage bytes, no container" * 10)
    with pytest.raises(UnsupportedVideoFormat):
        load_video(b"")
    with pytest.raises(VideoDecodeError):
        load_video(data[: len(data) // 3])                    # truncated
    zero = tmp_path / "zero.mp4"
    writer = cv2.VideoWriter(str(zero), cv2.VideoWriter_fourcc(*"mp4v"), 10, (64, 48))
    writer.release()                                          # a container, no frame
    with pytest.raises(VideoDecodeError):
        load_video(zero)
    with pytest.raises(VideoDecodeError, match="no such file"):
        load_video(tmp_path / "missing.mp4")
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(VideoDecodeError, match="no frame"):
        load_video(empty)                                      # zero frames
    with pytest.raises(VideoTooLarge, match="more than the 4 allowed"):
        load_video(mp4, limits=VideoLimits(max_frames=4))      # too many (declared)
    with pytest.raises(VideoTooLarge, match="longer than"):
        load_video(mp4, limits=VideoLimits(max_seconds=0.5))
    with pytest.raises(VideoTooLarge, match="pixels"):
        load_video(mp4, limits=VideoLimits(max_pixels=1000))
    with pytest.raises(VideoTooLarge, match="per second"):
        load_video(mp4, limits=VideoLimits(max_pixels_per_second=64 * 48 * 5))
    for err in (UnsupportedVideoFormat, VideoDecodeError, VideoTooLarge):
        assert issubclass(err, VideoError) and issubclass(err, ValueError)


def test_frame_cap_holds_when_the_header_lies(tmp_path, monkeypatch):
    """A container declaring fewer frames than it holds is stopped at cap + 1."""
    path = write_mp4(tmp_path / "long.mp4", pan_frames((48, 64), 8))
    import painter.video.io as vio
    real = vio._capture_info

    def lying(cap):
        info = real(cap)
        return vio.VideoInfo(info.width, info.height, 2, info.fps, "video", info.codec)

    monkeypatch.setattr(vio, "_capture_info", lying)
    with pytest.raises(VideoTooLarge, match="more than 5 frames"):
        load_video(path, limits=VideoLimits(max_frames=5))


def test_write_video_says_its_codec(tmp_path):
    frames = pan_frames((48, 64), 4)
    codec = write_video(frames, tmp_path / "o.mp4", fps=8)
    assert codec in ("avc1", "mp4v")
    back = load_video(tmp_path / "o.mp4")
    assert len(back) == 4 and back.shape == (48, 64)


def test_a_webm_name_gives_a_vp8_webm_that_reads_back(tmp_path):
    """A .webm path gets a WebM (what browsers play): EBML magic, VP8 or VP9, and
    the frames come back in order, close to what was written (lossy)."""
    frames = pan_frames((48, 64), 5)
    codec = write_video(frames, tmp_path / "o.webm", fps=8)
    assert codec in ("VP80", "VP90")
    assert (tmp_path / "o.webm").read_bytes()[:4] == b"\x1a\x45\xdf\xa3"
    back = load_video(tmp_path / "o.webm")
    assert len(back) == 5 and back.shape == (48, 64)
    err = np.abs(back.frames.astype(np.float32) - np.asarray(frames, np.float32)).mean()
    assert err < 12, err            # a lossy codec, but the same pictures


# ------------------------------------------------------------------- flow
def test_flow_of_a_pan_and_its_store(tmp_path, pan_clip, pan_flow):
    inner = pan_flow.forward[:, 8:-8, 8:-8].astype(np.float32)
    assert np.abs(inner - (-2, -1)).mean() < 0.2
    store = FlowStore(tmp_path)
    first = store.get(pan_clip)
    again = store.get(pan_clip, progress=lambda *a: pytest.fail("recomputed"))
    assert np.array_equal(first.forward, again.forward)


# ---------------------------------------------------------- living strokes
def test_first_frame_is_the_image_painting(pan_clip, pan_flow):
    frame = next(paint_frames(pan_clip, STYLE, seed=5, flow=pan_flow,
                              options=VideoOptions(field_window=1)))
    image = painter.paint(pan_clip.frame(0), STYLE, seed=5)
    assert frame.strokes == image.strokes
    assert np.array_equal(painter.to_uint8(frame.canvas), painter.to_uint8(image.canvas))


def _by_texture(state):
    return {int(t): i for i, t in enumerate(state.texture)}


def test_strokes_follow_the_flow(pan_painted):
    for a, b in zip(pan_painted[:-1], pan_painted[1:]):
        ia, ib = _by_texture(a.state), _by_texture(b.state)
        common = [t for t in ia if t in ib]
        assert len(common) > 0.5 * len(ia)
        before = a.state.seed[[ia[t] for t in common]]
        moved = b.state.seed[[ib[t] for t in common]] - before
        # the content moves by (-2, -1): every surviving seed moves with it, within a
        # pixel (away from the border, where the pan's mirrored padding does not move so)
        inner = ((before >= 6) & (before <= (64 - 7, 48 - 7))).all(axis=1)
        assert inner.sum() > 0.5 * len(common)
        assert np.abs(moved[inner] - (-2, -1)).max() < 1.0
        assert np.abs(moved[inner] - (-2, -1)).mean() < 0.1


def test_strokes_that_leave_the_canvas_are_removed(pan_painted):
    for a, b in zip(pan_painted[:-1], pan_painted[1:]):
        seeds = b.state.seed
        assert (seeds[:, 0] >= 0).all() and (seeds[:, 1] >= 0).all()
        assert (seeds[:, 0] <= 63).all() and (seeds[:, 1] <= 47).all()
        near_edge = a.state.texture[a.state.seed[:, 0] < 1.5]
        assert len(near_edge)
        assert not set(near_edge.tolist()) & set(b.state.texture.tolist())
        assert b.stats["removed"]["outside"] >= len(near_edge)


def test_no_cell_exceeds_its_capacity(pan_clip, pan_flow):
    opts = VideoOptions(capacity=1)
    frames = list(paint_frames(pan_clip, STYLE, seed=1, flow=pan_flow, options=opts))
    assert sum(f.stats["removed"]["capacity"] for f in frames) > 0
    grids = [binning_grid(i, grid_factor=STYLE.grid_factor,
                          min_stroke_size=STYLE.stroke_size) for i in range(STYLE.layers)]
    for f in frames[1:]:
        s = f.state
        survivors = s.born < f.index             # what the removal phase kept
        for layer, grid in enumerate(grids):
            sel = survivors & (s.layer == layer)
            cells = cell_index(s.seed[sel], grid, (48, 64))
            assert np.bincount(cells).max() <= 1 if len(cells) else True


def test_cull_keeps_the_strokes_drawn_last():
    seed = np.array([[1, 1], [2, 2], [3, 1], [20, 20], [-1, 5], [5, 5]], np.float32)
    strokes = StrokeSet(seed, np.arange(7), np.full(6, 2.0), np.ones((6, 4)), np.zeros(6),
                        np.arange(6), width=30, height=30)
    state = StrokeState(strokes, frame=0, direction=np.zeros((6, 2)), noise=np.zeros((6, 6)),
                        life=[5, 5, 5, 5, 5, 0], born=np.zeros(6))
    kept, removed = cull_strokes(state, shape=(30, 30), grids=[8], capacity=2)
    assert kept.texture.tolist() == [1, 2, 3]
    assert removed == {"outside": 1, "lifetime": 1, "capacity": 1}


def test_moved_strokes_keep_their_shape_until_the_field_turns(pan_painted):
    a, b = pan_painted[3], pan_painted[4]
    ia, ib = _by_texture(a.state), _by_texture(b.state)
    same = 0
    for t in [t for t in ia if t in ib]:
        pa = a.state.strokes[ia[t]].points
        pb = b.state.strokes[ib[t]].points
        if len(pa) == len(pb) and np.allclose(np.subtract(pb, pa), (-2, -1), atol=1.0):
            same += 1
    assert same > 0.8 * len(ia)
    assert 0 <= b.stats["retraced"] < 0.2 * len(ia)


def test_newly_uncovered_areas_get_strokes(pan_painted):
    last = pan_painted[-1]
    # the right and bottom strips show content that frame 0 did not have
    newcomers = last.state.seed[last.state.born > 0]
    assert ((newcomers[:, 0] > 63 - 2 * 7) | (newcomers[:, 1] > 47 - 7)).any()
    cover = stroke_image(last.strokes, (48, 64))
    assert (cover > 0.5).mean() > 0.99
    assert (cover[:, 64 - 2 * 7:] > 0.5).mean() > 0.99 and (cover[47 - 7:] > 0.5).mean() > 0.99


def test_stroke_image_darkness():
    pts = np.array([[10, 10], [30, 10], [50, 40]], np.float32)
    s = StrokeSet(pts, [0, 2, 3], [3.0, 2.0], [[0, 0, 0, 1], [0, 0, 0, 0.5]], [0, 0], [1, 2],
                  width=64, height=48)
    im = stroke_image(s, (48, 64))
    assert im[10, 20] == pytest.approx(1.0) and im[40, 50] == pytest.approx(0.5)
    assert im[20, 20] == 0 and im[0, 0] == 0
    assert stroke_image(StrokeSet.empty(width=64, height=48), (48, 64)).max() == 0


def test_orderings_are_applied_to_new_strokes_only(pan_clip, pan_flow):
    frames = list(paint_frames(pan_clip, STYLE, seed=2, flow=pan_flow, ordering="rgb-max",
                               stop=3))
    a, b = frames[1].state, frames[2].state
    for layer in range(STYLE.layers):
        old_a = a.texture[(a.layer == layer)]
        old_b = b.texture[(b.layer == layer) & (b.born < 2)]
        kept = [t for t in old_a if t in set(old_b.tolist())]
        assert kept == old_b.tolist()          # survivors keep their relative order


def test_static_camera_is_temporally_coherent():
    clip = Clip(noisy_static_frames((48, 64), 8, sigma=4), fps=10)
    video = paint_video(clip, STYLE, seed=0)
    repaint = np.stack([painter.to_uint8(painter.paint(clip.frame(k), STYLE, seed=k).canvas)
                        for k in range(len(clip))])
    source = mean_change(clip.frames)
    assert mean_change(video.frames) <= 1.5 * source
    assert mean_change(repaint) > 3 * mean_change(video.frames)


def test_still_image_clip_hardly_changes():
    clip = still_clip(photo((40, 50)) / np.float32(255), 5)
    video = paint_video(clip, STYLE, seed=0)
    assert mean_change(video.frames) < 0.01


# -------------------------------------------------------------- keyframes
def test_style_keyframed_from_a_to_b_is_halfway_at_frame_5():
    a = STYLE.replace(stroke_size=16, opacity=1.0, threshold=100, layers=2)
    b = STYLE.replace(stroke_size=8, opacity=0.5, threshold=50, layers=2)
    keys = Keyframes(base=a, styles=(StyleKey(0, 0, a), StyleKey(10, 0, b)))
    mid = keys.region_style(0, 5)
    assert mid.stroke_size == 12 and mid.opacity == 0.75 and mid.threshold == 75
    assert keys.region_style(0, 2).stroke_size == pytest.approx(16 * 0.8 + 8 * 0.2)
    assert keys.region_style(0, 12) == b
    clip = still_clip(photo((48, 64)) / np.float32(255), 11)
    frames = list(paint_frames(clip, keyframes=keys, seed=0, stop=6))
    f5 = frames[5]
    bottom = f5.strokes.layer == 0
    assert np.allclose(f5.strokes.radius[bottom], 12 * 0.5)
    assert np.allclose(f5.strokes.color[:, 3], 0.75)


def test_unkeyed_regions_are_diffused():
    labels = np.zeros((48, 64), np.int32)
    labels[:, 22:42] = 1
    labels[:, 42:] = 2
    a, b = STYLE.replace(opacity=1.0), STYLE.replace(opacity=0.5)
    keys = Keyframes(base=a, styles=(StyleKey(0, 0, a), StyleKey(0, 2, b)))
    sm = keys.style_map(0, labels)
    op = sm.field("opacity")
    assert op[:, :22].min() == 1.0 and op[:, 42:].max() == 0.5
    assert 0.5 < op[24, 32] < 1.0


def _ellipse_labels(k, shape=(60, 80)):
    labels = np.zeros(shape, np.uint8)
    cv2.ellipse(labels, ((30 + 2 * k, 28 + k), (36, 16), 10 + 6 * k), 1, -1)
    return labels.astype(np.int32)


def test_region_ellipse_and_regular_element_follow_the_region():
    track = RegionTrack(6, (60, 80), maps={k: _ellipse_labels(k) for k in range(6)})
    e0 = region_ellipses(track.labels(0))[1]
    assert e0[0] == pytest.approx(30, abs=0.3) and e0[1] == pytest.approx(28, abs=0.3)
    assert e0[2] == pytest.approx(10, abs=2)
    element = DesignElement("regular", 40.0, 30.0, rotation=0.0, region=1)
    keys = Keyframes(base=STYLE, elements=(ElementKey(0, element),))
    lists = keys.element_lists(track)
    moved = lists[4][0]
    # the rigid motion of the ellipse over four frames: +24 degrees, centre (+8, +4)
    t = math.radians(24)
    px, py = 40 - 30, 30 - 28
    want = (math.cos(t) * px - math.sin(t) * py + 38, math.sin(t) * px + math.cos(t) * py + 32)
    assert moved.x == pytest.approx(want[0], abs=0.8) and moved.y == pytest.approx(want[1],
                                                                                  abs=0.8)
    assert moved.rotation == pytest.approx(24, abs=3)
    assert moved.strength == element.strength       # forward copies only: full weight


def test_elements_between_keyframes_are_weighted():
    track = RegionTrack(5, (60, 80))
    a = DesignElement("regular", 20.0, 20.0, rotation=0.0, region=0)
    b = DesignElement("regular", 20.0, 20.0, rotation=90.0, region=0)
    keys = Keyframes(base=STYLE, elements=(ElementKey(0, a), ElementKey(4, b)))
    lists = keys.element_lists(track)
    assert lists[0] == [a] and lists[4] == [b]
    fwd, bwd = lists[1]
    assert fwd.rotation == 0 and fwd.strength == pytest.approx(0.75)
    assert bwd.rotation == 90 and bwd.strength == pytest.approx(0.25)


def test_regions_are_carried_by_the_flow(pan_clip, pan_flow):
    labels = np.zeros((48, 64), np.int32)
    labels[10:30, 20:40] = 1
    track = RegionTrack(8, (48, 64), maps={0: labels}, flow=pan_flow)
    moved = region_ellipses(track.labels(4))[1]
    assert moved[0] == pytest.approx(29.5 - 8, abs=1) and moved[1] == pytest.approx(19.5 - 4,
                                                                                    abs=1)


def test_keyframes_json(tmp_path):
    labels = np.zeros((48, 64), np.int32)
    labels[:, 32:] = 1
    png = painter.regions.maps.RegionMap.from_labels(labels).to_label_png()
    (tmp_path / "r0.png").write_bytes(png)
    doc = {"format": "painterly.keyframes", "version": 1, "preset": "impressionist",
           "regions": {"0": "r0.png"},
           "styles": [{"frame": 0, "region": 1, "params": {"opacity": 0.5}},
                      {"frame": 6, "region": 1, "preset": "pointillist"}],
           "elements": [{"frame": 0, "kind": "center", "x": 40, "y": 20, "radius": 10}]}
    keys = keyframes_from_json(json.dumps(doc), shape=(48, 64), base_dir=str(tmp_path))
    assert keys.styles[0].style.opacity == 0.5 and len(keys.elements) == 1
    assert np.array_equal(keys.region_maps[0], labels)
    clip = Clip(pan_frames((48, 64), 4), fps=10)
    frames = list(paint_frames(clip, keyframes=keys, seed=0))
    assert len(frames) == 4
    for bad, msg in (({"styles": [{"frame": -1}]}, "frame"),
                     ({"styles": [{"frame": 0, "params": {"opacity": 9}}]}, "opacity"),
                     ({"whatever": 1}, "unknown"),
                     ({"elements": [{"frame": 0, "kind": "nope", "x": 1, "y": 1}]}, "kind"),
                     ({"regions": {"0": "missing.png"}}, "cannot read")):
        with pytest.raises(ValueError, match=msg):
            keyframes_from_json(bad, shape=(48, 64), base_dir=str(tmp_path))


# ----------------------------------------------------------------- resume
def test_resume_after_interruption_equals_an_uninterrupted_run(tmp_path, pan_clip, pan_flow):
    whole = tmp_path / "whole"
    paint_to_directory(pan_clip, str(whole), STYLE, seed=4, flow=pan_flow, strokes=True)

    calls = []

    def killer(fraction, stage):
        calls.append(stage)
        if len(calls) > 4:
            raise RuntimeError("worker killed")

    part = tmp_path / "part"
    with pytest.raises(PaintingCancelled):
        paint_to_directory(pan_clip, str(part), STYLE, seed=4, flow=pan_flow, strokes=True,
                           progress=killer)
    done = sorted(p.name for p in (part / "frames").iterdir())
    assert 0 < len(done) < 8
    result = paint_to_directory(pan_clip, str(part), STYLE, seed=4, flow=pan_flow,
                                strokes=True)
    assert result.resumed_from == len(done) and result.painted == 8 - len(done)
    for sub in ("frames", "strokes"):
        for p in sorted((whole / sub).iterdir()):
            assert (part / sub / p.name).read_bytes() == p.read_bytes(), p.name
    assert [p.name for p in (part / "state").iterdir()] == ["state_000007.npz"]
    again = paint_to_directory(pan_clip, str(part), STYLE, seed=4, flow=pan_flow)
    assert again.painted == 0
    with pytest.raises(VideoError, match="other settings"):
        paint_to_directory(pan_clip, str(part), STYLE, seed=5, flow=pan_flow)


def test_state_round_trips(pan_painted):
    s = pan_painted[2].state
    assert StrokeState.from_bytes(s.to_bytes()) == s
    with pytest.raises(VideoError):
        StrokeState.from_bytes(b"nope")


# ----------------------------------------------------------------- chunks
def test_plan_chunks():
    chunks = plan_chunks(100, chunk_frames=30, overlap=4, cuts=[50])
    assert chunks[0].start == 0 and chunks[-1].stop == 100
    own = [range(c.start + c.blend, c.stop) for c in chunks]
    assert sorted(k for r in own for k in r) == list(range(100))
    at_cut = [c for c in chunks if c.start + c.blend == 50][0]
    assert at_cut.blend == 0 and at_cut.start == 50
    assert all(c.blend == 4 for c in chunks if c.start not in (0, 50))
    snapped = plan_chunks(100, chunk_frames=50, overlap=2, keyframes=[47])
    assert snapped[1].start + snapped[1].blend == 47


def test_blend_and_assemble():
    a = np.zeros((3, 2, 2, 3), np.uint8)
    b = np.full((3, 2, 2, 3), 200, np.uint8)
    mid = blend_frames(a, b)
    assert mid[:, 0, 0, 0].tolist() == [50, 100, 150]
    chunks = plan_chunks(8, chunk_frames=4, overlap=2)
    out = assemble_chunks(chunks, [np.full((c.stop - c.start, 2, 2, 3), i * 90, np.uint8)
                                   for i, c in enumerate(chunks)])
    assert len(out) == 8


def test_scene_cuts_and_chunked_painting(pan_clip):
    frames = np.concatenate([pan_clip.frames[:4], 255 - pan_clip.frames[4:]])
    clip = Clip(frames, fps=10)
    assert scene_cuts(clip) == [4]
    video, chunks = paint_chunked(clip, STYLE, chunk_frames=3, overlap=1, seed=0)
    assert len(video) == 8 and any(c.start == 4 and c.blend == 0 for c in chunks)
    alone = paint_video(clip, STYLE, seed=0, start=4, stop=8, cuts=[4]).frames
    after = [c for c in chunks if c.start > 4][0]
    assert after.blend == 1
    assert np.array_equal(video[4:after.start], alone[:after.start - 4])


def test_bad_arguments(pan_clip, pan_flow):
    with pytest.raises(VideoError):
        list(paint_frames(pan_clip, STYLE, flow=pan_flow, start=5, stop=3))
    with pytest.raises(VideoError):
        list(paint_frames(pan_clip, STYLE, flow=pan_flow, start=3, state=StrokeState.empty()))
    with pytest.raises(painter.PainterError):
        list(paint_frames(pan_clip, "impressionist", flow=pan_flow))
    with pytest.raises(painter.StyleError):
        VideoOptions(field_window=4)


# -------------------------------------------------------------------- CLI
def test_cli_paint_video(tmp_path, mp4, capsys):
    from painter.cli import main

    out = tmp_path / "out.mp4"
    code = main(["paint-video", str(mp4), "-o", str(out), "--frames-dir", str(tmp_path / "f"),
                 "--zip", str(tmp_path / "f.zip"), "--strokes-dir", str(tmp_path / "s"),
                 "--seed", "2", "--set", "stroke_size=8", "--work-dir", str(tmp_path / "w")])
    assert code == 0
    err = capsys.readouterr().err
    assert "codec" in err and ("avc1" in err or "mp4v" in err)
    assert len(load_video(out)) == 8
    webm = tmp_path / "out.webm"
    assert main(["paint-video", str(tmp_path / "f"), "-o", str(webm), "--fps", "8",
                 "--seed", "2", "--set", "stroke_size=8"]) == 0
    assert "VP8" in capsys.readouterr().err and len(load_video(webm)) == 8
    assert len(list((tmp_path / "f").iterdir())) == 8
    assert len(zipfile.ZipFile(tmp_path / "f.zip").namelist()) == 8
    doc = json.loads((tmp_path / "s" / "frame_000007.json").read_text())
    assert doc["format"] == "painterly.strokes" and doc["strokes"]


@pytest.mark.parametrize("argv_tail, message", [
    ([], "not a video"),
    (["--max-frames", "3"], None),
    (["--keyframes", "missing.json"], "cannot read"),
    (["--video-set", "capacity=0"], "capacity"),
])
def test_cli_paint_video_errors_exit_2(tmp_path, mp4, capsys, argv_tail, message):
    from painter.cli import main

    src = tmp_path / "garbage.mp4"
    src.write_bytes(b"\x01\x02 not a video" * 50)
    source = src if message == "not a video" else mp4
    code = main(["paint-video", str(source), "-o", str(tmp_path / "o.mp4"), "--quiet",
                 *argv_tail])
    assert code == 2
    err = capsys.readouterr().err
    assert err.startswith("painterly: error:") and (message is None or message in err)


@pytest.mark.parametrize("shape", [(37, 53), (61, 29)], ids=lambda s: f"{s[1]}x{s[0]}")
def test_odd_sizes_and_a_real_photo(shape):
    """Odd, non-square canvases: the first frame is the image painting, a pan keeps its
    strokes on the canvas and covers it."""
    from skimage import data

    h, w = shape
    src = cv2.resize(data.chelsea(), (w + 30, h + 30), interpolation=cv2.INTER_AREA)
    clip = Clip(pan_frames(shape, 5, dx=1.5, dy=0.5, source=src), fps=12)
    frames = list(paint_frames(clip, STYLE, seed=7, options=VideoOptions(field_window=1)))
    image = painter.paint(clip.frame(0), STYLE, seed=7)
    assert frames[0].strokes == image.strokes
    for f in frames:
        assert f.canvas.shape == (h, w, 3)
        seeds = f.state.seed
        assert (seeds >= 0).all() and (seeds[:, 0] <= w - 1).all() and (seeds[:, 1] <= h - 1).all()
        assert (stroke_image(f.strokes, shape) > 0.5).mean() > 0.98


def test_direction_field_is_averaged_over_five_frames():
    """With no motion, the smoothed gradient tensor of frame k is the mean of the raw
    tensors of frames k-2..k+2 (clipped at the ends of the clip)."""
    from painter.video.flow import Flow
    from painter.video.painter import _Fields

    rng = np.random.default_rng(0)
    frames = np.stack([np.clip(photo((40, 56)).astype(np.float32)
                               + rng.normal(0, 20, (40, 56, 3)), 0, 255).astype(np.uint8)
                       for _ in range(7)])
    clip = Clip(frames, fps=10)
    flow = Flow(np.zeros((6, 40, 56, 2), np.float16))
    keys = Keyframes(base=STYLE)
    track = RegionTrack(7, (40, 56))
    fields = _Fields(clip, flow, styles=lambda k: keys.style_map(k, track.labels(k)),
                     regions=track, designs=lambda k: None, n_layers=STYLE.layers, window=5,
                     needs_gradient=True, needs_field=False)
    for k, window in ((3, range(1, 6)), (0, range(0, 3)), (6, range(4, 7))):
        _, _, smoothed = fields.get(k, 1)
        mean = np.mean([fields.raw(j, 1)[2] for j in window], axis=0)
        assert np.allclose(smoothed, mean, atol=1e-5)
        assert not np.allclose(smoothed, fields.raw(k, 1)[2], atol=1e-3)


def test_the_frames_zip_has_the_same_bytes_whenever_it_is_made(monkeypatch):
    """No wall-clock time in the zip: a resumed job's zip equals an uninterrupted one's."""
    import time as _time

    frames = [np.full((6, 8, 3), v, np.float32) for v in (0.2, 0.7)]
    first = frames_zip(frames)
    monkeypatch.setattr(_time, "localtime", lambda *a: _time.struct_time(
        (2031, 5, 6, 7, 8, 10, 0, 126, 0)))
    assert frames_zip(frames) == first
    names = zipfile.ZipFile(io.BytesIO(first)).namelist()
    assert names == ["frame_000000.png", "frame_000001.png"]
