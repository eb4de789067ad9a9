"""The app factory, its configuration, the editor page and the command line."""

from __future__ import annotations

import os
import stat

import pytest
from serverkit import assert_json_error


def test_editor_page_is_served_with_a_session_cookie(app):
    client = app.test_client()
    response = client.get("/")
    assert response.status_code == 200 and response.mimetype == "text/html"
    assert "painterly_session" in response.headers.get("Set-Cookie", "")
    assert response.headers["X-Content-Type-Options"] == "nosniff"


def test_static_and_template_folders_are_the_repository_ones(app):
    from server import REPO_ROOT

    assert os.path.samefile(app.static_folder, REPO_ROOT / "static")
    assert os.path.samefile(app.template_folder, REPO_ROOT / "templates")
    assert_json_error(app.test_client().get("/static/no-such-file.js"), 404, "not_found")


def test_secret_key_is_generated_once_and_kept(tmp_path, clean_env):
    from server import create_app

    first = create_app({"TESTING": True}, instance_path=tmp_path / "instance")
    second = create_app({"TESTING": True}, instance_path=tmp_path / "instance")
    key_file = tmp_path / "instance" / "secret_key"
    assert first.config["SECRET_KEY"] == second.config["SECRET_KEY"]
    assert len(first.config["SECRET_KEY"]) == 64
    assert stat.S_IMODE(key_file.stat().st_mode) == 0o600
    assert (tmp_path / "instance" / "painterly.sqlite3").exists()


def test_environment_overrides_defaults_and_test_config(tmp_path, clean_env, monkeypatch):
    from server import create_app

    monkeypatch.setenv("PAINTERLY_SECRET_KEY", "from-env")
    monkeypatch.setenv("PAINTERLY_JOB_TIME_LIMIT", "900")
    monkeypatch.setenv("PAINTERLY_QUEUE_NAME", "jobs-x")
    app = create_app({"TESTING": True, "JOB_TIME_LIMIT": 5}, instance_path=tmp_path / "i")
    assert app.config["SECRET_KEY"] == "from-env"
    assert app.config["JOB_TIME_LIMIT"] == 900
    celery = app.extensions["celery"]
    assert celery.conf.task_time_limit == 900 and celery.conf.task_default_queue == "jobs-x"
    assert celery.conf.task_acks_late and celery.conf.task_reject_on_worker_lost
    assert not (tmp_path / "i" / "secret_key").exists()


def test_instance_config_file_is_read(tmp_path, clean_env):
    from server import create_app

    instance = tmp_path / "instance"
    instance.mkdir()
    (instance / "config.py").write_text("DEFAULT_MAX_SIZE = 321\n")
    app = create_app(None, instance_path=instance)
    assert app.config["DEFAULT_MAX_SIZE"] == 321


def test_filesystem_broker_lives_in_the_instance_folder(app):
    options = app.extensions["celery"].conf.broker_transport_options
    queue = os.path.join(app.instance_path, "broker", "queue")
    assert options["data_folder_in"] == options["data_folder_out"] == queue
    assert options["polling_interval"] == 0.1
    assert os.path.isdir(queue)


@pytest.mark.parametrize("url, expected", [
    ("postgresql://u@h/db", "postgresql+psycopg://u@h/db"),
    ("postgres://u@h/db", "postgresql+psycopg://u@h/db"),
    ("postgresql+psycopg://u@h/db", "postgresql+psycopg://u@h/db"),
    ("sqlite:////tmp/x.db", "sqlite:////tmp/x.db"),
])
def test_database_urls_use_psycopg_3(url, expected):
    from server.db import normalize_database_url

    assert normalize_database_url(url) == expected


def test_ids_are_random_128_bit_hex():
    from server.db import new_id

    ids = {new_id() for _ in range(1000)}
    assert len(ids) == 1000
    assert all(len(i) == 32 and int(i, 16) >= 0 for i in ids)


def test_cli_without_a_command_is_a_usage_error(capsys):
    from server.cli import main

    assert main([]) == 2
    assert main(["paint"]) == 2
    assert "usage" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_info:
        main(["serve", "--help"])
    assert exit_info.value.code == 0
    assert "--instance" in capsys.readouterr().out
