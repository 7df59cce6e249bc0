"""Figures are written without pyplot or a display."""

from __future__ import annotations

import numpy as np

from surrogates import sobol_convergence
from surrogates.plots import convergence_plot, parity_plot
from tests.surrogates.conftest import ISHIGAMI_PROBLEM, ISHIGAMI_S1, ISHIGAMI_ST, ishigami


def test_parity_plot_writes_a_png(ishigami_gp, tmp_path):
    fig = parity_plot(ishigami_gp, tmp_path / "parity.png", label="f")
    assert (tmp_path / "parity.png").read_bytes()[:4] == b"\x89PNG"
    assert "Q² = 0.99" in fig.axes[0].get_title()


def test_convergence_plot_writes_a_png(tmp_path):
    table = sobol_convergence(ishigami, ISHIGAMI_PROBLEM, ns=(2**6, 2**7, 2**8))
    ref = {
        n: (s1, st) for n, s1, st in zip(["x1", "x2", "x3"], ISHIGAMI_S1, ISHIGAMI_ST, strict=True)
    }
    convergence_plot(table, tmp_path / "conv.png", reference=ref)
    assert (tmp_path / "conv.png").stat().st_size > 1000
    assert np.isfinite(table.ST).all()
