"""Posterior realisations: mean and covariance of the exact GP posterior."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from surrogates import GPSurrogate, PosteriorPaths
from tests.surrogates.conftest import ISHIGAMI_PROBLEM, ishigami, lhs


@pytest.fixture(scope="module")
def matern_gp():
    """Matérn 5/2 on 100 Ishigami points: Q² ≈ 0.8, a posterior with real spread
    (the quality warning is beside the point here)."""
    X = lhs(ISHIGAMI_PROBLEM, 100, seed=0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return GPSurrogate(ISHIGAMI_PROBLEM, n_restarts=0).fit(X, ishigami(X))


def test_realisations_have_the_exact_posterior_mean_and_covariance(matern_gp):
    """2000 realisations at 6 fresh points: sample mean within 4 standard errors of
    the posterior mean; sample std within 10 % of the exact latent posterior std
    (support set s = 1024 captures most of the variance); correlations within 0.1."""
    R = 2000
    Q = lhs(ISHIGAMI_PROBLEM, 6, seed=9)
    mean, cov = matern_gp.predict(Q, return_cov=True, latent=True)
    paths = PosteriorPaths(matern_gp, n_paths=R, n_support=1024, seed=1)
    Z = paths(Q)
    sd = np.sqrt(np.diag(cov))
    assert np.all(np.abs(Z.mean(axis=1) - mean) < 4 * sd / np.sqrt(R))
    np.testing.assert_allclose(Z.std(axis=1), sd, rtol=0.10)
    corr = cov / np.outer(sd, sd)
    np.testing.assert_allclose(np.corrcoef(Z), corr, atol=0.1)
    assert paths.captured_variance(Q) > 0.9


def test_realisations_reproduce_the_data(matern_gp):
    """At training points the latent posterior is nearly pinned (noise at its floor):
    every realisation passes within a few posterior std of the data."""
    paths = PosteriorPaths(matern_gp, n_paths=8, n_support=256, seed=2)
    Z = paths.evaluate_features(matern_gp.F_train_[:20])
    spread = np.abs(Z - matern_gp.z_train_[:20, None])
    assert spread.max() < 1e-2 * np.std(matern_gp.z_train_)


def test_same_seed_same_realisations(matern_gp):
    Q = lhs(ISHIGAMI_PROBLEM, 5, seed=3)
    a = PosteriorPaths(matern_gp, 4, 64, seed=7)(Q)
    b = PosteriorPaths(matern_gp, 4, 64, seed=7)(Q)
    np.testing.assert_array_equal(a, b)


def test_bad_path_settings_are_refused(matern_gp):
    with pytest.raises(ValueError, match=r"n_paths = 0 is not allowed"):
        PosteriorPaths(matern_gp, n_paths=0)
    with pytest.raises(ValueError, match=r"n_support = 4 is not allowed"):
        PosteriorPaths(matern_gp, n_support=4)
