"""Study files: what is accepted, and every refusal naming file, key and reason."""

from __future__ import annotations

from pathlib import Path

import pytest

from studies import StudyError, load_study, parse_study

STUDIES = Path(__file__).resolve().parents[2] / "studies"

VALID = """
[study]
name = "demo"
sampler = "lhs"
samples = 16
seed = 7
[parameters]
speed_kmh = { low = 60, high = 160 }
"slab.support_stiffness" = { low = 3e6, high = 15e6, scale = "log" }
direction = { levels = ["FST->MRT", "MRT->FST"] }
[fixed]
"irregularity.seed" = 0
"""


def test_valid_file_gives_the_contract_problem():
    d = parse_study(VALID, source="demo.toml")
    assert d.problem() == {
        "names": ["speed_kmh", "slab.support_stiffness", "direction"],
        "bounds": [[60.0, 160.0], [3e6, 15e6], None],
        "levels": {"direction": ["FST->MRT", "MRT->FST"]},
        "scale": {"speed_kmh": "linear", "slab.support_stiffness": "log"},
    }
    assert d.fixed == {"irregularity.seed": 0}
    assert d.base_scenario().irregularity.seed == 0


def test_definition_round_trips_through_toml():
    d = parse_study(VALID)
    assert parse_study(d.to_toml()) == d
    e = d.with_(block=8, model="tests.studies.fake_model:evaluate")
    assert parse_study(e.to_toml()) == e


def test_unquoted_dotted_keys_mean_the_same_paths():
    text = VALID.replace('"slab.support_stiffness"', "slab.support_stiffness").replace(
        '"irregularity.seed"', "irregularity.seed"
    )
    assert parse_study(text) == parse_study(VALID)


def test_integer_field_becomes_an_integer_parameter():
    text = VALID.replace(
        "speed_kmh = { low = 60, high = 160 }", '"slab.n_elastic_modes" = { low = 2, high = 10 }'
    )
    p = parse_study(text).parameters[0]
    assert p.integer and (p.low, p.high) == (2, 10)


def test_factorial_counts_its_grid():
    text = """
    [study]
    name = "grid"
    sampler = "factorial"
    seed = 0
    [parameters]
    speed_kmh = { low = 80, high = 160, points = 3 }
    direction = { levels = ["FST->MRT", "MRT->FST"] }
    """
    assert parse_study(text).samples == 6


@pytest.mark.parametrize("name", ["paper_baseline", "tts_doe"])
def test_shipped_studies_are_valid(name):
    d = load_study(STUDIES / f"{name}.toml")
    assert d.name == name


def test_tts_doe_is_the_issue_design():
    d = load_study(STUDIES / "tts_doe.toml")
    assert (d.sampler, d.samples) == ("lhs", 128)
    assert d.problem()["bounds"][:2] == [[60.0, 160.0], [3e6, 15e6]]
    assert d.problem()["levels"] == {"direction": ["FST->MRT", "MRT->FST"]}


def _edit(old: str, new: str) -> str:
    assert old in VALID
    return VALID.replace(old, new)


SPEED = "speed_kmh = { low = 60, high = 160 }"
STIFF = '"slab.support_stiffness" = { low = 3e6, high = 15e6, scale = "log" }'
DIRECTION = 'direction = { levels = ["FST->MRT", "MRT->FST"] }'

# (case, study text, key named in the error, words the reason must contain)
INVALID = [
    (
        "unknown field",
        _edit(SPEED, "speed_kph = { low = 60, high = 160 }"),
        "parameters.speed_kph",
        "unknown scenario field",
    ),
    (
        "unknown nested field",
        _edit(STIFF, '"slab.stiffness" = { low = 3e6, high = 15e6 }'),
        'parameters."slab.stiffness"',
        "unknown scenario field",
    ),
    (
        "low >= high",
        _edit(SPEED, "speed_kmh = { low = 160, high = 60 }"),
        "parameters.speed_kmh",
        "low = 160 must be < high = 60",
    ),
    (
        "low == high",
        _edit(SPEED, "speed_kmh = { low = 60, high = 60 }"),
        "parameters.speed_kmh",
        "must be <",
    ),
    (
        "bad level",
        _edit(DIRECTION, 'direction = { levels = ["FST->MRT", "sideways"] }'),
        "parameters.direction.levels[1]",
        "'sideways'",
    ),
    (
        "repeated level",
        _edit(DIRECTION, 'direction = { levels = ["FST->MRT", "FST->MRT"] }'),
        "parameters.direction.levels[1]",
        "listed twice",
    ),
    (
        "empty levels",
        _edit(DIRECTION, "direction = { levels = [] }"),
        "parameters.direction.levels",
        "non-empty",
    ),
    (
        "level of wrong type",
        _edit(SPEED, 'speed_kmh = { levels = ["fast"] }'),
        "parameters.speed_kmh.levels[0]",
        "a number",
    ),
    (
        "range on a string field",
        _edit(DIRECTION, "direction = { low = 0, high = 1 }"),
        "parameters.direction.low",
        "a string",
    ),
    (
        "bound of wrong type",
        _edit(SPEED, 'speed_kmh = { low = "slow", high = 160 }'),
        "parameters.speed_kmh.low",
        "a finite number",
    ),
    (
        "bound outside what the scenario allows",
        _edit(SPEED, "speed_kmh = { low = 60, high = 600 }"),
        "parameters.speed_kmh.high",
        "0 < speed_kmh <= 500",
    ),
    (
        "log scale from zero",
        _edit(STIFF, '"slab.support_stiffness" = { low = 0, high = 1e7, scale = "log" }'),
        'parameters."slab.support_stiffness".low',
        "low > 0",
    ),
    (
        "unknown scale",
        _edit(STIFF, '"slab.support_stiffness" = { low = 3e6, high = 15e6, scale = "ln" }'),
        'parameters."slab.support_stiffness".scale',
        "'ln'",
    ),
    (
        "unknown key in a parameter",
        _edit(SPEED, "speed_kmh = { low = 60, high = 160, step = 5 }"),
        "parameters.speed_kmh.step",
        "unknown key",
    ),
    (
        "missing high",
        _edit(SPEED, "speed_kmh = { low = 60 }"),
        "parameters.speed_kmh.high",
        "missing",
    ),
    (
        "points without factorial",
        _edit(SPEED, "speed_kmh = { low = 60, high = 160, points = 3 }"),
        "parameters.speed_kmh.points",
        "factorial",
    ),
    (
        "fractional bound of an integer field",
        _edit(SPEED, '"rail.n_modes" = { low = 1.5, high = 9 }'),
        'parameters."rail.n_modes".low',
        "an integer",
    ),
    (
        "unknown fixed field",
        _edit('"irregularity.seed" = 0', '"irregularity.sead" = 0'),
        'fixed."irregularity.sead"',
        "unknown scenario field",
    ),
    (
        "fixed value of wrong type",
        _edit('"irregularity.seed" = 0', '"slab.length" = "long"'),
        'fixed."slab.length"',
        "a number",
    ),
    (
        "fixed value the scenario refuses",
        _edit('"irregularity.seed" = 0', '"fastener.seat" = "glued"'),
        'fixed."fastener.seat"',
        "'linear' or 'preloaded'",
    ),
    (
        "both varied and fixed",
        _edit('"irregularity.seed" = 0', "speed_kmh = 100"),
        "parameters.speed_kmh",
        "both a parameter and in [fixed]",
    ),
    (
        "unknown sampler",
        _edit('sampler = "lhs"', 'sampler = "grid"'),
        "study.sampler",
        "not one of",
    ),
    (
        "samples not a positive integer",
        _edit("samples = 16", "samples = 0"),
        "study.samples",
        "integer >= 1",
    ),
    (
        "samples of wrong type",
        _edit("samples = 16", 'samples = "many"'),
        "study.samples",
        "integer >= 1",
    ),
    ("missing seed", _edit("seed = 7\n", ""), "study.seed", "missing"),
    ("negative seed", _edit("seed = 7", "seed = -1"), "study.seed", "integer >= 0"),
    ("unsafe name", _edit('name = "demo"', 'name = "../demo"'), "study.name", "letters"),
    (
        "bad model spec",
        _edit("seed = 7", 'seed = 7\nmodel = "fake_model.evaluate"'),
        "study.model",
        "package.module:function",
    ),
    (
        "block with sobol",
        _edit('sampler = "lhs"', 'sampler = "sobol"\nblock = 4'),
        "study.block",
        "only the lhs sampler",
    ),
    (
        "unknown study key",
        _edit("seed = 7", "seed = 7\nrepeats = 2"),
        "study.repeats",
        "unknown key",
    ),
    ("unknown table", VALID + "\n[outputs]\nx = 1\n", "outputs", "unknown table"),
    ("not TOML", VALID + "\n[[[", "-", "not valid TOML"),
]


@pytest.mark.parametrize(("case", "text", "key", "reason"), INVALID, ids=[c[0] for c in INVALID])
def test_invalid_file_is_refused_naming_file_key_reason(tmp_path, case, text, key, reason):
    path = tmp_path / "bad_study.toml"
    path.write_text(text)
    with pytest.raises(StudyError) as info:
        load_study(path)
    err = info.value
    assert (err.file, err.key) == (str(path), key), case
    assert reason in err.reason, err.reason
    assert str(err).startswith(f"{path}: {key}: ")


def test_factorial_samples_must_match_the_grid():
    text = """
    [study]
    name = "grid"
    sampler = "factorial"
    samples = 5
    seed = 0
    [parameters]
    direction = { levels = ["FST->MRT", "MRT->FST"] }
    """
    with pytest.raises(StudyError, match=r"study.samples: = 5, but the factorial grid has 2"):
        parse_study(text)


def test_missing_file_is_refused(tmp_path):
    with pytest.raises(StudyError, match="cannot read"):
        load_study(tmp_path / "nope.toml")
