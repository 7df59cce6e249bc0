"""One BLAS thread for the package's dense linear algebra.

The matrices here are small (n ≲ 10³ training points, support sets of 10³):
OpenBLAS's threads gain little on them and, on a machine whose cores are busy
with other work, their spin-waits cost a lot — measured on a shared 2-core
machine: a GP fit 7× slower and a 1024² Cholesky 5× slower with 2 threads than
with 1. Public entry points run under ``one_blas_thread``.
"""

from __future__ import annotations

import functools

from threadpoolctl import ThreadpoolController

__all__ = ["one_blas_thread", "single_blas_thread"]

_controller: ThreadpoolController | None = None


def one_blas_thread():
    """Context manager limiting BLAS to one thread (cheap: the library scan is cached)."""
    global _controller
    if _controller is None:
        _controller = ThreadpoolController()
    return _controller.limit(limits=1, user_api="blas")


def single_blas_thread(func):
    """Decorator: run ``func`` under ``one_blas_thread``."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        with one_blas_thread():
            return func(*args, **kwargs)

    return wrapper
