"""Issue 12: a study's workers are forked from one warm fork server (``vtts study run``
with ``--workers forked``, the default), or spawned cold (``--workers spawned``)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from studies import load_results
from tests.studies.conftest import REPO

pytestmark = pytest.mark.skipif(sys.platform != "linux", reason="reads /proc (Linux)")


def _run_cli(study, root, workers: str) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "vtts", "study", "run", str(study), "--out", str(root)]
    proc = subprocess.Popen(
        [*cmd, "--n-jobs", "2", "--no-progress", "--workers", workers],
        cwd=REPO,  # the fake model is imported as tests.studies.fake_model
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, out + err
    assert "warning" not in err, err  # the server's warm-up did not fail
    return proc


def test_forked_workers_come_from_one_warm_single_threaded_server(make_study, tmp_path):
    """Every sample runs in a child of the same process, which is not the command's (the
    parent is never forked), ran one thread when it forked (no lock can be held by
    another thread), and had imported the warm-up and the time loop before the
    sample's call (the fake model imports neither)."""
    proc = _run_cli(make_study(samples=6, model="worker_origin"), tmp_path, "forked")
    table, _ = load_results(tmp_path / "fake")
    assert (table["status"] == "ok").all()
    assert table["parent_pid"].nunique() == 1
    assert table["parent_pid"].iloc[0] != proc.pid
    assert table["worker_pid"].nunique() <= 2
    assert (table["parent_threads"] == 1).all()
    assert (table["preloaded"] == 1.0).all()
    assert (table["timeloop_loaded"] == 1.0).all()


def test_spawned_workers_are_the_commands_children_and_start_cold(make_study, tmp_path):
    proc = _run_cli(make_study(samples=4, model="worker_origin"), tmp_path, "spawned")
    table, _ = load_results(tmp_path / "fake")
    assert (table["status"] == "ok").all()
    assert (table["parent_pid"] == proc.pid).all()
    assert (table["preloaded"] == 0.0).all()


def test_an_explicit_loky_start_method_is_left_alone():
    """A process that chose loky's start method keeps it, and no server starts."""
    from joblib.externals.loky.backend.context import get_start_method, set_start_method

    from studies.doe.fork_server import fork_server_pid, start_fork_server

    before, server = get_start_method(), fork_server_pid()
    set_start_method("spawn", force=True)
    try:
        assert start_fork_server() is False
        assert get_start_method() == "spawn"
        assert fork_server_pid() == server
    finally:
        set_start_method(before, force=True)


def test_the_server_environment_leaves_what_the_user_set(monkeypatch):
    from studies.doe.fork_server import SERVER_ENVIRONMENT, _server_environment

    mine, *others = SERVER_ENVIRONMENT
    monkeypatch.setenv(mine, "3")
    for name in others:
        monkeypatch.delenv(name, raising=False)
    with _server_environment():
        assert os.environ[mine] == "3"
        assert all(os.environ[name] == SERVER_ENVIRONMENT[name] for name in others)
    assert os.environ[mine] == "3"
    assert not any(name in os.environ for name in others)


def test_a_failed_warm_up_is_reported_not_raised(monkeypatch):
    """The server must come up even if the warm-up fails: the workers then load the
    model themselves."""
    import studies.doe.worker_preload as preload
    import vtts.warm

    def broken():
        raise RuntimeError("no kernels today")

    monkeypatch.setattr(vtts.warm, "load_kernels", broken)
    assert preload.warm() == "RuntimeError: no kernels today"


def test_run_study_refuses_to_run_in_a_starting_worker(make_study, tmp_path, monkeypatch):
    """An unguarded script's run_study(), re-run in a worker as it starts, stops at once
    with the fix, before planning or locking anything."""
    import multiprocessing

    from studies import run_study

    monkeypatch.setattr(multiprocessing.current_process(), "_inheriting", True, raising=False)
    with pytest.raises(RuntimeError, match=r'if __name__ == "__main__"'):
        run_study(make_study(samples=2), tmp_path, n_jobs=2, progress=False)
    assert not (tmp_path / "fake").exists()


UNGUARDED = """
from studies import run_study
from studies.doe.fork_server import start_fork_server

start_fork_server()
summary = run_study({study!r}, {root!r}, n_jobs=2, progress=False)
print("parent:", summary.line())
"""


def test_an_unguarded_script_is_told_how_to_fix_it(make_study, tmp_path):
    """Each forked worker re-runs the unguarded script: its start_fork_server() does
    nothing there and its run_study() stops with the fix (on stderr), while the parent
    records the samples as failed instead of hanging."""
    script = tmp_path / "unguarded.py"
    script.write_text(UNGUARDED.format(study=str(make_study(samples=2)), root=str(tmp_path)))
    env = {**os.environ, "PYTHONPATH": str(REPO)}  # the fake model: tests.studies.fake_model
    done = subprocess.run(
        [sys.executable, str(script)], env=env, capture_output=True, text=True, timeout=120
    )
    assert "parent: fake: done: 0 ok, 2 failed" in done.stdout, done.stdout + done.stderr
    assert "put the script's top level under" in done.stderr


def test_a_server_that_cannot_start_leaves_the_workers_spawned(monkeypatch):
    import multiprocessing.forkserver

    from joblib.externals.loky.backend.context import get_start_method

    from studies.doe.fork_server import start_fork_server

    def no_socket():
        raise OSError("AF_UNIX not supported here")

    before = get_start_method()
    monkeypatch.setattr(multiprocessing.forkserver, "ensure_running", no_socket)
    assert start_fork_server() is False
    assert get_start_method() == before
