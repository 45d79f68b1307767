"""PyBullet's C library writes ``b3Warning``, ``argv[0]=`` and build banners straight to file descriptor 1,
past ``sys.stdout``. Command lines that print JSON must not see them: redirect fd 1 while Bullet runs."""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator


@contextlib.contextmanager
def native_stdout_to_stderr() -> Iterator[None]:
    """Send whatever C code writes to fd 1 to fd 2 for the duration; Python's own prints are unaffected
    because ``sys.stdout`` is flushed first and keeps writing through a duplicate of the original fd."""
    sys.stdout.flush()
    try:
        original = os.dup(1)
    except OSError:  # no real fd 1 (embedded interpreters): nothing to protect
        yield
        return
    saved_stdout = sys.stdout
    try:
        sys.stdout = os.fdopen(os.dup(original), "w", buffering=1, closefd=True)
        os.dup2(2, 1)
        yield
    finally:
        try:
            sys.stdout.flush()
            sys.stdout.close()
        finally:
            sys.stdout = saved_stdout
            os.dup2(original, 1)
            os.close(original)
