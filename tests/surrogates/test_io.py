"""Save/load as JSON + npz: exact round trip, tampering refused, nothing executed."""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest

from surrogates import GPSurrogate, load_surrogate, save_surrogate
from tests.surrogates.conftest import lhs

TRACK = {
    "names": ["speed_kmh", "slab.support_stiffness", "direction"],
    "bounds": [[60.0, 160.0], [3e6, 2e7], None],
    "levels": {"direction": ["FST->MRT", "MRT->FST"]},
    "scale": {"slab.support_stiffness": "log"},
}


class _Payload:
    """Unpickling this would create ``path``: proof that loading ran code."""

    def __init__(self, path):
        self.path = path

    def __reduce__(self):
        return (open, (self.path, "w"))


@pytest.fixture(scope="module")
def life_model():
    X = lhs(TRACK, 40, seed=2)
    v, k = X["speed_kmh"].to_numpy(float), X["slab.support_stiffness"].to_numpy(float)
    life = 10 ** (4.5 - 1.5 * v / 100 + 0.5 * np.log10(k / 1e7))
    life[v < 70] = np.inf  # no damaging cycle at the lowest speeds
    return GPSurrogate(TRACK, transform="log10", cap=1e4).fit(X, life), X


@pytest.fixture
def saved(life_model, tmp_path):
    model, _ = life_model
    return save_surrogate(model, tmp_path / "surrogates" / "life_days_rainflow")


def test_round_trip_gives_the_same_bits(life_model, saved):
    model, X = life_model
    json_path, npz_path = saved
    assert json_path.name == "life_days_rainflow.json" and npz_path.suffix == ".npz"
    loaded = load_surrogate(json_path)
    m0, s0 = model.predict(X, return_std=True)
    m1, s1 = loaded.predict(X, return_std=True)
    np.testing.assert_array_equal(m0, m1)
    np.testing.assert_array_equal(s0, s1)
    assert model.n_capped_ > 0  # the npz carries inf lives
    assert loaded.q2_loo_ == model.q2_loo_ and loaded.n_capped_ == model.n_capped_
    assert loaded.transform_ == model.transform_ and loaded.problem_ == model.problem_


def test_metadata_names_bounds_transform_hash_versions(saved, life_model):
    doc = json.loads(saved[0].read_text())
    assert doc["problem"]["names"] == TRACK["names"]
    assert doc["problem"]["scale"] == {"speed_kmh": "linear", "slab.support_stiffness": "log"}
    assert doc["transform"] == {"kind": "log10", "cap": 1e4}
    assert doc["training"]["sha256"] == life_model[0].data_hash_
    assert {"numpy", "scipy", "scikit-learn", "python"} <= set(doc["versions"])


def test_edited_training_data_is_refused(saved):
    json_path, npz_path = saved
    with np.load(npz_path) as data:
        X, y = data["X"], data["y"].copy()
    y[0] *= 1.01
    np.savez(npz_path, X=X, y=y)
    with pytest.raises(ValueError, match=r"refused: the training data do not match the SHA-256"):
        load_surrogate(json_path)


def test_edited_json_is_refused(saved):
    json_path, _ = saved
    doc = json.loads(json_path.read_text())
    doc["kernel"]["noise_level"] *= 2
    json_path.write_text(json.dumps(doc))
    with pytest.raises(ValueError, match=r"refused: its SHA-256 does not match its content"):
        load_surrogate(json_path)


def test_pickled_payload_in_the_npz_is_refused_and_never_executed(saved, tmp_path):
    """An npz whose y is an object array (a pickle) would run code on load with
    allow_pickle=True; it must be refused and the payload's file never created."""
    json_path, npz_path = saved
    marker = tmp_path / "executed"
    with np.load(npz_path) as data:
        X = data["X"]
    evil = np.empty(1, dtype=object)
    evil[0] = _Payload(str(marker))
    np.savez(npz_path, X=X, y=evil)
    pickle.dumps(evil[0])  # the payload is a valid pickle
    with pytest.raises(ValueError, match=r"refused: .*not plain numeric data"):
        load_surrogate(json_path)
    assert not marker.exists()


def test_extra_array_or_key_is_refused(saved):
    json_path, npz_path = saved
    with np.load(npz_path) as data:
        X, y = data["X"], data["y"]
    np.savez(npz_path, X=X, y=y, code=np.zeros(1))
    with pytest.raises(ValueError, match=r"holds \['X', 'code', 'y'\], not \['X', 'y'\]"):
        load_surrogate(json_path)
    np.savez(npz_path, X=X, y=y)
    doc = json.loads(json_path.read_text())
    doc["py/object"] = "os.system"
    json_path.write_text(json.dumps(doc))
    with pytest.raises(ValueError, match=r"refused: keys are not"):
        load_surrogate(json_path)


def test_other_library_versions_only_warn(saved):
    """A file from other library versions loads (the rebuild is checked against the
    recorded predictions) but says so."""
    from surrogates.io import _digest

    json_path, _ = saved
    doc = json.loads(json_path.read_text())
    doc["versions"]["scikit-learn"] = "0.0.1"
    doc["sha256"] = _digest(doc)
    json_path.write_text(json.dumps(doc))
    with pytest.warns(UserWarning, match=r"other library versions.*scikit-learn.*0.0.1"):
        load_surrogate(json_path)


def test_saving_an_unfitted_model_is_refused(tmp_path):
    with pytest.raises(ValueError, match=r"not fitted"):
        save_surrogate(GPSurrogate(TRACK), tmp_path / "x")
