"""Painting jobs and their files: ``/api/v1/paintings``.

``views``       start, list, poll, cancel, delete, download
``validation``  the request's checks; ``design`` its region styles and field design
``resources``   the JSON of a job and the 202 answer
``stored``      what a stored job paints with (painter, params, preset; old rows too)
``service``     create a job, hand it to the workers, cancel, delete
``tasks``       the Celery task; ``worker`` its body (claim, paint, store, stop)
``recovery``    the watchdog's checks, republishing after a restart
``results``     the stored files of a finished painting
``openapi``     this feature's part of the document
"""
