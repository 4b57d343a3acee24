#!/usr/bin/env bash
# The Python package's CI step (docs/python.md): build the wheel, install it with Mitsuba in
# a fresh virtual environment and run the pytest suite. Called from .ci/run; run from the
# repository root. Needs python3 (>= 3.9) with venv, network access to PyPI, and Debian's
# libllvm19 for Mitsuba's llvm_ad_rgb variant (installed here when missing and run as root).
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)

if [ ! -e /usr/lib/x86_64-linux-gnu/libLLVM-19.so ] && [ "$(id -u)" = 0 ]; then
    apt-get install -y libllvm19 >/dev/null
fi
export DRJIT_LIBLLVM_PATH=${DRJIT_LIBLLVM_PATH:-/usr/lib/x86_64-linux-gnu/libLLVM-19.so}

# The CLI the round-trip tests compare against (already built by `cargo test --workspace`).
cargo build --quiet -p fiberlut-bake --bin fiberlut
export FIBERLUT_CLI=${FIBERLUT_CLI:-$PWD/target/debug/fiberlut}

venv=$(mktemp -d)/venv
python3 -m venv "$venv"
"$venv/bin/pip" install --quiet --upgrade pip maturin
"$venv/bin/maturin" build --release --quiet -m python/Cargo.toml --out "$venv/../wheels"
"$venv/bin/pip" install --quiet "$venv"/../wheels/fiberlut-*.whl mitsuba pytest numpy
"$venv/bin/python" -m pytest -q python/tests
echo "python: wheel, install and tests in $(( $(date +%s) - start )) s"
