"""``vtts study run|status|table`` through the real parser."""

from __future__ import annotations

import io

import pandas as pd
import pytest

from studies import load_results
from vtts.cli.main import main


def test_run_status_table(make_study, tmp_path, capsys):
    path = make_study(samples=8, model="failing")
    root = tmp_path / "res"
    code = main(["study", "run", str(path), "--out", str(root), "--no-progress"])
    out = capsys.readouterr().out
    table, _ = load_results(root / "fake")
    n_failed = int((table["status"] == "failed").sum())
    assert code == (1 if n_failed else 0)
    assert f"fake: done: {8 - n_failed} ok, {n_failed} failed of 8 samples" in out

    assert main(["study", "status", str(root / "fake")]) == 0
    status = capsys.readouterr().out
    assert f"ok {8 - n_failed}, failed {n_failed}, pending 0" in status

    assert main(["study", "table", str(root / "fake"), "--csv"]) == 0
    csv = pd.read_csv(io.StringIO(capsys.readouterr().out))
    assert list(csv["sample"]) == list(range(8))
    assert list(csv.columns) == list(table.columns)
    assert main(["study", "table", str(root / "fake")]) == 0
    assert "max_stress_mpa" in capsys.readouterr().out


def test_dry_run_evaluates_nothing(make_study, tmp_path, capsys):
    path = make_study(samples=8)
    assert main(["study", "run", str(path), "--out", str(tmp_path), "--dry-run"]) == 0
    assert "valid; lhs, 8 samples, 0 already stored, 8 to run" in capsys.readouterr().out
    assert not (tmp_path / "fake").exists()


def test_invalid_study_file_exits_2_naming_file_and_key(make_study, tmp_path, capsys):
    path = make_study()
    path.write_text(path.read_text().replace("low = 60, high = 160", "low = 160, high = 60"))
    assert main(["study", "run", str(path), "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}: parameters.speed_kmh: low = 160 must be < high = 60" in err


def test_status_of_a_non_study_directory_is_an_error(tmp_path, capsys):
    assert main(["study", "status", str(tmp_path)]) == 2
    assert "not a study results directory" in capsys.readouterr().err


@pytest.mark.parametrize("action", ["run", "status", "table"])
def test_every_action_has_help(action, capsys):
    with pytest.raises(SystemExit) as info:
        main(["study", action, "--help"])
    assert info.value.code == 0
    assert "usage: vtts study" in capsys.readouterr().out
