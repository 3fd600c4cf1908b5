"""Shared fixtures: the repository's root, the rodcarry binary and the
shipped model (the ctest entry sets PYTHONPATH and RODCARRY_CLI)."""
import json
import os
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
HOMOGENEOUS = os.path.join(ROOT, "assets", "models", "homogeneous")


def cli_path():
    return os.environ.get("RODCARRY_CLI", os.path.join(ROOT, "build", "app", "rodcarry"))


def run_cli(*args, timeout=300):
    """`rodcarry ARGS` with a deadline; returns the completed process."""
    return subprocess.run([cli_path(), *args], capture_output=True, text=True, timeout=timeout,
                          check=False)


def cli_json(*args, timeout=300):
    p = run_cli(*args, "--json", timeout=timeout)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)


@pytest.fixture(scope="session")
def cli():
    path = cli_path()
    if not os.access(path, os.X_OK):
        pytest.fail(f"the rodcarry binary {path} is not built (set RODCARRY_CLI)")
    return path


@pytest.fixture(scope="session")
def homogeneous():
    import rodcarry
    return rodcarry.load_model(HOMOGENEOUS)
