"""Adaptive proposals: where the surrogate is least sure, or nearest a contour,
spread out by conditioning the posterior on each pick."""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
import pytest

from surrogates import GPSurrogate, propose
from tests.surrogates.conftest import ISHIGAMI_PROBLEM, ishigami, lhs


@pytest.fixture(scope="module")
def small_gp():
    X = lhs(ISHIGAMI_PROBLEM, 40, seed=8)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a deliberately poor surrogate to improve on
        return GPSurrogate(ISHIGAMI_PROBLEM, nu=np.inf, n_restarts=1).fit(X, ishigami(X)), X


def _unit(model, frame):
    return model.problem_.to_unit(frame[list(model.problem_.names)])


def test_max_std_proposals_are_uncertain_and_spread(small_gp):
    """The first pick is the most uncertain candidate; the batch of 8 keeps a
    pairwise distance of at least a fifth of the typical 8-point spacing."""
    model, _ = small_gp
    k = 8
    out = propose(model, k, n_candidates=1024, seed=0)
    assert len(out) == k and list(out.columns[:3]) == ["x1", "x2", "x3"]
    cand = model.problem_.from_uniform(np.random.default_rng(1).random((1024, 3)))
    _, std = model.predict(cand, return_std=True, latent=True)
    assert out.std_z.iloc[0] >= np.quantile(std, 0.99)
    U = _unit(model, out)
    d = np.sqrt(((U[:, None, :] - U[None, :, :]) ** 2).sum(-1))[np.triu_indices(k, 1)]
    assert d.min() > 0.2 * k ** (-1 / 3)


def test_running_the_proposals_reduces_the_largest_uncertainty(small_gp):
    """Refit (hyperparameters re-estimated) with the 16 proposals added: the largest
    posterior std on fresh points falls, and further than with 16 random points."""
    model, X = small_gp
    new = propose(model, 16, seed=0)[["x1", "x2", "x3"]]
    rand = lhs(ISHIGAMI_PROBLEM, 16, seed=99)
    test = lhs(ISHIGAMI_PROBLEM, 2000, seed=5)

    def max_std(extra):
        Xa = pd.concat([X, extra], ignore_index=True)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            m = GPSurrogate(ISHIGAMI_PROBLEM, nu=np.inf, n_restarts=1).fit(Xa, ishigami(Xa))
        return m.predict(test, return_std=True, latent=True)[1].max()

    _, before = model.predict(test, return_std=True, latent=True)
    assert max_std(new) < before.max()
    assert max_std(new) < max_std(rand)


def test_contour_proposals_sit_near_the_target_level(small_gp):
    """criterion="contour", target T: picks have small |μ − T|/σ compared with the
    candidates at large (AK-MCS U function, Echard et al. 2011)."""
    model, _ = small_gp
    target = 7.0
    out = propose(model, 6, criterion="contour", target=target, n_candidates=1024, seed=0)
    u_picks = np.abs(out.z_mean - target) / out.std_z
    cand = model.problem_.from_uniform(np.random.default_rng(2).random((1024, 3)))
    mean, std = model.predict(cand, return_std=True, latent=True)
    assert u_picks.iloc[0] <= np.quantile(np.abs(mean - target) / std, 0.01)
    assert np.median(np.abs(out.z_mean - target)) < np.median(np.abs(mean - target))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"k": 4, "criterion": "ei"}, r"criterion = 'ei' is not allowed"),
        ({"k": 4, "criterion": "contour"}, r"target = None is not allowed"),
        ({"k": 0}, r"k = 0 is not allowed"),
    ],
)
def test_bad_proposal_requests_are_refused(small_gp, kwargs, message):
    with pytest.raises(ValueError, match=message):
        propose(small_gp[0], **kwargs)
