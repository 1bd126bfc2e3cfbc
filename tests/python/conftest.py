"""Fixtures for the QuadLoadPlant FMU conformance and physics tests, for the QuadrotorPlant FMU
(the plain quadrotor, no load) tests, and for the controller FMUs (LqrTracker.fmu,
MpcTracker.fmu) tests.

The FMU is taken from the folder in the environment variable QUADLOAD_FMU_DIR, by default
``<repo>/target/fmus/``.  A missing FMU is a test failure (not a skip): build it first.
"""
import os
import sys
from pathlib import Path

import pytest

# Keep the repository clean: no __pycache__ for the test module.
sys.dont_write_bytecode = True

REPO = Path(__file__).resolve().parents[2]
PLANT_FMU_NAME = "QuadLoadPlant.fmu"


def fmu_dir() -> Path:
    env = os.environ.get("QUADLOAD_FMU_DIR")
    return Path(env).expanduser().resolve() if env else REPO / "target" / "fmus"


@pytest.fixture(scope="session")
def plant_fmu() -> Path:
    """Path of QuadLoadPlant.fmu (fails the test if it has not been built)."""
    path = fmu_dir() / PLANT_FMU_NAME
    if not path.is_file():
        pytest.fail(
            f"{path} does not exist. Build the FMUs first: run `scripts/test.sh`, or "
            f"`cargo build --release --workspace && target/release/quadload fmu --out target/fmus` "
            f"(or point QUADLOAD_FMU_DIR at the folder holding {PLANT_FMU_NAME}).",
            pytrace=False,
        )
    return path


@pytest.fixture(scope="session")
def plant_model_description(plant_fmu):
    from fmpy import read_model_description

    return read_model_description(str(plant_fmu), validate=False)


@pytest.fixture(scope="session")
def plant_unzipdir(plant_fmu, tmp_path_factory) -> str:
    """The FMU extracted once (outside the repository) for all simulations of the session."""
    from fmpy import extract

    target = tmp_path_factory.mktemp("QuadLoadPlant_unzipped")
    return extract(str(plant_fmu), unzipdir=str(target))


@pytest.fixture(scope="session")
def venv_bin() -> Path:
    """bin/ folder of the Python venv holding fmpy and fmu-manipulation-toolbox."""
    for candidate in (REPO / ".venv" / "bin", Path(sys.executable).parent):
        if (candidate / "fmutool").is_file():
            return candidate
    pytest.fail(
        "fmutool (fmu-manipulation-toolbox) not found in <repo>/.venv/bin nor next to "
        f"{sys.executable}: run `scripts/setup.sh`.",
        pytrace=False,
    )


@pytest.fixture(scope="session")
def fmutool_exe(venv_bin) -> str:
    exe = venv_bin / "fmutool"
    assert os.access(exe, os.X_OK), f"{exe} is not executable"
    return str(exe)


# --------------------------------------------------------------------------------------------
# QuadrotorPlant.fmu (the plain quadrotor): same folder, same "missing = failure" rule
# --------------------------------------------------------------------------------------------
QUADROTOR_FMU_NAME = "QuadrotorPlant.fmu"


@pytest.fixture(scope="session")
def quadrotor_fmu() -> Path:
    """Path of QuadrotorPlant.fmu (fails the test if it has not been built)."""
    path = fmu_dir() / QUADROTOR_FMU_NAME
    if not path.is_file():
        pytest.fail(
            f"{path} does not exist. Build the FMUs first: run `scripts/test.sh`, or "
            f"`cargo build --release --workspace && target/release/quadload fmu --out target/fmus` "
            f"(or point QUADLOAD_FMU_DIR at the folder holding {QUADROTOR_FMU_NAME}).",
            pytrace=False,
        )
    return path


@pytest.fixture(scope="session")
def quadrotor_model_description(quadrotor_fmu):
    from fmpy import read_model_description

    return read_model_description(str(quadrotor_fmu), validate=False)


@pytest.fixture(scope="session")
def quadrotor_unzipdir(quadrotor_fmu, tmp_path_factory) -> str:
    """The FMU extracted once (outside the repository) for all simulations of the session."""
    from fmpy import extract

    target = tmp_path_factory.mktemp("QuadrotorPlant_unzipped")
    return extract(str(quadrotor_fmu), unzipdir=str(target))


# --------------------------------------------------------------------------------------------
# Controller FMUs (LqrTracker.fmu, MpcTracker.fmu): same folder, same "missing = failure" rule
# --------------------------------------------------------------------------------------------
CONTROLLER_NAMES = ("LqrTracker", "MpcTracker")


def _built_controller_fmu(name: str) -> Path:
    path = fmu_dir() / f"{name}.fmu"
    if not path.is_file():
        pytest.fail(
            f"{path} does not exist. Build the FMUs first: run `scripts/test.sh`, or "
            f"`cargo build --release --workspace && target/release/quadload plan scenarios/window.toml "
            f"--out target/plan-window --quiet && target/release/quadload fmu --out target/fmus "
            f"--reference target/plan-window/reference.csv` (or point QUADLOAD_FMU_DIR at the folder "
            f"holding {name}.fmu).",
            pytrace=False,
        )
    return path


@pytest.fixture(scope="session")
def controller_fmus() -> dict:
    """{"LqrTracker": path, "MpcTracker": path} (fails the test if one has not been built)."""
    return {name: _built_controller_fmu(name) for name in CONTROLLER_NAMES}


@pytest.fixture(scope="session")
def controller_model_descriptions(controller_fmus) -> dict:
    from fmpy import read_model_description

    return {name: read_model_description(str(path), validate=False) for name, path in controller_fmus.items()}


@pytest.fixture(scope="session")
def controller_unzipdirs(controller_fmus, tmp_path_factory) -> dict:
    """Each controller FMU extracted once (outside the repository) for the whole session."""
    from fmpy import extract

    return {name: extract(str(path), unzipdir=str(tmp_path_factory.mktemp(f"{name}_unzipped")))
            for name, path in controller_fmus.items()}


def pytest_report_header(config):
    lines = []
    for name in (PLANT_FMU_NAME, QUADROTOR_FMU_NAME):
        path = fmu_dir() / name
        lines.append(f"quadload FMU: {path} ({'found' if path.is_file() else 'MISSING'})")
    return lines
