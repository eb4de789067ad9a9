"""Interactive genetic search sessions ("evolutions", issue 6).

A session is a row of ``evolutions`` holding the state of a
:class:`painter.search.InteractiveGA` (seed, options, every rating with the
genome it rated) and rows of ``evolution_candidates``: the candidates shown,
each rendered at the session's preview size (``EVOLVE_PREVIEW_SIZE``, 256 px) by a Celery
task of its own; the nine tasks of a generation are published as one Celery
``group``, so several workers share a generation.

* ``POST /api/v1/evolutions`` ``{image_id, painter, preset?, seed?, search?,
  preview_size?}`` (or the older ``{image_id, space?, seed?}``:
  ``"segmentation"`` or a layered preset; ``search``: the model, ``"gp"`` by
  default or ``"eq15"``, and the GA's other options, see
  ``validation.SEARCH_OPTIONS``)
  -> 201, the first candidates (queued; poll ``GET`` until they are
  ``done``), each with the ``painter`` and ``params`` it stands for.  The
  space is the registry's (:meth:`painter.search.ParameterSpace.for_painter`)
  over the painter's preset or defaults;
* ``POST .../ratings`` ``{candidate_id, score}`` (or ``{ratings: [...]}``,
  several candidates of the grid as one step, or ``{params, score}``, settings
  given literally) -> 200, the next generation;
  a candidate not of the current generation -> 409 ``stale_candidate``; a
  score outside [-1, 1] or NaN -> 422; of two racing ratings (or undos) one
  wins and the other gets 409: both are conditional updates on the session's
  ``revision``;
* ``POST .../undo`` -> 200, the previous generation (its candidates are shown
  again, renderings included); 409 ``nothing_to_undo``;
* ``POST .../finish`` ``{candidate_id?, max_size?}`` -> 202, a painting job of
  the existing paintings machinery at full size: the chosen candidate (or the
  GA's best genome) as ``painter`` + ``params``, what the candidate says;
* ``GET .../candidates/{candidate_id}.png`` -> the preview (409 until done).

The render task is thin and idempotent: it loads the candidate by id, skips it
when done, renders through the registry, and stores the PNG blob with an update
conditional on the candidate not being done yet.  The work every candidate of an
image shares (the decoded preview-size photo and, for the segmentation painter, its
:func:`painter.painters.segmentation.painter.prepare` result) is kept in a small per-process LRU
cache on the app (``app.extensions["painterly.evolve_cache"]``).

Modules: ``ga`` (the engine's GA of a session row), ``service`` (start, rate,
undo, finish; publishing the renders), ``render`` (the worker body),
``cache`` (the per-process LRU), ``tasks`` (the Celery task), ``resources``
(JSON), ``validation``, ``views``, ``openapi``.
"""
