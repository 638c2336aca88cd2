"""Worker processes end when the process that started them dies, however it dies.

A sweep stops its pool on Ctrl-C, but a parent killed by SIGTERM or SIGKILL (a test's timeout,
a batch system, the OOM killer) runs no clean-up, and its workers would go on alone, each
finishing runs nobody reads. :func:`die_with_parent`, called first thing in each worker, makes
that impossible by two means, so it holds on every platform:

* On Linux, ``prctl(PR_SET_PDEATHSIG, SIGKILL)``: the kernel kills the worker the moment its
  parent ends. The kernel means the parent *thread*, so this is used only when the workers are
  started from the main thread (whose end is the process's end).
* Everywhere, a daemon thread that waits on multiprocessing's parent sentinel (the read end of
  a pipe only the parent holds open on POSIX, the parent's process handle on Windows), which
  becomes ready when the parent ends, and then ends the worker with ``os._exit``. A worker
  without a sentinel polls ``os.getppid()`` instead (an orphan is given a new parent).

Dask's own worker processes already exit when their parent's pipe closes
(``distributed.process.AsyncProcess``); tests check both.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import multiprocessing
import multiprocessing.connection
import os
import signal
import sys
import threading
import time

PR_SET_PDEATHSIG = 1          # from <linux/prctl.h>
ORPHAN_EXIT_CODE = 1
POLL_SECONDS = 1.0


def die_with_parent(parent_pid: int, kernel_signal: bool = True) -> None:
    """Make this process end when ``parent_pid`` does (call it in a worker, at its start)."""
    if kernel_signal:
        _ask_kernel(parent_pid)
    watcher = threading.Thread(target=_watch, args=(parent_pid,), name="herdphys-lifeline",
                               daemon=True)
    watcher.start()


def _ask_kernel(parent_pid: int) -> bool:
    """PR_SET_PDEATHSIG where the platform has it; True if it is set."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        if libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) != 0:
            return False
    except (OSError, AttributeError):
        return False
    if os.getppid() != parent_pid:   # the parent died before the signal was asked for
        os._exit(ORPHAN_EXIT_CODE)
    return True


def _watch(parent_pid: int) -> None:
    parent = multiprocessing.parent_process()
    sentinel = getattr(parent, "sentinel", None)
    if parent is not None and parent.pid == parent_pid and sentinel is not None:
        with contextlib.suppress(OSError, ValueError):
            multiprocessing.connection.wait([sentinel])
            os._exit(ORPHAN_EXIT_CODE)
    while os.getppid() == parent_pid:
        time.sleep(POLL_SECONDS)
    os._exit(ORPHAN_EXIT_CODE)
