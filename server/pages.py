"""The editor page and the video page (the templates and its static modules live at the
repository's top-level ``templates/`` and ``static/``)."""

from __future__ import annotations

from flask import Blueprint, render_template

from .identity import assign_session_owner

__all__ = ["bp"]

bp = Blueprint("pages", __name__)


@bp.before_request
def _session_owner():
    assign_session_owner()


@bp.get("/")
def editor():
    return render_template("editor.html")


@bp.get("/p/<project_id>")
def project_page(project_id):
    """The studio with a saved project open (static/js/project.js loads it)."""
    return render_template("editor.html")


@bp.get("/video")
def video_studio():
    return render_template("video.html")
