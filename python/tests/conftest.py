"""Shared helpers: the command line binary of the same tree, and the small
numerics that keep every test fast (10 strips, 100 steps per cycle)."""

import json
import os
import subprocess
from pathlib import Path

import pytest

import flapopt

ROOT = Path(__file__).resolve().parents[2]
SMALL = {"numerics.strips": 10, "numerics.steps_per_cycle": 100}


def binary() -> str:
    path = os.environ.get("FLAPOPT_BIN", str(ROOT / "target" / "release" / "flapopt"))
    if not Path(path).exists():
        pytest.skip(f"no flapopt binary at {path} (cargo build --release)")
    return path


def cli(*args: str):
    """Run `flapopt COMMAND --set <small numerics> ARGS` (a --set in ARGS wins):
    (exit code, stdout, stderr)."""
    sets = [a for k, v in SMALL.items() for a in ("--set", f"{k}={v}")]
    command = [binary(), args[0], *sets, *args[1:]]
    out = subprocess.run(command, capture_output=True, text=True)
    return out.returncode, out.stdout, out.stderr


def cli_json(*args: str):
    code, stdout, stderr = cli(*args, "--format", "json")
    assert code == 0, stderr
    return json.loads(stdout)


def cli_error(*args: str) -> str:
    """The one-line message of a refused command (without `error: `)."""
    code, _, stderr = cli(*args)
    assert code == 2, (code, stderr)
    line = stderr.strip()
    assert line.startswith("error: ") and "\n" not in line, stderr
    return line[len("error: "):]


@pytest.fixture
def small() -> flapopt.Problem:
    p = flapopt.Problem.benchmark()
    for k, v in SMALL.items():
        p.set(k, v)
    return p
