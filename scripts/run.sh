#!/usr/bin/env bash
# The README's main job, end to end: set up ./.venv, run the tts_doe study
# (resumable: a rerun computes only what is missing), fit the surrogates and
# Sobol' indices, and write the report. Extra args go to `vtts study run`.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
STUDY=${STUDY:-studies/tts_doe.toml}
NAME=$(.venv/bin/python -c 'import sys, tomllib; print(tomllib.load(open(sys.argv[1], "rb"))["study"]["name"])' "$STUDY")
status=0
.venv/bin/vtts study run "$STUDY" --n-jobs "${N_JOBS:-2}" --analyse "$@" || status=$?
REPORT="results/$NAME/report/index.html"
if [ -f "$REPORT" ]; then
    echo "report: $PWD/$REPORT (markdown: $PWD/results/$NAME/report/report.md)"
else
    echo "run.sh: no report was written (exit status $status); see the messages above" >&2
fi
# 1 = some samples failed (they are listed in the report); other codes are errors
exit "$status"
