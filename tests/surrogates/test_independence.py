"""surrogates is generic: it never imports vtts or studies."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[2] / "surrogates"


def test_importing_surrogates_loads_neither_vtts_nor_studies():
    code = (
        "import sys, surrogates, surrogates.plots; "
        "bad = sorted(m for m in sys.modules if m.split('.')[0] in ('vtts', 'studies')); "
        "print(bad); sys.exit(1 if bad else 0)"
    )
    run = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=PACKAGE.parent
    )
    assert run.returncode == 0, run.stdout + run.stderr


def test_no_module_of_surrogates_names_vtts_or_studies_in_an_import():
    for path in PACKAGE.glob("*.py"):
        for line in path.read_text().splitlines():
            words = line.split()
            if words[:1] in (["import"], ["from"]) and len(words) > 1:
                assert words[1].split(".")[0] not in ("vtts", "studies"), (path.name, line)
    assert any(PACKAGE.glob("*.py"))
