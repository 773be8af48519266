"""Shared fixtures: the workspace's examples and the grasp CLI the results are checked against.

The CLI is $GRASP_BIN when set, else target/release/grasp of this workspace (built with
`cargo build --release` when it is missing).
"""

import functools
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
BAD_SPECS = ROOT / "tests" / "bad_specs"


@functools.cache
def _binary() -> Path:
    given = os.environ.get("GRASP_BIN")
    if given:
        return Path(given)
    path = ROOT / "target" / "release" / "grasp"
    if not path.exists():
        subprocess.run(["cargo", "build", "--release", "--bin", "grasp"], cwd=ROOT, check=True)
    return path


@pytest.fixture
def cli():
    """cli(*args) -> (exit status, stdout, stderr) of the grasp binary."""
    binary = _binary()

    def run(*args):
        p = subprocess.run([str(binary), *map(str, args)], capture_output=True, text=True)
        return p.returncode, p.stdout, p.stderr

    return run


@pytest.fixture
def cli_json(cli):
    """cli_json(*args) -> (exit status, the parsed JSON it printed)."""

    def run(*args):
        code, out, err = cli(*args, "--format", "json")
        assert out, f"no JSON from grasp {' '.join(map(str, args))}: {err}"
        return code, json.loads(out)

    return run


def padded(rows, k=None):
    """Per-contact rows of the CLI's JSON (3 or 4 values each) as an (m, k) array, NaN where a
    row is shorter: the layout of the package's arrays for a hand of mixed models."""
    k = k or max(len(r) for r in rows)
    return np.array([list(r) + [np.nan] * (k - len(r)) for r in rows], dtype=float)
