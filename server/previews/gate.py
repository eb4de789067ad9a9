"""The fair, superseding admission of preview work on request threads.

A preview is small (at most ``PREVIEW_MAX_SIZE`` pixels on its long side) but
it still paints on a request thread, so the work is admitted here:

* **Slots.** At most ``PREVIEW_CONCURRENCY`` previews paint at once per
  process; a request waits at most ``PREVIEW_WAIT`` seconds for a slot, else
  503 ``busy`` with ``Retry-After``.
* **Superseding.** Each preview belongs to a *stream*, ``(owner, session)``
  (the studio sends one session id per page, its preset thumbnails one per
  preset).  A new ticket of a stream supersedes the older one: waiting, it
  leaves the queue at once (409 ``superseded``); painting, it stops at its
  engine's next progress call (:meth:`PreviewGate.check`).  So a person
  dragging a slider costs one preview, not one per position.
* **Fairness.** A freed slot goes to the waiting ticket whose owner paints the
  fewest previews now, then the one served longest ago, then the oldest
  ticket: an owner with many streams cannot crowd out another's one.  An
  owner holds at most ``PREVIEW_PER_OWNER`` live tickets (waiting or
  painting; superseded ones do not count), else 429 ``too_many_previews``.
* **Time.** A preview painting past ``PREVIEW_TIME_LIMIT`` seconds stops at
  its next progress call (422 ``too_slow``): a painter that cannot preview
  quickly is painted with Paint instead.
"""

from __future__ import annotations

import collections
import itertools
import threading
import time
from dataclasses import dataclass, field

from flask import current_app

from ..errors import ApiError

__all__ = ["PreviewGate", "Ticket", "Stopped", "preview_gate"]

_KEY = "painterly.preview_gate"


class Stopped(Exception):
    """Raised from a preview's progress callback: ``reason`` is ``"superseded"`` or
    ``"timeout"``."""

    def __init__(self, reason):
        super().__init__(reason)
        self.reason = reason


@dataclass(eq=False)
class Ticket:
    """One preview's place: its stream, its number, its deadline once painting."""

    owner: str
    stream: tuple
    number: int
    deadline: float = field(default=float("inf"))


def preview_gate(app=None):
    """The gate of ``app`` (default: the current app), made on first use from its
    ``PREVIEW_CONCURRENCY`` and ``PREVIEW_PER_OWNER``."""
    app = app or current_app._get_current_object()
    gate = app.extensions.get(_KEY)
    if gate is None:
        gate = app.extensions.setdefault(_KEY, PreviewGate(
            int(app.config["PREVIEW_CONCURRENCY"]), int(app.config["PREVIEW_PER_OWNER"])))
    return gate


class PreviewGate:
    """Slots for preview work, shared fairly by owners (see the module docstring).

    Parameters
    ----------
    slots : int
        Previews painting at once.
    per_owner : int
        Live tickets an owner may hold.
    """

    def __init__(self, slots, per_owner):
        if slots < 1 or per_owner < 1:
            raise ValueError(f"slots and per_owner must be at least 1, got {slots}, {per_owner}")
        self.slots = int(slots)
        self.per_owner = int(per_owner)
        self._cond = threading.Condition()
        self._free = self.slots
        self._numbers = itertools.count(1)
        self._latest = {}                          # stream -> number of its newest ticket
        self._waiting = []                         # tickets waiting, in arrival order
        self._painting = collections.Counter()     # owner -> tickets painting
        self._live = collections.Counter()         # owner -> live tickets
        self._held = set()                         # tickets counted in _live
        self._served = {}                          # owner -> grant number of its last slot
        self._grants = itertools.count(1)

    # -- state, under the lock ------------------------------------------------

    def _superseded(self, ticket):
        return self._latest.get(ticket.stream) != ticket.number

    def _drop_live(self, ticket):
        if ticket in self._held:
            self._held.discard(ticket)
            self._live[ticket.owner] -= 1

    def _fairest(self):
        waiting = [t for t in self._waiting if not self._superseded(t)]
        if not waiting:
            return None
        return min(waiting, key=lambda t: (self._painting[t.owner],
                                           self._served.get(t.owner, 0), t.number))

    # -- the protocol -----------------------------------------------------------

    def enter(self, owner, session, *, wait, time_limit):
        """Take a slot for a new preview of the stream ``(owner, session)``.

        Supersedes the stream's older ticket; waits at most ``wait`` seconds.

        Returns
        -------
        Ticket
            Holding a slot until :meth:`leave`; its deadline is ``time_limit``
            seconds from now.

        Raises
        ------
        ApiError
            429 ``too_many_previews`` (the owner's live tickets), 409
            ``superseded`` (a newer preview of the stream came while this one
            waited), 503 ``busy`` (no slot within ``wait``).
        """
        stream = (owner, session)
        with self._cond:
            ticket = Ticket(owner, stream, next(self._numbers))
            older = self._latest.get(stream)
            for other in list(self._held):
                if other.stream == stream and other.number == older:
                    self._drop_live(other)    # superseded: no longer counts
            if self._live[owner] >= self.per_owner:
                raise ApiError(429, "too_many_previews",
                               f"At most {self.per_owner} previews per user are painted at "
                               "once; wait for one to finish.", headers={"Retry-After": "1"})
            self._latest[stream] = ticket.number
            self._live[owner] += 1
            self._held.add(ticket)
            self._waiting.append(ticket)
            self._cond.notify_all()           # a superseded waiter leaves now
            end = time.monotonic() + float(wait)
            try:
                while True:
                    if self._superseded(ticket):
                        raise _superseded()
                    if self._free > 0 and self._fairest() is ticket:
                        break
                    remaining = end - time.monotonic()
                    if remaining <= 0:
                        raise ApiError(503, "busy", "The server is painting other previews; "
                                       "try again in a moment.", headers={"Retry-After": "2"})
                    self._cond.wait(remaining)
            except ApiError:
                self._waiting.remove(ticket)
                self._drop_live(ticket)
                self._forget(ticket)
                self._cond.notify_all()
                raise
            self._waiting.remove(ticket)
            self._free -= 1
            self._painting[owner] += 1
            self._served[owner] = next(self._grants)
            ticket.deadline = time.monotonic() + float(time_limit)
            return ticket

    def check(self, ticket):
        """Raise :class:`Stopped` when ``ticket`` is superseded or past its deadline
        (the engine's progress callback calls this)."""
        with self._cond:
            if self._superseded(ticket):
                raise Stopped("superseded")
        if time.monotonic() > ticket.deadline:
            raise Stopped("timeout")

    def is_current(self, ticket):
        """Whether ``ticket`` is still its stream's newest."""
        with self._cond:
            return not self._superseded(ticket)

    def leave(self, ticket):
        """Give back the slot of ``ticket``."""
        with self._cond:
            self._free += 1
            self._painting[ticket.owner] -= 1
            if self._painting[ticket.owner] <= 0:
                del self._painting[ticket.owner]
            self._drop_live(ticket)
            self._forget(ticket)
            self._cond.notify_all()

    def _forget(self, ticket):
        if self._latest.get(ticket.stream) == ticket.number:
            del self._latest[ticket.stream]
        if self._live.get(ticket.owner, 0) <= 0 and not self._painting.get(ticket.owner):
            # An owner with nothing waiting or painting is forgotten (memory stays bounded by the
            # owners being served): back later, it competes as a newcomer.
            self._live.pop(ticket.owner, None)
            self._served.pop(ticket.owner, None)

    def stats(self):
        """``{"free", "waiting", "painting"}``: for tests and health pages."""
        with self._cond:
            return {"free": self._free, "waiting": len(self._waiting),
                    "painting": sum(self._painting.values())}


def _superseded():
    return ApiError(409, "superseded", "A newer preview of the same settings stream was "
                    "asked for; this one was dropped.")
