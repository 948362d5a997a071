"""Closed-loop runs played once per test session, whichever pytest-xdist worker asks first.

A run is a pure function of its key (the in-process loop is deterministic), so the tests
that need the same run share it: :func:`shared` computes it under a lock in a folder all
workers of one session see (named after the controlling pytest process: an xdist
worker's parent, else the process itself), pickles it there, and every later caller
loads it. The root conftest.py removes the folder when the session ends.
"""

from __future__ import annotations

import fcntl
import hashlib
import os
import pickle
import tempfile
from pathlib import Path
from typing import Any, Callable


def folder() -> Path:
    """This session's folder of shared runs."""
    session = os.getppid() if os.environ.get("PYTEST_XDIST_WORKER") else os.getpid()
    return Path(tempfile.gettempdir()) / f"wheelleg-shared-runs-{session}"


def shared(key: str, compute: Callable[[], Any]) -> Any:
    """``compute()``'s value for ``key``, computed once per session (see the module
    docstring)."""
    base = folder()
    base.mkdir(exist_ok=True)
    name = hashlib.sha256(key.encode()).hexdigest()[:24]
    path, lock = base / f"{name}.pickle", base / f"{name}.lock"
    with open(lock, "w") as held:
        fcntl.flock(held, fcntl.LOCK_EX)  # a second asker waits for the first
        if path.exists():
            return pickle.loads(path.read_bytes())
        value = compute()
        path.with_suffix(".part").write_bytes(pickle.dumps(value))
        path.with_suffix(".part").rename(path)
        return value
