"""The closed-loop SSP packages of `quadload ssp` (plant + LqrTracker, plant + MpcTracker) run by
our master (`quadload simulate X.ssp`, Jacobi) and by fmpy's `simulate_ssp`.

fmpy reads (and validates against the SSP 1.0 schema) the package unchanged; it applies
parameter values only through its `parameter_set` argument, so it gets one built from the
SSD's ParameterBindings, with each name prefixed by its component's name as fmpy's
`set_parameters` expects. Every recorded column (each connector, named component.connector)
at every time must agree to 1e-9, with one shift: fmpy labels each row with the start of
its step though it holds the state at the step's end, and records no initial row; our rows
are labelled with the time of the state they hold, the first being the initial state. So
our row k + 1 is fmpy's row k, at fmpy's time + one step.

The reference is the window plan of scripts/test.sh (target/plan-window/reference.csv, or
QUADLOAD_REFERENCE); the package is built with the plant's load mass and the controllers' thrust
limit changed from their defaults (--plant-m-L 0.088 --f-max 3.8).
"""
import os
import subprocess

import numpy as np
import pytest
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd

from conftest import REPO

TOL = 1e-9
STOP_TIME = 5.0
STEP = 0.01


def quadload_exe():
    exe = REPO / "target" / "release" / "quadload"
    if not exe.is_file():
        pytest.fail(f"{exe} does not exist: run `cargo build --release --workspace`", pytrace=False)
    return str(exe)


def reference_csv():
    env = os.environ.get("QUADLOAD_REFERENCE")
    path = REPO / "target" / "plan-window" / "reference.csv" if not env else env
    if not os.path.isfile(path):
        pytest.fail(f"{path} does not exist: run `quadload plan scenarios/window.toml --out "
                    "target/plan-window` (scripts/test.sh does)", pytrace=False)
    return str(path)


@pytest.fixture(scope="module")
def packages(tmp_path_factory):
    out = tmp_path_factory.mktemp("ssp")
    paths = {}
    for estimation in ("truth", "estimate"):
        for controller in ("lqr", "mpc"):
            folder = out / estimation
            run = subprocess.run([quadload_exe(), "ssp", "--controller", controller,
                                  "--reference", reference_csv(), "--out", str(folder),
                                  "--plant-m-L", "0.088", "--f-max", "3.8",
                                  "--estimation", estimation], capture_output=True, text=True)
            assert run.returncode == 0, run.stderr
            path = folder / f"QuadLoad{controller.capitalize()}.ssp"
            assert path.is_file()
            paths[controller, estimation] = path
    return paths


def parameter_set_of(ssd):
    """fmpy's parameter_set from the SSD's bindings: names component.variable."""
    ps = ParameterSet(name="bindings")
    for component in ssd.system.elements:
        for binding in component.parameterBindings:
            for values in binding.parameterValues:
                for p in values.parameters:
                    ps.parameters.append(Parameter(name=f"{component.name}.{p.name}", type=p.type,
                                                   value=p.value))
    return ps


def read_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
        rows = [list(map(float, line.split(","))) for line in f if line.strip()]
    return header, np.array(rows)


def ours(ssp, tmp_path, *extra):
    out = tmp_path / f"{ssp.stem}{'_'.join(extra)}.csv"
    run = subprocess.run([quadload_exe(), "simulate", str(ssp), "--stop-time", str(STOP_TIME),
                          "--step", str(STEP), "--output", str(out), *extra],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    return read_csv(out)


@pytest.mark.parametrize("estimation", ["truth", "estimate"])
@pytest.mark.parametrize("controller", ["lqr", "mpc"])
def test_master_jacobi_matches_fmpy_simulate_ssp(packages, controller, estimation, tmp_path):
    """The loop on the truth (plant + tracker, as before the estimator) and the default loop
    plant -> sensor -> estimator -> tracker alike."""
    ssp = packages[controller, estimation]
    ssd = read_ssd(str(ssp))  # validates against the SSP 1.0 schema
    names = {c.name for c in ssd.system.elements}
    if estimation == "truth":
        assert names == {"plant", "controller"}
    else:
        assert names == {"plant", "sensor", "estimator", "controller"}
    ps = parameter_set_of(ssd)
    assert {p.name: float(p.value) for p in ps.parameters}["plant.m_L"] == 0.088
    assert {p.name: float(p.value) for p in ps.parameters}["controller.F_max"] == 3.8

    ref = simulate_ssp(str(ssp), stop_time=STOP_TIME, step_size=STEP, parameter_set=ps)
    header, data = ours(ssp, tmp_path)
    assert header == list(ref.dtype.names)
    assert data.shape == (len(ref) + 1, len(header)), (data.shape, len(ref))
    # Our first row: the initial state at the start time, the plant at the reference's
    # first knot (which fmpy's rows never show).
    assert data[0, 0] == ref["time"][0]
    knots_header, knots = read_csv(reference_csv())
    for state in ("y_L", "z_L", "phi_L", "dy_L"):
        assert data[0, header.index(f"plant.{state}")] == knots[0, knots_header.index(state)]
    assert np.max(np.abs(data[0, 1:9] - ref[0].tolist()[1:9])) > 1e-6
    shifted = data[1:]
    assert np.max(np.abs(shifted[:, 0] - (ref["time"] + STEP))) < 1e-9
    for j, name in enumerate(header[1:], start=1):
        col = ref[name].astype(float)
        err = np.max(np.abs(shifted[:, j] - col))
        assert err <= TOL, f"{controller}: column {name} differs by {err}"
    # The loop actually flew: the thrust limit binds and the load moved.
    assert np.max(data[:, header.index("controller.F1")]) <= 3.8 + 1e-12
    assert np.ptp(data[:, header.index("plant.y_L")]) > 0.1


def test_parameter_values_are_applied(packages, tmp_path):
    """Without the parameter_set fmpy flies the FMUs' defaults, which differ from our run."""
    ssp = packages["lqr", "truth"]
    ref = simulate_ssp(str(ssp), stop_time=1.0, step_size=STEP)
    header, data = ours(ssp, tmp_path)
    j = header.index("plant.z_L")
    assert np.max(np.abs(data[: len(ref), j] - ref["plant.z_L"])) > 1e-6


def test_gauss_seidel_differs_from_jacobi_and_both_track(tmp_path):
    """At the FMUs' own limits (F_max 5.7 N) both modes fly the window plan to its goal; the
    SSD lists the controller's connections first, so Gauss-Seidel steps the controller first
    (no command delay) and differs from Jacobi; on the truth, as the loop of the two parts, since
Jacobi delays each part of the loop on the estimate by a step. (At F_max 3.8 N with the heavier load, as
    above, the loop loses height in both modes: that is the physics, not the master.)"""
    run = subprocess.run([quadload_exe(), "ssp", "--controller", "lqr", "--reference",
                          reference_csv(), "--out", str(tmp_path), "--estimation", "truth"],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    ssp = tmp_path / "QuadLoadLqr.ssp"
    header, jac = ours(ssp, tmp_path)
    _, gs = ours(ssp, tmp_path, "--gauss-seidel")
    assert gs.shape == jac.shape
    y, z = header.index("plant.y_L"), header.index("plant.z_L")
    y_ref, z_ref = header.index("controller.y_L_ref"), header.index("controller.z_L_ref")
    assert np.max(np.abs(gs[:, y] - jac[:, y])) > 1e-6
    for data in (jac, gs):
        err = np.hypot(data[:, y] - data[:, y_ref], data[:, z] - data[:, z_ref])
        assert err[-1] < 0.05, err[-1]
        assert np.max(err) < 0.5, np.max(err)


def test_the_package_carries_its_step_and_row_times_are_state_times(packages, tmp_path):
    """Without --step the master takes the communication step from the package (the
    controller's sample period, in a DefaultExperiment annotation), and a row's time is the
    time of the state it holds."""
    ssp = packages["mpc", "estimate"]
    out = tmp_path / "default-step.csv"
    run = subprocess.run([quadload_exe(), "simulate", str(ssp), "--stop-time", "0.5",
                          "--output", str(out)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    header, data = read_csv(out)
    assert np.allclose(np.diff(data[:, 0]), 0.01, rtol=0, atol=1e-12)
    assert data[0, 0] == 0.0 and abs(data[-1, 0] - 0.5) < 1e-9
    assert len(data) == 51
