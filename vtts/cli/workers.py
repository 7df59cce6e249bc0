"""The ``--backend`` and ``--workers`` options of the commands that run studies
(``study run``, ``calibrate``, ``design``): loky or dask, and how local workers
start: forked from a warm server, or spawned."""

from __future__ import annotations

__all__ = ["add_backend_options", "start_local_workers"]


def add_backend_options(parser) -> None:
    """Add ``--backend {loky,dask}`` (default loky) and ``--workers {forked,spawned}``
    (default forked) to ``parser``."""
    parser.add_argument(
        "--backend",
        choices=("loky", "dask"),
        default="loky",
        help="joblib backend: loky (local processes, default) or dask (needs vtts[dask])",
    )
    parser.add_argument(
        "--workers",
        choices=("forked", "spawned"),
        default="forked",
        help="how local (loky) workers start: forked from one warm server that imported the "
        "model once (default; Linux and macOS, spawned elsewhere), or spawned, each importing "
        "the model and its kernels itself (≈ 1 s each)",
    )


def start_local_workers(args, runs: bool = True) -> None:
    """Start the fork server now (it imports while this process does) if ``args`` runs
    samples (``runs``) on more than one local loky worker with ``--workers forked``
    (a bad ``--n-jobs`` starts nothing: the command refuses it next)."""
    local = args.backend == "loky" and (args.n_jobs > 1 or args.n_jobs == -1)
    if runs and local and args.workers == "forked":
        from studies.doe.fork_server import start_fork_server

        start_fork_server()
