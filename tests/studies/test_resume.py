"""Interrupting a running study (Ctrl-C, kill -9) loses at most the samples in flight."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

from studies import load_results, run_study
from tests.studies.conftest import REPO

N = 24


def _start(study, root, env):
    cmd = [sys.executable, "-m", "vtts", "study", "run", str(study), "--out", str(root)]
    return subprocess.Popen(
        [*cmd, "--n-jobs", "2", "--no-progress"],
        cwd=REPO,
        env=env,
        start_new_session=True,  # its own process group: the loky workers go with it
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _wait_for_records(samples_dir, count, proc, timeout=60.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if samples_dir.is_dir() and len(list(samples_dir.glob("*.json"))) >= count:
            return
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.02)
    raise AssertionError(f"fewer than {count} samples stored after {timeout} s")


def test_resume_after_ctrl_c_and_kill_9_loses_nothing(make_study, tmp_path, monkeypatch):
    study = make_study(samples=N, model="slow")
    root, log = tmp_path / "res", tmp_path / "calls.log"
    samples_dir = root / "fake" / "samples"
    # 0.25 s per sample: 24 samples leave ≥ 2.5 s after each interrupt is sent, so a
    # loaded machine cannot finish the study before the signal lands
    env = {**os.environ, "FAKE_MODEL_SLEEP_S": "0.25", "FAKE_MODEL_LOG": str(log)}

    # Ctrl-C: the run stops, keeps what finished, writes the table, exits 130
    proc = _start(study, root, env)
    _wait_for_records(samples_dir, 4, proc)
    os.killpg(proc.pid, signal.SIGINT)
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err
    assert "interrupted" in out
    after_int = len(list(samples_dir.glob("*.json")))
    table, _ = load_results(root / "fake")
    assert len(table) == after_int < N

    # kill -9 of the whole process group in the middle of the next run
    proc = _start(study, root, env)
    _wait_for_records(samples_dir, after_int + 4, proc)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    before = {p.name: p.read_bytes() for p in samples_dir.glob("*.json")}
    assert after_int + 4 <= len(before) < N, "the kill came too late to test anything"

    # resume in this process
    monkeypatch.setenv("FAKE_MODEL_SLEEP_S", "0")
    monkeypatch.setenv("FAKE_MODEL_LOG", str(log))
    summary = run_study(study, root, n_jobs=1, progress=False)
    assert (summary.skipped, summary.computed) == (len(before), N - len(before))
    table, _ = load_results(root / "fake")
    assert list(table["sample"]) == list(range(N))  # none lost, none duplicated
    assert (table["status"] == "ok").all()
    assert len(list(samples_dir.glob("*.json"))) == N
    assert not list(samples_dir.glob(".*"))  # no temp file left behind
    # stored samples were not recomputed or rewritten
    assert {p.name: p.read_bytes() for p in samples_dir.glob("*.json")}.items() >= before.items()
    calls = log.read_text().split()
    stored_keys = [json.loads(b)["scenario_key"] for b in before.values()]
    assert all(calls.count(k) == 1 for k in stored_keys)
    assert set(calls) == set(table["scenario_key"])
