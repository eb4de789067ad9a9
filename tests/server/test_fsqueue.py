"""The embedded broker never hands a consumer a half-written message."""

from kombu import Connection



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
