"""Shared fixtures of the fiberlut Python tests (docs/python.md)."""

import os
import shutil
import subprocess
import json
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
LUTS = ROOT / "luts" / "default"
TABLES = sorted(LUTS.glob("*.flut"))

# Mitsuba's LLVM variants need LLVM >= 16; Debian 12 ships libllvm19 (docs/mitsuba.md).
_LLVM = "/usr/lib/x86_64-linux-gnu/libLLVM-19.so"
if "DRJIT_LIBLLVM_PATH" not in os.environ and os.path.exists(_LLVM):
    os.environ["DRJIT_LIBLLVM_PATH"] = _LLVM


def cli_path():
    """The `fiberlut` command: $FIBERLUT_CLI, else the workspace's release or debug build,
    else PATH."""
    env = os.environ.get("FIBERLUT_CLI")
    if env:
        return env
    for p in (ROOT / "target" / "release" / "fiberlut", ROOT / "target" / "debug" / "fiberlut"):
        if p.exists():
            return str(p)
    return shutil.which("fiberlut")


@pytest.fixture(scope="session")
def cli():
    path = cli_path()
    if path is None:
        pytest.fail("the fiberlut CLI is needed (cargo build -p fiberlut-bake, or set FIBERLUT_CLI)")

    def run(*args, check=True):
        r = subprocess.run([path, *map(str, args)], capture_output=True, text=True)
        if check and r.returncode != 0:
            raise AssertionError(f"fiberlut {' '.join(map(str, args))} failed: {r.stderr}")
        return r

    def run_json(*args):
        return json.loads(run(*args, "--json").stdout)

    run.json = run_json
    return run


@pytest.fixture(scope="session")
def rng():
    return np.random.default_rng(12345)
