"""Salience paintings on a worker: one pass with a stored model, the genetic
search's driver, and one evaluation of a generation (engine and storage).

**The driver** is the painting job (:func:`server.paintings.worker.run_job`
claims it and beats for it, so cancel, the watchdog and takeover work as for
every job).  Each generation's new genomes become ``salience_evals`` rows,
published as a Celery group of :data:`EVALUATE_TASK` messages; then the
driver *itself* claims and evaluates the rows nobody has taken yet, and waits
only for rows another worker is evaluating.  So a driver never blocks a
worker slot on work queued behind it (one worker thread still finishes the
search; each extra worker process takes a share of every generation), and a
row whose worker died (claimed longer than ``JOB_STALE_AFTER`` ago) is taken
back.  After each generation the :class:`~painter.painters.salience.GAState`
is stored; a new attempt of the job (the watchdog requeues a job whose worker
died) resumes from it, and rows already done (same genome hash) are not
evaluated again: a killed worker loses at most the paintings in flight.
"""

from __future__ import annotations

import hashlib
import logging
import time

from flask import current_app
from sqlalchemy import delete, select, update
from sqlalchemy.exc import IntegrityError

from ..celery_app import PUBLISH_RETRY, celery_app, is_filesystem_broker
from ..db import get_db, new_id
from ..images.service import image_pixels
from ..models import Image, Job, SalienceEval, SalienceJob, utcnow
from .stored import cached_analysis, engine_model

__all__ = ["SALIENCE", "EVALUATE_TASK", "paint_salience", "evaluate_one", "genome_hash",
           "GenerationEvaluator", "parallel_threads_safe"]

log = logging.getLogger(__name__)

EVALUATE_TASK = "painterly.salience_evaluate"
#: The painter this feature serves.
SALIENCE = "salience"


def genome_hash(genome):
    """SHA-256 (hex) of a genome's arrays: equal genomes, equal evaluations."""
    h = hashlib.sha256()
    h.update(genome.seeds.tobytes())
    h.update(genome.keys.tobytes())
    return h.hexdigest()


def parallel_threads_safe():
    """Whether numba kernels may run in several threads of one process at once.

    The ``tbb`` and ``omp`` threading layers are thread safe, ``workqueue`` is
    not; an embedded worker (a threads pool) then evaluates inline only.
    """
    import numba

    try:
        return numba.threading_layer() in ("tbb", "omp")
    except ValueError:                     # no parallel kernel ran yet: what would load
        for module in ("numba.np.ufunc.tbbpool", "numba.np.ufunc.omppool"):
            try:
                __import__(module)
                return True
            except ImportError:
                continue
        return False


def _publishes(app):
    """Whether this process publishes evaluations (``SALIENCE_PUBLISH``; with the
    embedded filesystem broker only if threads are safe for numba)."""
    if not app.config["SALIENCE_PUBLISH"]:
        return False
    return parallel_threads_safe() or not is_filesystem_broker(app)


def _job_inputs(job, image):
    """Parameters and analysis of a salience job (cached per process)."""
    from painter.imageio import resize_to_max
    from painter.painters.salience import SalienceParams

    row = get_db().get(SalienceJob, job.id)
    params = SalienceParams.from_dict(job.params)
    analysis = cached_analysis(image.id, job.max_size, params, row.model_id, row.model_name,
                               lambda: resize_to_max(image_pixels(image), job.max_size))
    return row, params, analysis


# ------------------------------------------------------------------ one evaluation
def _claim_eval(eval_id, hostname):
    db = get_db()
    claim = new_id()
    result = db.execute(update(SalienceEval)
                        .where(SalienceEval.id == eval_id, SalienceEval.status == "queued")
                        .values(status="running", claim=claim, claimed_at=utcnow(),
                                worker=hostname))
    db.commit()
    return claim if result.rowcount == 1 else None


def _evaluate_row(eval_id, claim, analysis, params):
    """Evaluate a claimed row and store its result; False if the claim was lost."""
    from painter.painters.salience import Genome, evaluate_genome, pack_edges

    db = get_db()
    genome = Genome.from_dict(db.scalar(select(SalienceEval.genome)
                                        .where(SalienceEval.id == eval_id)))
    started = time.perf_counter()
    fit, edges = evaluate_genome(analysis, params, genome)
    result = db.execute(update(SalienceEval)
                        .where(SalienceEval.id == eval_id, SalienceEval.claim == claim,
                               SalienceEval.status == "running")
                        .values(status="done", fitness=float(fit), edges=pack_edges(edges),
                                seconds=round(time.perf_counter() - started, 6)))
    db.commit()
    return result.rowcount == 1


def evaluate_one(eval_id, *, hostname=None):
    """The body of :data:`EVALUATE_TASK`: claim a queued evaluation, render and score it.

    Returns
    -------
    str
        ``"done"``, or ``"skipped"`` (taken or finished by another, or its
        job gone or no longer running).
    """
    db = get_db()
    row = db.get(SalienceEval, eval_id)
    if row is None or row.status != "queued":
        return "skipped"
    job = db.get(Job, row.job_id)
    if job is None or job.status != "running":
        return "skipped"
    claim = _claim_eval(eval_id, hostname or current_app.name)
    if claim is None:
        return "skipped"
    image = db.get(Image, job.image_id)
    _, params, analysis = _job_inputs(job, image)
    return "done" if _evaluate_row(eval_id, claim, analysis, params) else "skipped"


# ------------------------------------------------------------------ the driver
class GenerationEvaluator:
    """The ``evaluate`` of a :class:`~painter.painters.salience.SalienceGA` run by a job.

    Parameters
    ----------
    job_id : str
    analysis, params
        The job's analysis and parameters (for the evaluations done here).
    check : callable
        Called while waiting; raises to stop (the job's progress reporter).
    publish : bool
        Publish each generation as a Celery group for other workers to share.
    """

    def __init__(self, job_id, analysis, params, *, check, publish, hostname=None):
        self.job_id = job_id
        self.analysis = analysis
        self.params = params
        self.check = check
        self.publish = publish
        self.hostname = hostname
        self.ga = None
        self.evaluated_here = 0
        self.evaluated = 0

    def _generation(self, genomes):
        st = self.ga.state if self.ga is not None else None
        if st is None:
            return 0
        return st.generation if genomes is st.population else st.generation + 1

    def _rows(self, genomes):
        """Insert the missing rows of a batch; returns ``{hash: id}`` and the ids to publish."""
        db = get_db()
        generation = self._generation(genomes)
        # Rows of generations before the stored one are of no further use.
        db.execute(delete(SalienceEval).where(SalienceEval.job_id == self.job_id,
                                              SalienceEval.generation < generation - 1))
        hashes = [genome_hash(g) for g in genomes]
        existing = dict(db.execute(select(SalienceEval.genome_hash, SalienceEval.id)
                                   .where(SalienceEval.job_id == self.job_id,
                                          SalienceEval.genome_hash.in_(set(hashes)))).all())
        fresh = []
        for h, g in zip(hashes, genomes):
            if h not in existing:
                row = SalienceEval(id=new_id(), job_id=self.job_id, generation=generation,
                                   genome_hash=h, genome=g.to_dict(), status="queued")
                existing[h] = row.id
                db.add(row)
                fresh.append(row.id)
        db.commit()
        queued = db.scalars(select(SalienceEval.id).where(
            SalienceEval.id.in_(set(existing.values())), SalienceEval.status == "queued")).all()
        return hashes, existing, list(queued)

    def _publish(self, ids):
        from celery import group

        if not ids:
            return
        try:
            queue = current_app.config["QUEUE_NAME"]
            group(celery_app().signature(EVALUATE_TASK, args=[i], queue=queue, immutable=True)
                  for i in ids).apply_async(retry=True, retry_policy=PUBLISH_RETRY)
        except Exception as exc:            # the driver evaluates them itself
            log.warning("job %s: evaluations not published (%s); evaluating here",
                        self.job_id, exc)

    def __call__(self, genomes):
        hashes, ids, queued = self._rows(genomes)
        if self.publish:
            self._publish(queued)
        db = get_db()
        pending = set(ids.values())
        stale = current_app.config["JOB_STALE_AFTER"]
        poll = current_app.config["SALIENCE_POLL"]
        while True:
            rows = db.execute(select(SalienceEval.id, SalienceEval.status,
                                     SalienceEval.claimed_at)
                              .where(SalienceEval.id.in_(pending))).all()
            db.commit()
            waiting = [r for r in rows if r.status != "done"]
            if not waiting:
                break
            todo = [r.id for r in waiting if r.status == "queued"]
            claimed = None
            for eval_id in todo:
                claimed = _claim_eval(eval_id, self.hostname)
                if claimed is not None:
                    if _evaluate_row(eval_id, claimed, self.analysis, self.params):
                        self.evaluated_here += 1
                    break
            if claimed is None:
                now = utcnow()
                for r in waiting:
                    if r.status == "running" and r.claimed_at is not None and \
                            (now - r.claimed_at).total_seconds() > stale:
                        db.execute(update(SalienceEval)
                                   .where(SalienceEval.id == r.id,
                                          SalienceEval.status == "running",
                                          SalienceEval.claimed_at == r.claimed_at)
                                   .values(status="queued", claim=None))
                        db.commit()
                        log.warning("job %s: evaluation %s taken back from a lost worker",
                                    self.job_id, r.id)
                time.sleep(poll)
            self.check()
        found = dict(db.execute(select(SalienceEval.id, SalienceEval.fitness)
                                .where(SalienceEval.id.in_(pending))).all())
        edges = dict(db.execute(select(SalienceEval.id, SalienceEval.edges)
                                .where(SalienceEval.id.in_(pending))).all())
        db.commit()
        self.evaluated += len(genomes)
        return [(found[ids[h]], edges[ids[h]]) for h in hashes]


def _store_generation(job_id, claim, ga, lighting, last_best):
    """Store a generation's state, history and (if it improved) best painting, if this
    attempt still owns the job; returns the best fitness stored."""
    from painter.imageio import encode_png
    from painter.painters.salience import render_genome

    st = ga.state
    values = {"state": st.to_bytes(), "generation": st.generation,
              "history": [s.to_dict() for s in st.history], "stopped": st.stopped,
              "best_fitness": float(st.best_fitness), "updated_at": utcnow()}
    if st.best is not None and (last_best is None or st.best_fitness > last_best):
        painting = render_genome(ga.analysis, ga.params, st.best, seed=ga.seed,
                                 lighting=lighting)
        values["best_png"] = encode_png(painting.canvas)
    db = get_db()
    owns = db.scalar(select(Job.id).where(Job.id == job_id, Job.claim == claim,
                                          Job.status == "running"))
    if owns is None:
        db.rollback()
        return last_best
    db.execute(update(SalienceJob).where(SalienceJob.job_id == job_id).values(**values))
    db.commit()
    return float(st.best_fitness)


def paint_salience(job, image, reporter, *, hostname=None):
    """Paint a job of the ``salience`` painter that has a ``salience_jobs`` row: one
    pass with its model, or the genetic search; None for a job without one (the
    registry paints it with the built-in model).

    ``reporter`` is the attempt's progress callback
    (:class:`server.paintings.worker.ProgressReporter`: raises to stop).
    """
    from painter.imageio import resize_to_max
    from painter.painters.registry import paint_with
    from painter.painters.salience import SalienceGA

    db = get_db()
    row = db.get(SalienceJob, job.id)
    if row is None:
        return None
    if row.generations is None:
        reporter(0.01, "loading")
        pixels = resize_to_max(image_pixels(image), job.max_size)
        return paint_with(SALIENCE, pixels, job.params, seed=job.seed, progress=reporter,
                          lighting=job.lighting,
                          salience_model=engine_model(row.model_id, row.model_name))
    reporter(0.0, "salience analysis")
    started = time.perf_counter()
    row, params, analysis = _job_inputs(job, image)
    analysed = time.perf_counter()
    app = current_app._get_current_object()

    def check():
        reporter(reporter.fraction, reporter.stage or "evaluating")

    evaluator = GenerationEvaluator(job.id, analysis, params, check=check,
                                    publish=_publishes(app), hostname=hostname)
    state = db.scalar(select(SalienceJob.state).where(SalienceJob.job_id == job.id))
    if state is not None:
        ga = SalienceGA.from_state(analysis, state, evaluate=evaluator,
                                   generations=row.generations)
        log.info("job %s: resuming the search at generation %d", job.id, ga.state.generation)
    else:
        ga = SalienceGA(analysis, params, population=row.population,
                        generations=row.generations, window=row.window,
                        tolerance=row.tolerance, seed=job.seed, evaluate=evaluator)
    evaluator.ga = ga
    last = {"best": row.best_fitness}

    def on_generation(st):
        last["best"] = _store_generation(job.id, reporter.claim, ga, job.lighting,
                                         last["best"])

    final = ga.run(progress=reporter, on_generation=on_generation)
    searched = time.perf_counter()
    painting = ga.best_painting(lighting=job.lighting)
    try:
        db.execute(update(SalienceJob).where(SalienceJob.job_id == job.id)
                   .values(stopped=final.stopped, updated_at=utcnow()))
        db.execute(delete(SalienceEval).where(SalienceEval.job_id == job.id))
        db.commit()
    except IntegrityError:
        db.rollback()
    painting.timings = {**painting.timings, "salience": analysed - started,
                        "search": searched - analysed,
                        "evaluations": float(evaluator.evaluated),
                        "evaluated_by_driver": float(evaluator.evaluated_here)}
    return painting
