"""Fixtures of the pytest suite: it runs against the module of the build tree (ctest sets PYTHONPATH) and, where
a test compares with the command line, against the relsafe executable of the same build (RELSAFE_CLI)."""
import json
import os
import pathlib
import subprocess
import sys

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("RELSAFE_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


@pytest.fixture
def source_dir():
    return SOURCE_DIR


@pytest.fixture
def thesis_params():
    return str(SOURCE_DIR / "examples" / "params" / "thesis-4.4.yaml")


@pytest.fixture
def cli():
    """Runs the relsafe executable of this build; returns the CompletedProcess."""
    exe = os.environ.get("RELSAFE_CLI", "")
    if not exe:
        pytest.skip("the relsafe executable is not built")

    def run(*args, check=True):
        return subprocess.run([exe, *map(str, args)], capture_output=True, text=True, check=check)

    return run


@pytest.fixture
def python_exe():
    return sys.executable


def read_json(path):
    return json.loads(pathlib.Path(path).read_text())
