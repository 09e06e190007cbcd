#!/usr/bin/env bash
# Builds the Python wheel of flapopt, installs it in a fresh virtual
# environment (no Rust toolchain needed there) and runs the pytest suite
# of python/tests against it. Exits non-zero on any failure.
#
# Everything it creates stays in python/.build/ (gitignored): the build
# venv (maturin), the wheel, and the test venv (recreated every run).
# CARGO_TARGET_DIR is honoured (the repository's target/ by default, so the
# Rust dependencies are shared with `cargo build`).
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/python/.build"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$root/target}"
mkdir -p "$build"

# The binary the tests compare against, from the same tree.
cargo build --release --quiet --manifest-path "$root/Cargo.toml" --bin flapopt

if [ ! -x "$build/tools/bin/maturin" ]; then
    python3 -m venv "$build/tools"
    "$build/tools/bin/pip" install --quiet --upgrade pip
    "$build/tools/bin/pip" install --quiet maturin
fi
rm -rf "$build/wheels"
"$build/tools/bin/maturin" build --release --quiet \
    --manifest-path "$root/python/Cargo.toml" --out "$build/wheels"

rm -rf "$build/test-venv"
python3 -m venv "$build/test-venv"
"$build/test-venv/bin/pip" install --quiet --upgrade pip
"$build/test-venv/bin/pip" install --quiet pytest numpy "$build"/wheels/flapopt-*.whl

# The quick-start example, as a user runs it: with matplotlib where it can be
# installed (its plots), without it otherwise (the example says so and skips them).
if "$build/test-venv/bin/pip" install --quiet matplotlib; then
    echo "quick start: with matplotlib"
else
    echo "quick start: matplotlib could not be installed; the example skips its plots"
fi
(cd "$build" && "$build/test-venv/bin/python" "$root/examples/python/quickstart.py" --out "$build/quickstart")

# Run from outside the source tree, so `import flapopt` is the installed wheel.
cd "$build"
FLAPOPT_BIN="$CARGO_TARGET_DIR/release/flapopt" \
    "$build/test-venv/bin/python" -m pytest -q "$root/python/tests" "$@"
