#!/usr/bin/env bash
# Create ./.venv with the project and its test/cluster extras installed (idempotent).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
    "$PY" -m venv .venv
fi
.venv/bin/python -m pip install -q --upgrade pip >/dev/null
.venv/bin/python -m pip install -q -e ".[test]"
# gmsh's wheel needs system GL/X libraries; install them only if gmsh cannot start.
if ! .venv/bin/python -c "import gmsh; gmsh.initialize(); gmsh.finalize()" >/dev/null 2>&1; then
    if command -v apt-get >/dev/null 2>&1; then
        apt-get update -qq && apt-get install -y -qq libglu1-mesa libxft2 libxcursor1 \
            libxinerama1 libgl1 libfontconfig1 libgomp1 >/dev/null
    fi
fi
