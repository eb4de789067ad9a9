"""Salience (issue 11, seed 000 §2.2): salience overlays of an image, the owners'
trained classifier models, and salience paintings, one pass or a genetic search
whose generations are evaluated across workers.

``views`` (HTTP) → ``service`` (database, queue) → ``tasks`` (Celery) →
``worker`` (the search's driver and one evaluation: engine and storage);
``stored`` reads models and analyses for both sides; ``validation`` and
``openapi`` as every feature.
"""
