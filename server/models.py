"""Database tables of the web studio (SQLAlchemy 2 declarative models).

Everything the web servers and the workers share lives here, so that they need
nothing but a database URL and a broker URL in common:

``owners``
    An anonymous browser session or a program; the unit of access control.
``tokens``
    API tokens (only their SHA-256 is stored), each belonging to one owner.
``blobs``
    Bytes: uploaded images re-encoded as PNG, painting results, cached preset
    thumbnails (``cache_key``).  ``data`` is deferred so listing rows never
    loads the bytes.
``images``
    An uploaded photo: its owner, size and the blob holding the PNG.
``jobs``
    A painting job and the source of truth about it: status, progress, stage,
    error, timestamps, the painter and its full parameters, the seed, the
    attempt counter and the current attempt's ``claim``.
``results``
    The blobs a finished job produced, one per ``(job_id, kind)``; the
    primary key makes writing a result idempotent.
``projects``
    A saved studio project of one photo (:mod:`server.projects`): its name and
    the studio's document (painter, style, regions, elements, options, the
    paintings made), autosaved as the user edits.
``salience_models``, ``salience_jobs``, ``salience_evals``
    Trained salience classifiers, the salience part of a ``salience``
    painting (model, GA settings, stored generation) and a generation's
    evaluations in flight (:mod:`server.salience`).
"""

from __future__ import annotations

import datetime as dt

from sqlalchemy import (
    JSON,
    BigInteger,
    Boolean,
    CheckConstraint,
    DateTime,
    Float,
    ForeignKey,
    Index,
    Integer,
    LargeBinary,
    String,
    Text,
)
from sqlalchemy.orm import DeclarativeBase, Mapped, deferred, mapped_column
from sqlalchemy.types import TypeDecorator

__all__ = ["Base", "Owner", "Token", "Blob", "Image", "Job", "Result", "Segmentation",
           "Evolution", "EvolutionCandidate", "Video", "VideoPainting", "VideoChunk",
           "VideoFrame", "Project", "SalienceModelRow", "SalienceJob", "SalienceEval",
           "JOB_STATUSES", "ACTIVE_STATUSES", "FINAL_STATUSES", "CANDIDATE_STATUSES", "utcnow"]

JOB_STATUSES = ("queued", "running", "done", "failed", "cancelled")
ACTIVE_STATUSES = ("queued", "running")
FINAL_STATUSES = ("done", "failed", "cancelled")
CANDIDATE_STATUSES = ("queued", "running", "done", "failed")
ID_LENGTH = 32


def utcnow():
    """The current time as an aware UTC datetime."""
    return dt.datetime.now(dt.timezone.utc)


class UTCDateTime(TypeDecorator):
    """Timestamps stored as naive UTC and returned as aware UTC datetimes.

    SQLite keeps no time zone, PostgreSQL's ``timestamp`` neither; storing
    UTC everywhere makes both behave the same.
    """

    impl = DateTime
    cache_ok = True

    def process_bind_param(self, value, dialect):
        if value is None:
            return None
        if value.tzinfo is None:
            raise ValueError(f"naive datetime {value!r}: use aware UTC datetimes")
        return value.astimezone(dt.timezone.utc).replace(tzinfo=None)

    def process_result_value(self, value, dialect):
        if value is None:
            return None
        return value.replace(tzinfo=dt.timezone.utc)


class Base(DeclarativeBase):
    pass


def _id_column(**kwargs):
    return mapped_column(String(ID_LENGTH), primary_key=True, **kwargs)


def _owner_fk():
    return mapped_column(String(ID_LENGTH), ForeignKey("owners.id", ondelete="CASCADE"),
                         nullable=False)


class Owner(Base):
    __tablename__ = "owners"

    id: Mapped[str] = _id_column()
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)


class Token(Base):
    __tablename__ = "tokens"

    id: Mapped[str] = _id_column()
    owner_id: Mapped[str] = _owner_fk()
    token_hash: Mapped[str] = mapped_column(String(64), unique=True, nullable=False)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)


class Blob(Base):
    __tablename__ = "blobs"

    id: Mapped[str] = _id_column()
    kind: Mapped[str] = mapped_column(String(32), nullable=False)
    media_type: Mapped[str] = mapped_column(String(64), nullable=False)
    size: Mapped[int] = mapped_column(BigInteger, nullable=False)
    sha256: Mapped[str] = mapped_column(String(64), nullable=False)
    cache_key: Mapped[str | None] = mapped_column(String(200), unique=True)
    data: Mapped[bytes] = deferred(mapped_column(LargeBinary, nullable=False))
    # A large blob's bytes live in a file of the blob folder (server.db.store_blob_file),
    # named by this path relative to it; ``data`` is then empty.
    path: Mapped[str | None] = mapped_column(String(200))
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)


class Image(Base):
    __tablename__ = "images"
    __table_args__ = (Index("ix_images_owner", "owner_id", "created_at"),)

    id: Mapped[str] = _id_column()
    owner_id: Mapped[str] = _owner_fk()
    blob_id: Mapped[str] = mapped_column(String(ID_LENGTH), ForeignKey("blobs.id"),
                                         nullable=False)
    width: Mapped[int] = mapped_column(Integer, nullable=False)
    height: Mapped[int] = mapped_column(Integer, nullable=False)
    # The small JPEG made when the upload was checked (None for images stored
    # before thumbnails existed: made on their first request).
    thumbnail_blob_id: Mapped[str | None] = mapped_column(String(ID_LENGTH),
                                                          ForeignKey("blobs.id"))
    # A PNG the browser can show, for the few originals it cannot (TIFF, a PNG
    # or WebP whose EXIF rotates it); made on first request.  None otherwise.
    display_blob_id: Mapped[str | None] = mapped_column(String(ID_LENGTH),
                                                        ForeignKey("blobs.id"))
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)


class Job(Base):
    __tablename__ = "jobs"
    __table_args__ = (
        CheckConstraint("status IN ('queued', 'running', 'done', 'failed', 'cancelled')",
                        name="ck_jobs_status"),
        CheckConstraint("progress >= 0 AND progress <= 1", name="ck_jobs_progress"),
        Index("ix_jobs_owner", "owner_id", "created_at"),
        Index("ix_jobs_status", "status"),
    )

    id: Mapped[str] = _id_column()
    owner_id: Mapped[str] = _owner_fk()
    image_id: Mapped[str] = mapped_column(String(ID_LENGTH),
                                          ForeignKey("images.id", ondelete="CASCADE"),
                                          nullable=False)
    status: Mapped[str] = mapped_column(String(16), nullable=False, default="queued")
    progress: Mapped[float] = mapped_column(Float, nullable=False, default=0.0)
    stage: Mapped[str | None] = mapped_column(String(64))
    error_code: Mapped[str | None] = mapped_column(String(64))
    error_message: Mapped[str | None] = mapped_column(Text)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)
    queued_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime)
    started_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime)
    finished_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime)
    heartbeat_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime)
    attempts: Mapped[int] = mapped_column(Integer, nullable=False, default=0)
    claim: Mapped[str | None] = mapped_column(String(ID_LENGTH))
    worker: Mapped[str | None] = mapped_column(String(255))
    # The painter (painter.painters.registry) and its full parameters, not overrides;
    # see server.paintings.stored for rows from before the registry (params null).
    painter: Mapped[str] = mapped_column(String(64), nullable=False, default="layered",
                                         server_default="layered")
    params: Mapped[dict | None] = mapped_column(JSON)
    # The preset the parameters started from ('' for none), and for the layered painter
    # its full style (the same as params; {} for other painters).
    preset: Mapped[str] = mapped_column(String(64), nullable=False)
    style: Mapped[dict] = mapped_column(JSON, nullable=False)
    seed: Mapped[int] = mapped_column(BigInteger, nullable=False)
    max_size: Mapped[int] = mapped_column(Integer, nullable=False)
    ordering: Mapped[str] = mapped_column(String(100), nullable=False)
    lighting: Mapped[bool] = mapped_column(Boolean, nullable=False)
    # Region styles and field design: {"regions", "elements", "zero_field_regions"}
    # (validated, styles complete), or null for a single-style painting.
    design: Mapped[dict | None] = mapped_column(JSON)
    # Before the registry: the eight parameters of the segmentation-based painter for a
    # painting finished from an evolution, or null.  Read for old rows only; new jobs
    # say painter='segmentation' and params.
    segmentation: Mapped[dict | None] = mapped_column(JSON)
    # Filled in when the job is done.
    timings: Mapped[dict | None] = mapped_column(JSON)
    stroke_count: Mapped[int | None] = mapped_column(Integer)
    width: Mapped[int | None] = mapped_column(Integer)
    height: Mapped[int | None] = mapped_column(Integer)


class Result(Base):
    __tablename__ = "results"

    job_id: Mapped[str] = mapped_column(String(ID_LENGTH),
                                        ForeignKey("jobs.id", ondelete="CASCADE"),
                                        primary_key=True)
    kind: Mapped[str] = mapped_column(String(32), primary_key=True)
    blob_id: Mapped[str] = mapped_column(String(ID_LENGTH), ForeignKey("blobs.id"),
                                         nullable=False)


class Work(Base):
    """A request's expensive part run by a worker (:mod:`server.work`): a segmentation
    or a field preview of a large image.  ``params`` are what the request asked
    (checked), ``result`` what the endpoint answers once done (or the id it made).
    """

    __tablename__ = "work"
    __table_args__ = (Index("ix_work_status", "status", "queued_at"),)

    id: Mapped[str] = _id_column()
    owner_id: Mapped[str] = _owner_fk()
    kind: Mapped[str] = mapped_column(String(32), nullable=False)
    params: Mapped[dict] = mapped_column(JSON, nullable=False)
    status: Mapped[str] = mapped_column(String(16), nullable=False, default="queued")
    result: Mapped[dict | None] = mapped_column(JSON)
    error_code: Mapped[str | None] = mapped_column(String(64))
    error_message: Mapped[str | None] = mapped_column(Text)
    error_field: Mapped[str | None] = mapped_column(String(200))
    attempts: Mapped[int] = mapped_column(Integer, nullable=False, default=0)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)
    queued_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime, default=utcnow)
    started_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime)
    finished_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime)


class Segmentation(Base):
    """A region map of an image: the label PNG (16-bit, value = region id) in a blob
    and the regions' metadata (id, name, colour, area) as JSON."""

    __tablename__ = "segmentations"
    __table_args__ = (Index("ix_segmentations_image", "image_id", "created_at"),)

    id: Mapped[str] = _id_column()
    owner_id: Mapped[str] = _owner_fk()
    image_id: Mapped[str] = mapped_column(String(ID_LENGTH),
                                          ForeignKey("images.id", ondelete="CASCADE"),
                                          nullable=False)
    method: Mapped[str] = mapped_column(String(32), nullable=False)
    granularity: Mapped[float | None] = mapped_column(Float)
    blob_id: Mapped[str] = mapped_column(String(ID_LENGTH), ForeignKey("blobs.id"),
                                         nullable=False)
    width: Mapped[int] = mapped_column(Integer, nullable=False)
    height: Mapped[int] = mapped_column(Integer, nullable=False)
    regions: Mapped[list] = mapped_column(JSON, nullable=False)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)
    updated_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)


# ------------------------------------------------------------- evolutions
class Evolution(Base):
    """An interactive genetic search session (issue 6, :mod:`server.evolutions`).

    ``state`` is :meth:`painter.search.InteractiveGA.to_dict` (seed,
    options, every rating with the genome it rated, the current candidates'
    genomes); ``ratings`` repeats the ratings with the API's candidate ids and
    times; ``history`` holds the fitness statistics per generation; ``sets``
    is the stack of candidate set numbers, one per generation (undo pops it).
    ``revision`` grows by one at every rating and undo: those are conditional
    updates on it, so of two racing requests one wins.
    """

    __tablename__ = "evolutions"
    __table_args__ = (Index("ix_evolutions_owner", "owner_id", "created_at"),)

    id: Mapped[str] = _id_column()
    owner_id: Mapped[str] = _owner_fk()
    image_id: Mapped[str] = mapped_column(String(ID_LENGTH),
                                          ForeignKey("images.id", ondelete="CASCADE"),
                                          nullable=False)
    space: Mapped[str] = mapped_column(String(64), nullable=False)
    seed: Mapped[int] = mapped_column(BigInteger, nullable=False)
    generation: Mapped[int] = mapped_column(Integer, nullable=False, default=0)
    revision: Mapped[int] = mapped_column(Integer, nullable=False, default=0)
    preview_size: Mapped[int] = mapped_column(Integer, nullable=False)
    state: Mapped[dict] = mapped_column(JSON, nullable=False)
    ratings: Mapped[list] = mapped_column(JSON, nullable=False)
    history: Mapped[list] = mapped_column(JSON, nullable=False)
    sets: Mapped[list] = mapped_column(JSON, nullable=False)
    painting_id: Mapped[str | None] = mapped_column(String(ID_LENGTH))
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)
    updated_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)


class EvolutionCandidate(Base):
    """One candidate shown to the user, and its preview rendering.

    ``set_no`` is the evolution revision that created it; the evolution's
    current candidates are the rows whose ``set_no`` is the last of its
    ``sets``.  ``engine_id`` is the candidate's id inside the GA state
    (``g<generation>c<position>``).
    """

    __tablename__ = "evolution_candidates"
    __table_args__ = (
        CheckConstraint("status IN ('queued', 'running', 'done', 'failed')",
                        name="ck_evolution_candidates_status"),
        Index("ix_evolution_candidates_set", "evolution_id", "set_no", "position"),
    )

    id: Mapped[str] = _id_column()
    evolution_id: Mapped[str] = mapped_column(String(ID_LENGTH),
                                              ForeignKey("evolutions.id", ondelete="CASCADE"),
                                              nullable=False)
    set_no: Mapped[int] = mapped_column(Integer, nullable=False)
    generation: Mapped[int] = mapped_column(Integer, nullable=False)
    position: Mapped[int] = mapped_column(Integer, nullable=False)
    engine_id: Mapped[str] = mapped_column(String(32), nullable=False)
    genome: Mapped[list] = mapped_column(JSON, nullable=False)
    fitness: Mapped[float] = mapped_column(Float, nullable=False)
    status: Mapped[str] = mapped_column(String(16), nullable=False, default="queued")
    blob_id: Mapped[str | None] = mapped_column(String(ID_LENGTH), ForeignKey("blobs.id"))
    error_message: Mapped[str | None] = mapped_column(Text)
    render_seconds: Mapped[float | None] = mapped_column(Float)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)
    # When its render was last published (the watchdog publishes it again after
    # JOB_REPUBLISH_AFTER seconds still queued); null in older rows: created_at.
    queued_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime)
    # When its render was claimed (fair scheduling: an owner's last start; a render
    # "running" longer than JOB_STALE_AFTER lost its worker and may be claimed again).
    started_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime)


class Video(Base):
    """An uploaded clip: its original bytes (``blob_id``) and what it holds."""

    __tablename__ = "videos"

    id: Mapped[str] = _id_column()
    owner_id: Mapped[str] = _owner_fk()
    blob_id: Mapped[str] = mapped_column(String(ID_LENGTH), ForeignKey("blobs.id"),
                                         nullable=False)
    media_type: Mapped[str] = mapped_column(String(64), nullable=False)
    width: Mapped[int] = mapped_column(Integer, nullable=False)
    height: Mapped[int] = mapped_column(Integer, nullable=False)
    frames: Mapped[int] = mapped_column(Integer, nullable=False)
    fps: Mapped[float] = mapped_column(Float, nullable=False)
    cuts: Mapped[list | None] = mapped_column(JSON)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)


class VideoPainting(Base):
    """A video painting job (``server.videos``), its progress and its results.

    The clip is painted in one or more chunks (``video_chunks``), each a task
    of its own; ``frames_done`` counts the painted frame rows of all chunks
    (of ``frames_planned``, overlaps included) and ``chunks_done`` the finished
    chunks.  ``mp4_blob_id`` / ``webm_blob_id`` / ``zip_blob_id`` are set once it
    is done (``webm_blob_id`` stays empty for paintings finished before WebMs
    were written).
    """

    __tablename__ = "video_paintings"

    id: Mapped[str] = _id_column()
    owner_id: Mapped[str] = _owner_fk()
    video_id: Mapped[str] = mapped_column(String(ID_LENGTH),
                                          ForeignKey("videos.id", ondelete="CASCADE"),
                                          nullable=False)
    status: Mapped[str] = mapped_column(String(16), nullable=False, default="queued")
    progress: Mapped[float] = mapped_column(Float, nullable=False, default=0.0)
    stage: Mapped[str | None] = mapped_column(String(64))
    error_code: Mapped[str | None] = mapped_column(String(64))
    error_message: Mapped[str | None] = mapped_column(Text)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)
    started_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime)
    finished_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime)
    heartbeat_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime)
    attempts: Mapped[int] = mapped_column(Integer, nullable=False, default=0)
    claim: Mapped[str | None] = mapped_column(String(ID_LENGTH))
    worker: Mapped[str | None] = mapped_column(String(255))
    preset: Mapped[str] = mapped_column(String(64), nullable=False)
    style: Mapped[dict] = mapped_column(JSON, nullable=False)
    keyframes: Mapped[dict | None] = mapped_column(JSON)
    options: Mapped[dict] = mapped_column(JSON, nullable=False)
    seed: Mapped[int] = mapped_column(BigInteger, nullable=False)
    max_size: Mapped[int] = mapped_column(Integer, nullable=False)
    ordering: Mapped[str] = mapped_column(String(100), nullable=False)
    lighting: Mapped[bool] = mapped_column(Boolean, nullable=False)
    strokes: Mapped[bool] = mapped_column(Boolean, nullable=False, default=False)
    width: Mapped[int | None] = mapped_column(Integer)
    height: Mapped[int | None] = mapped_column(Integer)
    frames: Mapped[int | None] = mapped_column(Integer)
    frames_done: Mapped[int] = mapped_column(Integer, nullable=False, default=0)
    frames_planned: Mapped[int | None] = mapped_column(Integer)
    chunks: Mapped[int] = mapped_column(Integer, nullable=False, default=1)
    chunks_done: Mapped[int] = mapped_column(Integer, nullable=False, default=0)
    codec: Mapped[str | None] = mapped_column(String(16))
    mp4_blob_id: Mapped[str | None] = mapped_column(String(ID_LENGTH))
    webm_blob_id: Mapped[str | None] = mapped_column(String(ID_LENGTH))
    webm_codec: Mapped[str | None] = mapped_column(String(16))
    zip_blob_id: Mapped[str | None] = mapped_column(String(ID_LENGTH))


class VideoChunk(Base):
    """Frames ``start .. stop - 1`` of a video painting, painted by one task.

    The first ``blend`` frames overlap the chunk before and are cross-faded
    with it.  ``frames_done`` frames of it are painted and ``state_blob_id``
    holds the living strokes after the last of them, so a new attempt (after
    its worker died: ``heartbeat_at`` older than ``JOB_STALE_AFTER``) resumes
    there.
    """

    __tablename__ = "video_chunks"

    painting_id: Mapped[str] = mapped_column(String(ID_LENGTH),
                                             ForeignKey("video_paintings.id",
                                                        ondelete="CASCADE"),
                                             primary_key=True)
    number: Mapped[int] = mapped_column(Integer, primary_key=True)
    start: Mapped[int] = mapped_column(Integer, nullable=False)
    stop: Mapped[int] = mapped_column(Integer, nullable=False)
    blend: Mapped[int] = mapped_column(Integer, nullable=False, default=0)
    status: Mapped[str] = mapped_column(String(16), nullable=False, default="queued")
    claim: Mapped[str | None] = mapped_column(String(ID_LENGTH))
    heartbeat_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime)
    attempts: Mapped[int] = mapped_column(Integer, nullable=False, default=0)
    worker: Mapped[str | None] = mapped_column(String(255))
    frames_done: Mapped[int] = mapped_column(Integer, nullable=False, default=0)
    state_blob_id: Mapped[str | None] = mapped_column(String(ID_LENGTH))
    # When its message was last published (server.videos.recovery republishes a chunk
    # queued, or running without a heartbeat, for longer than JOB_REPUBLISH_AFTER);
    # NULL in rows of databases older than the column, which count as stranded.
    queued_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime, default=utcnow)


class VideoFrame(Base):
    """One painted frame of a chunk of a video painting: its PNG and, on request, stroke
    JSON.  A frame in an overlap has a row per chunk; once the painting is done the
    earlier chunk's row holds the cross-faded frame."""

    __tablename__ = "video_frames"

    painting_id: Mapped[str] = mapped_column(String(ID_LENGTH),
                                             ForeignKey("video_paintings.id",
                                                        ondelete="CASCADE"),
                                             primary_key=True)
    chunk: Mapped[int] = mapped_column(Integer, primary_key=True)
    index: Mapped[int] = mapped_column(Integer, primary_key=True)
    blob_id: Mapped[str] = mapped_column(String(ID_LENGTH), nullable=False)
    strokes_blob_id: Mapped[str | None] = mapped_column(String(ID_LENGTH))


# ------------------------------------------------------------- projects
class Project(Base):
    """A studio project: one photo (``image_id``) and the studio's document about it.

    ``document`` is a :mod:`painter.project` document without the photo's and
    the labels' bytes (the image and ``segmentation_id`` name them);
    ``job_id`` is the painting running when the studio last saved, so a reload
    follows it.  ``revision`` grows by one at every save.
    """

    __tablename__ = "projects"
    __table_args__ = (Index("ix_projects_owner", "owner_id", "updated_at"),)

    id: Mapped[str] = _id_column()
    owner_id: Mapped[str] = _owner_fk()
    image_id: Mapped[str] = mapped_column(String(ID_LENGTH),
                                          ForeignKey("images.id", ondelete="CASCADE"),
                                          nullable=False)
    name: Mapped[str] = mapped_column(String(200), nullable=False)
    document: Mapped[dict] = mapped_column(JSON, nullable=False)
    job_id: Mapped[str | None] = mapped_column(String(ID_LENGTH))
    revision: Mapped[int] = mapped_column(Integer, nullable=False, default=0)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)
    updated_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)


# ------------------------------------------------------------- salience
class SalienceModelRow(Base):
    """A salience classifier an owner trained (:mod:`server.salience`): the bytes of
    :meth:`painter.salience.SalienceModel.to_bytes`, its class names and what it
    was trained on.  ``name`` is unique per owner; a painting names it."""

    __tablename__ = "salience_models"
    __table_args__ = (Index("ix_salience_models_owner_name", "owner_id", "name", unique=True),)

    id: Mapped[str] = _id_column()
    owner_id: Mapped[str] = _owner_fk()
    name: Mapped[str] = mapped_column(String(64), nullable=False)
    classes: Mapped[list] = mapped_column(JSON, nullable=False)
    # [{"image_id", "counts": {label value: pixels}}] of the training masks.
    examples: Mapped[list] = mapped_column(JSON, nullable=False)
    data: Mapped[bytes] = deferred(mapped_column(LargeBinary, nullable=False))
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)


class SalienceJob(Base):
    """The salience part of a painting job of the ``salience`` painter.

    ``model_id`` is the owner's model it paints with (null: the built-in
    ``model_name``).  ``generations`` null is one pass; otherwise the job is
    a genetic search: ``state`` is the last stored generation's
    :meth:`painter.painters.salience.GAState.to_bytes` (a restarted attempt
    resumes from it), ``history`` its best/mean/worst per generation and
    ``best_png`` the best painting so far.
    """

    __tablename__ = "salience_jobs"

    job_id: Mapped[str] = mapped_column(String(ID_LENGTH),
                                        ForeignKey("jobs.id", ondelete="CASCADE"),
                                        primary_key=True)
    model_id: Mapped[str | None] = mapped_column(
        String(ID_LENGTH), ForeignKey("salience_models.id", ondelete="SET NULL"))
    model_name: Mapped[str] = mapped_column(String(64), nullable=False)
    generations: Mapped[int | None] = mapped_column(Integer)
    population: Mapped[int | None] = mapped_column(Integer)
    window: Mapped[int | None] = mapped_column(Integer)
    tolerance: Mapped[float | None] = mapped_column(Float)
    generation: Mapped[int | None] = mapped_column(Integer)
    history: Mapped[list] = mapped_column(JSON, nullable=False, default=list)
    stopped: Mapped[str | None] = mapped_column(String(32))
    state: Mapped[bytes | None] = deferred(mapped_column(LargeBinary))
    best_fitness: Mapped[float | None] = mapped_column(Float)
    best_png: Mapped[bytes | None] = deferred(mapped_column(LargeBinary))
    updated_at: Mapped[dt.datetime] = mapped_column(UTCDateTime, default=utcnow)


class SalienceEval(Base):
    """One painting of a GA generation to render and score (a unit of parallel work).

    ``genome_hash`` identifies the genome, so an evaluation done before a
    worker died is not redone.  ``claim`` is the attempt evaluating it
    (``status`` running) since ``claimed_at``; ``edges`` are
    :func:`painter.painters.salience.pack_edges` bytes once done.
    """

    __tablename__ = "salience_evals"
    __table_args__ = (
        CheckConstraint("status IN ('queued', 'running', 'done')",
                        name="ck_salience_evals_status"),
        Index("ix_salience_evals_job", "job_id", "genome_hash", unique=True),
    )

    id: Mapped[str] = _id_column()
    job_id: Mapped[str] = mapped_column(String(ID_LENGTH),
                                        ForeignKey("jobs.id", ondelete="CASCADE"),
                                        nullable=False)
    generation: Mapped[int] = mapped_column(Integer, nullable=False)
    genome_hash: Mapped[str] = mapped_column(String(64), nullable=False)
    genome: Mapped[dict] = deferred(mapped_column(JSON, nullable=False))
    status: Mapped[str] = mapped_column(String(16), nullable=False, default="queued")
    claim: Mapped[str | None] = mapped_column(String(ID_LENGTH))
    claimed_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime)
    worker: Mapped[str | None] = mapped_column(String(255))
    fitness: Mapped[float | None] = mapped_column(Float)
    edges: Mapped[bytes | None] = deferred(mapped_column(LargeBinary))
    seconds: Mapped[float | None] = mapped_column(Float)
