"""The embedded broker's queue: kombu's filesystem transport, with atomic writes.

kombu's filesystem transport creates a message file under its final name and
then writes it, while a consumer may already move and read it: the consumer
then reads an empty or partial file, fails to decode it, and Celery stops the
worker ("Unrecoverable error") with the message lost, so every later job stays
queued.  Here a message is written under a hidden temporary name that no
consumer matches and renamed into place when complete (``os.replace`` is
atomic within a folder), so a consumer only ever sees whole messages.
"""

from __future__ import annotations

import os
import uuid
from time import monotonic

from kombu.exceptions import ChannelError
from kombu.transport import filesystem
from kombu.utils.encoding import str_to_bytes
from kombu.utils.json import dumps

__all__ = ["Transport", "Channel"]


class Channel(filesystem.Channel):
    """A filesystem channel whose messages appear whole or not at all."""

    def _put(self, queue, payload, **kwargs):
        name = f"{int(round(monotonic() * 1000))}_{uuid.uuid4()}.{queue}.msg"
        final = os.path.join(self.data_folder_out, name)
        # A leading dot: `_get` matches `<stamp>_<uuid>.<queue>.msg` only.
        temporary = os.path.join(self.data_folder_out, f".{name}.tmp")
        try:
            with open(temporary, "wb") as fh:
                fh.write(str_to_bytes(dumps(payload)))
            os.replace(temporary, final)
        except OSError as exc:
            try:
                os.remove(temporary)
            except OSError:
                pass
            raise ChannelError(f"Cannot add file {final!r} to directory") from exc


class Transport(filesystem.Transport):
    """kombu's filesystem transport with :class:`Channel`'s atomic writes."""

    Channel = Channel
