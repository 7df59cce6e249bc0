"""Imported once by the fork server (:mod:`studies.doe.fork_server`): warm it up.

Every study worker is forked from the server and inherits what this import did:
the task's module (:mod:`studies.doe.evaluate`), loky's worker loop, numba's
kernels and the default clip's unit solution (:func:`vtts.warm.load_kernels`), the
BLAS thread controller and the code version stamped on every record — computed
here, when the code the workers run was imported, so that a record never names
a later edit of the sources.

A failure here must not stop a study: the workers would then load what they
need themselves, as spawned ones do. :func:`warm` therefore catches everything
and reports one line on stderr.
"""

from __future__ import annotations

import sys

__all__ = ["warm", "failure"]


def warm() -> str | None:
    """Import and load what a worker needs; None, or the one-line reason it failed."""
    try:
        import joblib.externals.loky.process_executor  # noqa: F401  (the worker loop)

        import studies.doe.evaluate  # noqa: F401  (the task)
        from studies.doe.version import code_version
        from vtts.blas import one_blas_thread
        from vtts.warm import load_kernels

        code_version()
        with one_blas_thread():
            load_kernels()
    except Exception as exc:  # the workers will do it themselves
        return f"{type(exc).__name__}: {exc}"
    return None


failure = warm()
if failure is not None:
    print(
        f"vtts: warning: the study workers' fork server could not warm up ({failure}); "
        "each worker loads the model itself",
        file=sys.stderr,
    )
