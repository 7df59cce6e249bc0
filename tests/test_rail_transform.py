"""The DST coupling equals the dense mode-shape products it replaces."""

import numpy as np
import pytest

from vtts.rail import rail_mode_shapes
from vtts.rail_transform import fasteners_to_modal, modal_to_fasteners


@pytest.mark.parametrize("n_modes", [37, 60, 61, 100, 119])
def test_dst_coupling_equals_dense_phi(n_modes):
    N, a, mr = 60, 0.6, 60.64
    L = N * a
    s = (np.arange(N) + 0.5) * a
    Phi = rail_mode_shapes(s, L, mr, n_modes)
    amp = np.sqrt(2 / (mr * L))
    rng = np.random.default_rng(1)
    q, F = rng.normal(size=n_modes), rng.normal(size=N)
    z = np.zeros(N)
    modal_to_fasteners(q, amp, np.zeros(N), z)
    g = np.zeros(n_modes)
    fasteners_to_modal(F, amp, g)
    np.testing.assert_allclose(z, Phi @ q, rtol=1e-11, atol=1e-13 * np.abs(Phi @ q).max())
    np.testing.assert_allclose(g, Phi.T @ F, rtol=1e-11, atol=1e-13 * np.abs(Phi.T @ F).max())
