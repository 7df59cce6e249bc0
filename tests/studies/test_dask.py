"""The dask backend on a distributed.LocalCluster bound to 127.0.0.1."""

from __future__ import annotations

import pandas as pd
import pytest

from studies import load_results, run_study
from tests.studies.conftest import comparable

distributed = pytest.importorskip("distributed")


def test_dask_cluster_gives_the_same_table_as_loky(make_study, tmp_path):
    """Through a scheduler address, as a remote cluster would be used."""
    path = make_study(samples=8, model="failing")
    run_study(path, tmp_path / "loky", n_jobs=1, progress=False)
    with distributed.LocalCluster(
        n_workers=1,
        threads_per_worker=2,
        processes=False,
        protocol="tcp",
        host="127.0.0.1",
        dashboard_address=":0",
    ) as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        summary = run_study(
            path,
            tmp_path / "dask",
            backend="dask",
            scheduler=cluster.scheduler_address,
            progress=False,
        )
    assert summary.computed == 8
    loky, _ = load_results(tmp_path / "loky" / "fake")
    dask, _ = load_results(tmp_path / "dask" / "fake")
    pd.testing.assert_frame_equal(comparable(loky), comparable(dask), check_exact=True)


def test_dask_local_cluster_started_by_the_runner(make_study, tmp_path):
    """No scheduler given: the runner starts a 1-process LocalCluster on 127.0.0.1."""
    path = make_study(samples=4)
    run_study(path, tmp_path / "loky", progress=False)
    run_study(path, tmp_path / "dask", backend="dask", n_jobs=1, progress=False)
    loky, _ = load_results(tmp_path / "loky" / "fake")
    dask, _ = load_results(tmp_path / "dask" / "fake")
    pd.testing.assert_frame_equal(comparable(loky), comparable(dask), check_exact=True)
