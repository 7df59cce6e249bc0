"""Cross-validation: closed forms against brute force, and interval coverage."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from sklearn.gaussian_process import GaussianProcessRegressor
from threadpoolctl import threadpool_limits

from surrogates import (
    GPSurrogate,
    SurrogateQualityWarning,
    coverage,
    cross_validate,
    kfold_predictions,
    loo_predictions,
    q2,
)
from tests.surrogates.conftest import ISHIGAMI_PROBLEM, ishigami, lhs


def _refit_without(model, held_out):
    """Brute force: a zero-mean GP with the fitted kernel (fixed) on the other points,
    same output normalisation, predicting the held-out ones (noise included)."""
    keep = np.setdiff1d(np.arange(len(model.z_train_)), held_out)
    zn = (model.z_train_ - model.z_mean_) / model.z_std_
    gpr = GaussianProcessRegressor(
        kernel=model.kernel_, optimizer=None, normalize_y=False, alpha=model.gpr_.alpha
    )
    with threadpool_limits(1, user_api="blas"):  # small solves: no thread spin-waits
        gpr.fit(model.F_train_[keep], zn[keep])
        mean, std = gpr.predict(model.F_train_[held_out], return_std=True)
    return model.z_mean_ + model.z_std_ * mean, model.z_std_ * std


@pytest.fixture(scope="module")
def noisy_gp():
    """Ishigami + N(0, 0.5²) noise on 80 points: a GP with a real noise level (its
    Q² is not the point here, the quality warning is silenced)."""
    X = lhs(ISHIGAMI_PROBLEM, 80, seed=5)
    y = ishigami(X) + 0.5 * np.random.default_rng(5).standard_normal(80)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SurrogateQualityWarning)
        return GPSurrogate(ISHIGAMI_PROBLEM, n_restarts=1).fit(X, y)


@pytest.mark.parametrize("which", ["deterministic", "noisy"])
def test_closed_form_loo_equals_brute_force_refits(which, ishigami_gp, noisy_gp):
    """R&W (2006) eq. 5.12: μ₋ᵢ = yᵢ − [K⁻¹y]ᵢ/[K⁻¹]ᵢᵢ, σ²₋ᵢ = 1/[K⁻¹]ᵢᵢ equal n refits
    with the hyperparameters held fixed. Variances agree to the round-off of
    k − kᵀK⁻¹k, i.e. 1e-8 of the prior variance."""
    model = ishigami_gp if which == "deterministic" else noisy_gp
    mean, std = loo_predictions(model)
    idx = np.arange(0, len(mean), max(1, len(mean) // 25))  # 25 refits suffice
    brute = np.array([_refit_without(model, np.array([i])) for i in idx])[:, :, 0]
    scale = np.std(model.z_train_)
    np.testing.assert_allclose(mean[idx], brute[:, 0], rtol=0, atol=1e-7 * scale)
    prior_var = model.z_std_**2 * model.hyperparameter_values_[0]
    np.testing.assert_allclose(std[idx] ** 2, brute[:, 1] ** 2, rtol=1e-6, atol=1e-8 * prior_var)
    assert model.q2_loo_ == pytest.approx(q2(model.z_train_, mean), rel=1e-12)


def test_closed_form_kfold_equals_brute_force_refits(noisy_gp):
    """Ginsbourger & Schärer (2021) eq. 5: one fold's residuals ([K⁻¹]_BB)⁻¹[K⁻¹y]_B."""
    k, seed = 5, 3
    mean, std = kfold_predictions(noisy_gp, k=k, seed=seed)
    folds = np.array_split(np.random.default_rng(seed).permutation(len(mean)), k)
    for fold in folds:
        m, s = _refit_without(noisy_gp, fold)
        np.testing.assert_allclose(mean[fold], m, atol=1e-7 * np.std(noisy_gp.z_train_))
        np.testing.assert_allclose(std[fold], s, rtol=1e-6)


def test_held_out_95_percent_interval_covers_90_to_99_percent_under_known_noise():
    """f = sin 2πx1 + 2x2² + ε, ε ~ N(0, 0.2²): on 2000 fresh noisy points the
    predictive 95 % interval (noise included) should cover ≈ 95 %; the fitted noise
    std should recover 0.2."""
    problem = {"names": ["x1", "x2"], "bounds": [[0, 1], [0, 1]]}
    rng = np.random.default_rng(11)

    def noisy(X):
        return (np.sin(2 * np.pi * X["x1"]) + 2 * X["x2"] ** 2).to_numpy() + 0.2 * (
            rng.standard_normal(len(X))
        )

    X = lhs(problem, 120, seed=11)
    model = GPSurrogate(problem, n_restarts=1).fit(X, noisy(X))
    Xt = lhs(problem, 2000, seed=12)
    cov = coverage(model, Xt, noisy(Xt))
    assert 0.90 <= cov <= 0.99
    assert model.hyperparameters_["noise_std_z"] == pytest.approx(0.2, rel=0.25)
    assert 0.90 <= model.coverage_loo_ <= 0.99


def test_cross_validate_reports_both_schemes(noisy_gp):
    out = cross_validate(noisy_gp, k=5)
    assert set(out) == {f"{m}_{s}" for m in ("q2", "rmse", "coverage") for s in ("loo", "kfold")}
    assert out["q2_loo"] == pytest.approx(noisy_gp.q2_loo_)
    # fewer training points per fold: K-fold is the more pessimistic
    assert out["q2_kfold"] <= out["q2_loo"] + 1e-12


def test_kfold_k_out_of_range_is_refused(noisy_gp):
    with pytest.raises(ValueError, match=r"k = 1 is not allowed: 2 <= k <= n = 80"):
        kfold_predictions(noisy_gp, k=1)
