"""The type stubs (grasp/_grasp.pyi) agree with the extension: mypy's stubtest, when mypy is
installed (`pip install mypy`)."""

import subprocess
import sys

import pytest


def test_stubs_match_the_extension():
    pytest.importorskip("mypy")
    p = subprocess.run([sys.executable, "-m", "mypy.stubtest", "grasp"], capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr
