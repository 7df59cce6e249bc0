"""Small study files for the runner tests, all on the fake models."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]

STUDY = """
[study]
name = "{name}"
sampler = "{sampler}"
samples = {samples}
seed = 5
model = "tests.studies.fake_model:{model}"
{extra}
[parameters]
speed_kmh = {{ low = 60, high = 160 }}
"slab.support_stiffness" = {{ low = 3e6, high = 15e6, scale = "log" }}
direction = {{ levels = ["FST->MRT", "MRT->FST"] }}
"""


@pytest.fixture
def make_study(tmp_path):
    """``make_study(samples=.., model=.., sampler=.., extra=..) -> path`` of a study file."""

    def make(samples=12, model="evaluate", sampler="lhs", extra="", name="fake"):
        path = tmp_path / f"{name}.toml"
        text = STUDY.format(name=name, sampler=sampler, samples=samples, model=model, extra=extra)
        path.write_text(text)
        return path

    return make


def comparable(table):
    """The table without the fields that legitimately differ between two runs:
    wall time, and the code version (other work may be committed in between)."""
    return table.drop(columns=["wall_time_s", "code_version"])
