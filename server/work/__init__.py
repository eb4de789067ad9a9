"""Work deferred from a request to a worker: ``GET /api/v1/work/{id}`` (:mod:`.views`).

A synchronous endpoint whose work grows with the image (a segmentation, a
field preview) does it in the request only for images of at most
``SYNC_MAX_PIXELS``; above, it answers 202 with a work resource
(``{"status": "queued", "work_url": ...}``) and a worker does it
(:mod:`.worker`); the client polls the work until ``done`` (its ``result`` is
what the endpoint would have answered) or ``failed`` (its ``error`` is the
error the endpoint would have answered).
"""
