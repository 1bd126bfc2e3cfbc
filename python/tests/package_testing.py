"""Helpers of the Python package's tests (python/tests): the installed ``quadload`` package
(scripts/setup.sh builds it with maturin and installs it into .venv), the window plan of
scripts/test.sh (``target/plan-window/reference.csv`` and its corridor, or
QUADLOAD_REFERENCE), the ``quadload`` binary (``target/release/quadload`` or QUADLOAD_EXE)
whose outputs the package's must equal, and tiny sweep files."""
import os
import sys
from pathlib import Path

import pytest

sys.dont_write_bytecode = True

REPO = Path(__file__).resolve().parents[2]


def quadload_exe() -> str:
    env = os.environ.get("QUADLOAD_EXE")
    exe = Path(env) if env else REPO / "target" / "release" / "quadload"
    if not exe.is_file():
        pytest.fail(f"{exe} does not exist: run `cargo build --release --workspace` (or set "
                    "QUADLOAD_EXE)", pytrace=False)
    return str(exe)


def reference_csv() -> Path:
    env = os.environ.get("QUADLOAD_REFERENCE")
    path = Path(env) if env else REPO / "target" / "plan-window" / "reference.csv"
    if not path.is_file():
        pytest.fail(f"{path} does not exist: run `quadload plan scenarios/window.toml --out "
                    "target/plan-window` (scripts/test.sh does)", pytrace=False)
    return path


def write_sweep(folder: Path, name: str, body: str, f_min: float = 0.0) -> Path:
    """A sweep file over the window plan (its scenario with ``F_min = f_min``: with 1 N a
    rotor limit factor of 0.1 gives F_max < F_min, which the controller refuses, so such
    runs are failed rows with the FMU's message)."""
    window = (REPO / "scenarios" / "window.toml").read_text()
    assert "F_min = 0.0" in window
    scenario = folder / f"{name}_scenario.toml"
    scenario.write_text(window.replace("F_min = 0.0", f"F_min = {f_min!r}"))
    path = folder / f"{name}.toml"
    path.write_text(f'scenario = "{scenario}"\nreference = "{reference_csv()}"\n{body}')
    return path
