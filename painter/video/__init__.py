"""Video painting with space-time styles (Kagaya, seed 002: §5.2.2, ch. 4).

=============================  ==============================================
``painter.video.io``           clips in (:func:`load_video`, guarded), MP4 and
                               PNG frames out
``painter.video.flow``         dense optical flow, computed once per clip
``painter.video.living``       the stroke list over time: move, removal,
                               update, addition; the stroke image
``painter.video.keyframes``    styles and design elements at keyframes, regions
                               over time, the keyframes JSON
``painter.video.painter``      :func:`paint_frames` / :func:`paint_video`
``painter.video.job``          painting into a folder that resumes
``painter.video.chunks``       chunks for parallel workers, blended overlaps
=============================  ==============================================
"""

from .chunks import Chunk, blend_frames, paint_chunked, plan_chunks, scene_cuts
from .flow import Flow, FlowStore, compute_flow
from .io import Clip, VideoLimits, load_video, probe_video, still_clip, write_video
from .job import assemble_video, paint_to_directory
from .keyframes import Keyframes, RegionTrack, keyframes_from_json
from .living import StrokeState, stroke_image
from .painter import (
           PaintedFrame,
           VideoOptions,
           VideoPainting,
           paint_frames,
           paint_video,
)

__all__ = ["Clip", "VideoLimits", "load_video", "probe_video", "still_clip", "write_video",
           "Flow", "FlowStore", "compute_flow", "StrokeState", "stroke_image",
           "Keyframes", "RegionTrack", "keyframes_from_json", "VideoOptions",
           "PaintedFrame", "VideoPainting", "paint_frames", "paint_video",
           "paint_to_directory", "assemble_video", "Chunk", "plan_chunks", "scene_cuts",
           "blend_frames", "paint_chunked"]
