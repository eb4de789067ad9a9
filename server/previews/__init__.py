"""Studio previews: ``POST /api/v1/previews`` (a painting request painted small on
the request thread, admitted fairly and superseded per stream by ``gate``,
painted by ``service`` through the painting path itself), and preset thumbnails
painted from the user's photo (``GET /api/v1/images/{id}/thumbnails/{painter}/
{preset}.png``, kept as blobs); ``views``, ``openapi``."""
