"""The database resource: one SQLAlchemy engine per Flask app, one session per
application context (Flask's ``get_x()`` / ``init_app(app)`` pattern).

SQLite in the instance folder is the default; ``DATABASE_URL`` (environment
``PAINTERLY_DATABASE_URL``) selects another database, e.g.
``postgresql://user@host/db`` (driven by psycopg 3).

Users keep their database between versions, so starting an app also brings an
older database up to the models (:func:`upgrade_schema`): missing tables are
created and missing columns added, nothing else is ever changed.
"""

from __future__ import annotations

import hashlib
import logging
import os
import re
import secrets

from flask import current_app, g
from sqlalchemy import create_engine, event, inspect, select
from sqlalchemy.engine import make_url
from sqlalchemy.exc import DatabaseError
from sqlalchemy.orm import sessionmaker
from sqlalchemy.schema import CreateColumn

from .models import Base, Blob

__all__ = ["Database", "init_app", "get_db", "database", "new_id", "is_id", "ID_RE",
           "store_blob", "store_blob_file", "read_blob", "blob_path", "remove_blob_files",
           "blob_folder", "upgrade_schema"]

log = logging.getLogger(__name__)

#: Resource ids: 32 lowercase hex digits.
ID_RE = re.compile(r"[0-9a-f]{32}")


def new_id():
    """A random 128-bit identifier as 32 lowercase hex digits."""
    return secrets.token_hex(16)


def is_id(value):
    """Whether ``value`` is an id of :func:`new_id`'s form."""
    return isinstance(value, str) and ID_RE.fullmatch(value) is not None


def normalize_database_url(url):
    """Pick the psycopg 3 driver for bare ``postgresql://`` URLs."""
    if url.startswith("postgres://"):
        url = "postgresql://" + url[len("postgres://"):]
    if url.startswith("postgresql://"):
        url = "postgresql+psycopg://" + url[len("postgresql://"):]
    return url


def _sqlite_pragmas(dbapi_connection, connection_record):
    cursor = dbapi_connection.cursor()
    cursor.execute("PRAGMA journal_mode=WAL")
    cursor.execute("PRAGMA synchronous=NORMAL")
    cursor.execute("PRAGMA foreign_keys=ON")
    cursor.execute("PRAGMA busy_timeout=30000")
    cursor.close()


class Database:
    """An engine and its session factory.

    Parameters
    ----------
    url : str
        SQLAlchemy URL.
    """

    def __init__(self, url):
        self.url = normalize_database_url(url)
        backend = make_url(self.url).get_backend_name()
        kwargs = {"pool_pre_ping": True}
        if backend == "sqlite":
            kwargs["connect_args"] = {"timeout": 30, "check_same_thread": False}
        self.engine = create_engine(self.url, **kwargs)
        if backend == "sqlite":
            event.listen(self.engine, "connect", _sqlite_pragmas)
        self.backend = backend
        self.sessionmaker = sessionmaker(self.engine, expire_on_commit=False)

    def create_all(self):
        """Create the missing tables and add the missing columns (idempotent)."""
        Base.metadata.create_all(self.engine)
        upgrade_schema(self.engine)

    def session(self):
        return self.sessionmaker()

    def dispose(self, *, close=True):
        self.engine.dispose(close=close)


def _missing_columns(engine, table):
    present = {c["name"] for c in inspect(engine).get_columns(table.name)}
    return [column for column in table.columns if column.name not in present]


def upgrade_schema(engine, metadata=Base.metadata):
    """Add the columns of ``metadata``'s tables that the database lacks.

    ``metadata.create_all`` creates missing tables but leaves existing ones
    alone; a database made by an older version lacks the columns added since
    (e.g. ``jobs.painter`` and ``jobs.params``).  Each is added with
    ``ALTER TABLE ... ADD COLUMN`` as the model declares it (type, server
    default, NOT NULL), which SQLite and PostgreSQL both do in place.
    Idempotent, and safe when several processes start at once: a column
    another process added meanwhile is no error.

    Returns
    -------
    list of str
        ``"table.column"`` of every column added.

    Raises
    ------
    RuntimeError
        For a missing NOT NULL column without a server default, which no
        existing row could fill.
    """
    added = []
    for table in metadata.sorted_tables:
        for column in _missing_columns(engine, table):
            if not column.nullable and column.server_default is None:
                raise RuntimeError(f"cannot add column {table.name}.{column.name} to an "
                                   "existing database: it is NOT NULL without a server "
                                   "default")
            spec = CreateColumn(column).compile(dialect=engine.dialect)
            name = engine.dialect.identifier_preparer.format_table(table)
            try:
                with engine.begin() as conn:
                    conn.exec_driver_sql(f"ALTER TABLE {name} ADD COLUMN {spec}")
            except DatabaseError:
                if column.name in {c.name for c in _missing_columns(engine, table)}:
                    raise
                continue                  # another process added it first
            log.warning("database upgraded: added column %s.%s", table.name, column.name)
            added.append(f"{table.name}.{column.name}")
    return added


def init_app(app):
    """Create the app's database (tables included) and register the teardown."""
    url = app.config.get("DATABASE_URL")
    if not url:
        url = "sqlite:///" + os.path.join(app.instance_path, "painterly.sqlite3")
    db = Database(url)
    db.create_all()
    app.extensions["painterly.db"] = db
    app.teardown_appcontext(_close_session)
    return db


def database(app=None):
    """The :class:`Database` of ``app`` (default: the current app)."""
    return (app or current_app).extensions["painterly.db"]


def get_db():
    """The session of the current application context, created on first use."""
    if "db_session" not in g:
        g.db_session = database().session()
    return g.db_session


def _close_session(exc):
    session = g.pop("db_session", None)
    if session is not None:
        session.close()


def store_blob(session, data, *, kind, media_type, cache_key=None):
    """Add a blob holding ``data`` to ``session`` (not committed); returns it."""
    blob = Blob(id=new_id(), kind=kind, media_type=media_type, size=len(data),
                sha256=hashlib.sha256(data).hexdigest(), cache_key=cache_key, data=data)
    session.add(blob)
    return blob


def blob_folder(app=None):
    """The folder of file-backed blobs: ``BLOB_DIR``, default ``<instance>/blobs`` (with
    several machines, a folder they all share)."""
    app = app or current_app
    return app.config.get("BLOB_DIR") or os.path.join(app.instance_path, "blobs")


def store_blob_file(session, source, *, kind, media_type, sha256, size):
    """Add a blob whose bytes are the file ``source`` (moved into the blob folder).

    For results too large for a database row (``BLOB_INLINE_MAX``); the row
    is added to ``session``, not committed.
    """
    blob_id = new_id()
    relative = os.path.join(blob_id[:2], blob_id)
    target = os.path.join(blob_folder(), relative)
    os.makedirs(os.path.dirname(target), exist_ok=True)
    os.replace(source, target)
    blob = Blob(id=blob_id, kind=kind, media_type=media_type, size=size, sha256=sha256,
                data=b"", path=relative)
    session.add(blob)
    return blob


def blob_path(session, blob_id):
    """The absolute file of a file-backed blob, or None for a blob kept in its row."""
    relative = session.scalar(select(Blob.path).where(Blob.id == blob_id))
    return None if relative is None else os.path.join(blob_folder(), relative)


def remove_blob_files(paths):
    """Delete the files of deleted file-backed blobs (relative paths; missing ones ignored)."""
    for relative in paths:
        if relative:
            try:
                os.unlink(os.path.join(blob_folder(), relative))
            except FileNotFoundError:
                pass


def read_blob(session, blob_id):
    """Return ``(data, media_type, sha256)`` of a blob, or None (a file-backed blob's
    file is read: stream large ones with :func:`blob_path` instead)."""
    row = session.execute(select(Blob.data, Blob.media_type, Blob.sha256, Blob.path)
                          .where(Blob.id == blob_id)).first()
    if row is None:
        return None
    data, media_type, sha, relative = row
    if relative is not None:
        with open(os.path.join(blob_folder(), relative), "rb") as fh:
            data = fh.read()
    return data, media_type, sha
