"""Fixtures for the QuadLoadPlant FMU conformance and physics tests, for the QuadrotorPlant FMU
(the plain quadrotor, no load) tests, and for the controller FMUs (LqrTracker.fmu,
MpcTracker.fmu; the plain quadrotor's QuadrotorLqr.fmu, QuadrotorMpc.fmu) tests.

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


def built_fmu(file_name: str) -> Path:
    """The packaged FMU `file_name` in fmu_dir(); a missing one fails the test, saying how to
    build it."""
    path = fmu_dir() / file_name
    if not path.is_file():
        pytest.fail(
            f"{path} does not exist. Build the FMUs first: run `scripts/test.sh`, or "
            f"`cargo build --release --workspace && bash scripts/package-fmus.sh target/fmus` (or "
            f"point QUADLOAD_FMU_DIR at the folder holding {file_name}).",
            pytrace=False,
        )
    return path


def model_description_of(fmu: Path):
    from fmpy import read_model_description

    return read_model_description(str(fmu), validate=False)


def unzipped(fmu: Path, tmp_path_factory) -> str:
    """`fmu` extracted once (outside the repository) for all simulations of the session."""
    from fmpy import extract

    return extract(str(fmu), unzipdir=str(tmp_path_factory.mktemp(f"{fmu.stem}_unzipped")))


@pytest.fixture(scope="session")
def plant_fmu() -> Path:
    """Path of QuadLoadPlant.fmu (fails the test if it has not been built)."""
    return built_fmu(PLANT_FMU_NAME)


@pytest.fixture(scope="session")
def plant_model_description(plant_fmu):
    return model_description_of(plant_fmu)


@pytest.fixture(scope="session")
def plant_unzipdir(plant_fmu, tmp_path_factory) -> str:
    return unzipped(plant_fmu, tmp_path_factory)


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
    return built_fmu(QUADROTOR_FMU_NAME)


@pytest.fixture(scope="session")
def quadrotor_model_description(quadrotor_fmu):
    return model_description_of(quadrotor_fmu)


@pytest.fixture(scope="session")
def quadrotor_unzipdir(quadrotor_fmu, tmp_path_factory) -> str:
    return unzipped(quadrotor_fmu, tmp_path_factory)


# --------------------------------------------------------------------------------------------
# Controller FMUs (LqrTracker.fmu, MpcTracker.fmu): same folder, same "missing = failure" rule
# --------------------------------------------------------------------------------------------
CONTROLLER_NAMES = ("LqrTracker", "MpcTracker")


@pytest.fixture(scope="session")
def controller_fmus() -> dict:
    """{"LqrTracker": path, "MpcTracker": path} (fails the test if one has not been built)."""
    return {name: built_fmu(f"{name}.fmu") for name in CONTROLLER_NAMES}


@pytest.fixture(scope="session")
def controller_model_descriptions(controller_fmus) -> dict:
    return {name: model_description_of(path) for name, path in controller_fmus.items()}


@pytest.fixture(scope="session")
def controller_unzipdirs(controller_fmus, tmp_path_factory) -> dict:
    """Each controller FMU extracted once (outside the repository) for the whole session."""
    return {name: unzipped(path, tmp_path_factory) for name, path in controller_fmus.items()}


# The plain quadrotor's controllers (QuadrotorLqr.fmu, QuadrotorMpc.fmu), with the same rule.
QUADROTOR_CONTROLLER_NAMES = ("QuadrotorLqr", "QuadrotorMpc")


@pytest.fixture(scope="session")
def quadrotor_controller_fmus() -> dict:
    """{"QuadrotorLqr": path, "QuadrotorMpc": path} (fails the test if one has not been built)."""
    return {name: built_fmu(f"{name}.fmu") for name in QUADROTOR_CONTROLLER_NAMES}


@pytest.fixture(scope="session")
def quadrotor_controller_model_descriptions(quadrotor_controller_fmus) -> dict:
    return {name: model_description_of(path) for name, path in quadrotor_controller_fmus.items()}


@pytest.fixture(scope="session")
def quadrotor_controller_unzipdirs(quadrotor_controller_fmus, tmp_path_factory) -> dict:
    return {name: unzipped(path, tmp_path_factory) for name, path in quadrotor_controller_fmus.items()}


def pytest_report_header(config):
    lines = []
    for name in (PLANT_FMU_NAME, QUADROTOR_FMU_NAME):
        path = fmu_dir() / name
        lines.append(f"quadload FMU: {path} ({'found' if path.is_file() else 'MISSING'})")
    return lines
