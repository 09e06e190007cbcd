#!/bin/sh
# SciPy SLSQP on the Hock-Schittkowski problems (scripts/slsqp_hs.py), in a
# virtual environment of its own; run by no test and no CI job.
set -e
dir=${SLSQP_VENV:-target/slsqp-venv}
[ -x "$dir/bin/python" ] || python3 -m venv "$dir"
"$dir/bin/pip" install --quiet scipy
exec "$dir/bin/python" "$(dirname "$0")/slsqp_hs.py"
