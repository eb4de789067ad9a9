"""Studio projects: one photo with the studio's document about it, autosaved as the user
edits, listed, renamed, duplicated, deleted, exported and imported as one JSON file
(:mod:`painter.project`)."""
