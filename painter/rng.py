"""Seeds and random generators: the one place where they are checked.

The engine takes randomness in two forms:

``seed``
    A non-negative integer, where the result records it so that it can be
    reproduced (:func:`painter.paint`, the segmentation painter, an
    interactive search session).  :func:`check_seed` validates it.
``rng``
    An integer seed, a :class:`numpy.random.Generator` (used as it is, so
    its state advances) or None (fresh entropy from the operating system),
    as in scikit-image.  :func:`check_random_state` turns any of them into
    a Generator.

A seed ``s`` and ``numpy.random.default_rng(s)`` give the same draws, so a
function may pass its seed on as an ``rng``.  Both raise :class:`SeedError`,
which names the bad value.
"""

from __future__ import annotations

import numbers

import numpy as np

from .errors import SeedError

__all__ = ["check_seed", "check_random_state", "child_generator"]


def check_seed(seed, *, name="seed"):
    """Validate a seed.

    Parameters
    ----------
    seed : int
        A non-negative integer (``numpy`` integers too; booleans are refused).
    name : str, optional
        How the seed is called in error messages (e.g. ``"--seed"``).

    Returns
    -------
    int

    Raises
    ------
    SeedError
        (a ValueError and a TypeError) naming ``name`` and the bad value.
    """
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise SeedError(f"{name} must be a non-negative integer, got {seed!r}", field=name)
    return int(seed)


def check_random_state(rng, *, name="rng"):
    """Turn a seed, a Generator or None into a :class:`numpy.random.Generator`.

    Parameters
    ----------
    rng : int, numpy.random.Generator or None
        A seed (see :func:`check_seed`) gives ``numpy.random.default_rng(rng)``;
        a Generator is returned as it is (not copied); None gives a Generator
        seeded from fresh operating-system entropy.
    name : str, optional
        How the argument is called in error messages.

    Returns
    -------
    numpy.random.Generator

    Raises
    ------
    SeedError
        (a ValueError and a TypeError) naming ``name`` and the bad value, for
        anything else (a negative or non-integer number, a legacy
        ``RandomState``, a string, ...).
    """
    if isinstance(rng, np.random.Generator):
        return rng
    if rng is None:
        return np.random.default_rng()
    if isinstance(rng, bool) or not isinstance(rng, numbers.Integral):
        raise SeedError(f"{name} must be a numpy.random.Generator, a non-negative integer "
                        f"seed or None, got {rng!r}", field=name)
    return np.random.default_rng(check_seed(rng, name=name))


def child_generator(seed, key):
    """The generator of child ``key`` of a seed, independent of its siblings.

    ``numpy.random.SeedSequence(seed, spawn_key=(key,))`` is what the
    ``key``-th :meth:`numpy.random.Generator.spawn` of ``default_rng(seed)``
    would give, without spawning the ones before it (a video's frame k asks
    for its own generator directly, so a resumed painting draws what an
    uninterrupted one drew).

    Parameters
    ----------
    seed : int
        See :func:`check_seed`.
    key : int
        Non-negative child index.

    Returns
    -------
    numpy.random.Generator
    """
    seq = np.random.SeedSequence(check_seed(seed), spawn_key=(check_seed(key, name="key"),))
    return np.random.Generator(np.random.PCG64(seq))
