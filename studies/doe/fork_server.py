"""Fork a study's loky workers from a warm server instead of spawning them cold.

A spawned worker spends ≈ 1 s of CPU importing numpy, scipy, pandas and numba
and loading the compiled kernels before its first sample; on two cores with
samples of ≈ 0.25 s that is a fifth of a 32-sample study. With
:func:`start_fork_server`, loky starts its workers with Python's ``forkserver``
method: one server process, started fresh (``exec``, single-threaded), imports
:mod:`studies.doe.worker_preload` once — the model, its kernels, the clip's unit
solution, the code version — and every worker is a ``fork`` of it, warm from its
first instruction. The server's imports run beside the parent's own, so the
``vtts study run`` command calls this first thing.

The parent is never forked (it may run threads: the progress bar, the warm-up
thread of :mod:`studies.doe.worker_start`), only the server, which runs no other
thread when it forks: it starts with one BLAS/OpenMP thread (``OMP_NUM_THREADS``
etc. = 1 unless set; the model limits every call to one thread anyway) and without
the background thread of pyarrow's jemalloc (which pandas imports), see
``SERVER_ENVIRONMENT``.

It is an opt-in, process-wide choice (loky's default start method), for two
reasons: a worker re-runs the parent's main *script* as ``__mp_main__`` (as with
``spawn``), so a script must guard its top level with
``if __name__ == "__main__":``; and another library's loky pool in the same
process would be forked from the same server. The ``vtts`` command opts in; a
script opts in by calling :func:`start_fork_server` before :func:`run_study`.
Windows has no fork: there, and wherever loky's start method was chosen
already, nothing changes and the workers spawn as before. The server preloads
``vtts``: a study whose model does without it gains nothing (its workers wait for
the server's ≈ 1.3 s); ``vtts study run --workers spawned`` then starts them as before.
If the server cannot import the preload (``studies`` not importable from the
default path: Python 3.11's server ignores the parent's ``sys.path``), it forks
cold workers, which load the model themselves.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import multiprocessing.forkserver
import os
import threading

__all__ = [
    "PRELOAD",
    "SERVER_ENVIRONMENT",
    "start_fork_server",
    "fork_server_pid",
    "starting_worker",
]

# What the server imports before it forks anyone (an importable module name).
PRELOAD = "studies.doe.worker_preload"

# The server's environment where the user's does not set these: no thread besides the
# main one, so that forking it is safe (and Python >= 3.12 has nothing to warn about).
SERVER_ENVIRONMENT = {
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "JE_ARROW_MALLOC_CONF": "background_thread:false",  # pyarrow's allocator
}

_lock = threading.Lock()


def start_fork_server() -> bool:
    """Make loky fork its workers from a warm server, and start that server now
    (it imports in the background; the call returns at once). True if loky's
    workers will be forked from it; False where forkserver is unavailable
    (Windows), the server cannot be started (``OSError``), or loky's start method
    was already set to something else.
    Idempotent; a server that has died is started again. In a worker re-running
    the parent's main script as it starts (an unguarded call), it does nothing
    and returns False."""
    from joblib.externals.loky.backend.context import get_start_method, set_start_method

    if "forkserver" not in multiprocessing.get_all_start_methods() or starting_worker():
        return False
    with _lock:
        if get_start_method() not in (None, "forkserver"):
            return False  # somebody chose another method: theirs stands
        multiprocessing.set_forkserver_preload([PRELOAD])
        try:
            with _server_environment():  # the server inherits os.environ as it starts
                multiprocessing.forkserver.ensure_running()
        except OSError:  # no Unix socket or no process here: the workers spawn
            return False
        set_start_method("forkserver", force=True)
    return True


def starting_worker() -> bool:
    """True while this process is a worker being started: re-running the parent's
    main script as ``__mp_main__`` (where multiprocessing refuses to start processes)."""
    return bool(getattr(multiprocessing.current_process(), "_inheriting", False))


def fork_server_pid() -> int | None:
    """The running server's pid (None if none was started in this process)."""
    return multiprocessing.forkserver._forkserver._forkserver_pid


@contextlib.contextmanager
def _server_environment():
    """``SERVER_ENVIRONMENT`` where unset, for the block only."""
    unset = [name for name in SERVER_ENVIRONMENT if name not in os.environ]
    os.environ.update({name: SERVER_ENVIRONMENT[name] for name in unset})
    try:
        yield
    finally:
        for name in unset:
            os.environ.pop(name, None)
