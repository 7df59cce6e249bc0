"""The report page renders in a real headless browser (Debian's chromium).

CI installs it with ``scripts/install_chromium.sh``; without it the test is skipped
with that instruction.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

CHROMIUM = shutil.which("chromium") or (
    "/usr/bin/chromium" if Path("/usr/bin/chromium").exists() else None
)
FLAGS = [
    "--headless",
    "--no-sandbox",  # CI runs as root
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--hide-scrollbars",
]


def screenshot(page: Path, out: Path, tmp: Path, size=(1280, 6000)) -> np.ndarray:
    """RGB array (h, w, 3) in [0, 1] of ``page`` rendered by chromium."""
    from matplotlib.image import imread

    cmd = [
        CHROMIUM,
        *FLAGS,
        f"--user-data-dir={tmp / 'chromium-profile'}",
        f"--screenshot={out}",
        f"--window-size={size[0]},{size[1]}",
        page.resolve().as_uri(),
    ]
    subprocess.run(cmd, check=True, capture_output=True, timeout=120)
    return imread(out)[:, :, :3]


@pytest.mark.skipif(
    CHROMIUM is None,
    reason="chromium is not installed: run scripts/install_chromium.sh (CI does, before the tests)",
)
def test_report_renders_in_headless_chromium_and_is_not_blank(built, tmp_path):
    report, _ = built
    img = screenshot(report.html, tmp_path / "page.png", tmp_path)
    assert img.shape == (6000, 1280, 3)
    ink = (img < 0.9).any(axis=2)  # anything not (nearly) white: text, rules, figures
    assert ink.mean() > 0.03, f"page looks blank: {ink.mean():.2%} ink"
    rows = np.flatnonzero(ink.any(axis=1))
    assert rows.max() - rows.min() > 5000, "content covers the whole screenshot height"
    # colour comes only from the embedded figures (text is black on white): images decoded
    rgb_spread = img.max(axis=2) - img.min(axis=2)
    assert (rgb_spread > 0.3).mean() > 0.01, "no figure pixels: the embedded PNGs did not render"
