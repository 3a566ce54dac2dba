"""Shared pytest fixtures: the FMUs in dist/ (built by `make fmus`)."""

import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DIST = ROOT / "dist"
sys.path.insert(0, str(Path(__file__).resolve().parent))


def _fmu(name: str) -> str:
    path = DIST / f"{name}.fmu"
    if not path.exists():
        pytest.fail(f"{path} is missing: run `make fmus` (cargo run --release -p packaging) first")
    return str(path)


@pytest.fixture(scope="session")
def plant_fmu() -> str:
    return _fmu("FlexibleSpaceRobot")


@pytest.fixture(scope="session")
def controller_fmu() -> str:
    return _fmu("IfsmController")


@pytest.fixture(scope="session")
def plant_fmu3() -> str:
    return _fmu("fmi3/FlexibleSpaceRobot")


@pytest.fixture(scope="session")
def controller_fmu3() -> str:
    return _fmu("fmi3/IfsmController")


@pytest.fixture(autouse=True)
def _keep_working_directory():
    """Every test ends in the directory pytest started in. FMPy changes the process-wide
    working directory into an FMU's binaries/ folder while it loads the shared object
    (fmpy/fmi1.py, FMU.__init__), so FMUs loaded from several threads at once (the
    64-thread tests of test_robustness.py) can leave the process in an extracted FMU's
    folder, which is deleted afterwards; later tests would fail in os.getcwd()."""
    cwd = os.getcwd()
    yield
    os.chdir(cwd)
