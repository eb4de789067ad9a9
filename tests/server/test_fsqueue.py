"""The embedded broker never hands a consumer a half-written message."""

import threading

from kombu import Connection

from server.fsqueue import Transport


def test_consumers_only_see_whole_messages(tmp_path):
    folder = tmp_path / "queue"
    folder.mkdir()
    options = {"data_folder_in": str(folder), "data_folder_out": str(folder),
               "control_folder": str(tmp_path), "store_processed": False}
    payload = "x" * 200_000                     # big enough to be written in pieces
    count = 200
    got, errors = [], []
    done = threading.Event()

    def consume():
        with Connection(transport=Transport, transport_options=options) as conn:
            queue = conn.SimpleQueue("jobs")
            while len(got) < count and not done.is_set():
                try:
                    got.append(queue.get(timeout=0.05).payload)
                except queue.Empty:
                    continue
                except Exception as exc:        # a partial file fails to decode
                    errors.append(exc)
                    return

    reader = threading.Thread(target=consume)
    reader.start()
    with Connection(transport=Transport, transport_options=options) as conn:
        queue = conn.SimpleQueue("jobs")
        for i in range(count):
            queue.put({"i": i, "data": payload})
    reader.join(timeout=120)
    done.set()
    assert not errors, errors[:1]
    assert sorted(m["i"] for m in got) == list(range(count))
    assert all(m["data"] == payload for m in got)
    assert not any(p.name.endswith(".tmp") for p in folder.iterdir())


def test_a_message_is_invisible_until_it_is_whole(tmp_path, monkeypatch):
    import builtins

    import server.fsqueue as fsqueue

    folder = tmp_path / "queue"
    folder.mkdir()
    seen_while_writing = []
    real_open = builtins.open

    class Watched:
        def __init__(self, fh):
            self.fh = fh

        def write(self, data):
            # What a consumer could pick up at this moment: any *.msg file.
            seen_while_writing.extend(p.name for p in folder.iterdir()
                                      if p.name.endswith(".msg"))
            return self.fh.write(data)

        def __enter__(self):
            self.fh.__enter__()
            return self

        def __exit__(self, *exc):
            return self.fh.__exit__(*exc)

        def __getattr__(self, name):
            return getattr(self.fh, name)

    opened = []

    def watched_open(path, *args, **kwargs):
        opened.append(str(path))
        return Watched(real_open(path, *args, **kwargs))

    monkeypatch.setattr(fsqueue, "open", watched_open, raising=False)
    options = {"data_folder_in": str(folder), "data_folder_out": str(folder),
               "control_folder": str(tmp_path), "store_processed": False}
    with Connection(transport=fsqueue.Transport, transport_options=options) as conn:
        queue = conn.SimpleQueue(f"watched-{tmp_path.name}")
        queue.put({"n": 1})
        # The message was written in the queue folder, and while it was being
        # written no consumer-visible file existed.
        assert opened and all(path.startswith(str(folder)) for path in opened)
        assert not seen_while_writing
        assert queue.get(timeout=1).payload == {"n": 1}
