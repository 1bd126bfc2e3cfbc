"""Our co-simulation master (`quadload simulate`) against fmpy.simulate_fmu on QuadLoadPlant.fmu.

Both run the plant with the same input table (linear segments, a hold, and a step change at a
repeated time stamp between communication points, which both turn into an extra
communication point because the plant can handle a variable step size) and the same start
values (a parameter, a Boolean parameter, an initial state); every recorded column at every
time must agree to 1e-9.

The master is run as ``target/release/quadload simulate``; set QUADLOAD_SIMULATE to another
command (e.g. a `quadload` binary of another build) to run that instead.
"""
import os
import shlex
import subprocess

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import REPO

TOL = 1e-9

# time, F1, F2: hover, a ramp, a hold, a step at t = 0.755 (between grid points), a ramp
# back, then held past the end of the table.
TABLE = [
    (0.0, 2.8449, 2.8449),
    (0.5, 3.0, 2.7),
    (0.755, 3.0, 2.7),
    (0.755, 2.0, 3.5),
    (1.5, 2.9, 2.9),
]
START_VALUES = {"m_L": 0.1, "y_L": 0.3, "rigid_rod": False}
STOP_TIME = 2.0
STEP = 0.01


def master_command():
    env = os.environ.get("QUADLOAD_SIMULATE")
    if env:
        return shlex.split(env)
    exe = REPO / "target" / "release" / "quadload"
    if not exe.is_file():
        pytest.fail(f"{exe} does not exist: run `cargo build --release --workspace`", pytrace=False)
    probe = subprocess.run([str(exe), "simulate", "--help"], capture_output=True, text=True)
    if probe.returncode != 0:
        pytest.fail(
            f"`{exe} simulate` is not available ({probe.stderr.strip()}); rebuild with "
            "`cargo build --release --workspace`, or set QUADLOAD_SIMULATE to a quadload binary",
            pytrace=False,
        )
    return [str(exe), "simulate"]


def read_result(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
        rows = [list(map(float, line.split(","))) for line in f if line.strip()]
    return header, np.array(rows)


def start_arg(name, value):
    if isinstance(value, bool):
        return f"{name}={'true' if value else 'false'}"
    return f"{name}={value!r}"


def run_master(fmu, tmp_path, extra=()):
    table = tmp_path / "input.csv"
    table.write_text(
        "time,F1,F2\n" + "".join(f"{t!r},{a!r},{b!r}\n" for t, a, b in TABLE)
    )
    out = tmp_path / "master.csv"
    cmd = master_command() + [
        str(fmu),
        "--stop-time", repr(STOP_TIME),
        "--step", repr(STEP),
        "--input", str(table),
        "--output", str(out),
    ]
    for name, value in START_VALUES.items():
        cmd += ["--start", start_arg(name, value)]
    cmd += list(extra)
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, f"{cmd} failed:\n{proc.stderr}"
    return read_result(out)


def run_fmpy(fmu, output=None):
    signals = np.array(TABLE, dtype=[("time", np.float64), ("F1", np.float64), ("F2", np.float64)])
    return simulate_fmu(
        str(fmu),
        stop_time=STOP_TIME,
        output_interval=STEP,
        start_values=dict(START_VALUES),
        input=signals,
        output=output,
    )


def assert_same(header, ours, ref):
    names = list(ref.dtype.names)
    assert header == names, f"columns differ: ours {header}, fmpy {names}"
    assert ours.shape[0] == len(ref), f"{ours.shape[0]} rows, fmpy has {len(ref)}"
    for j, name in enumerate(names):
        theirs = np.asarray(ref[name], dtype=np.float64)
        err = np.max(np.abs(ours[:, j] - theirs))
        assert err <= TOL, f"column {name}: max difference {err:.3e} > {TOL}"


def test_master_matches_fmpy_on_the_plant_with_an_input_table(plant_fmu, tmp_path):
    header, ours = run_master(plant_fmu, tmp_path)
    ref = run_fmpy(plant_fmu)
    assert_same(header, ours, ref)
    # the step change at 0.755 is a communication point of both (variable step size)
    assert np.any(np.isclose(ours[:, 0], 0.755, rtol=0, atol=1e-12))
    # the run reaches the stop time and the inputs did move the plant
    assert ours[-1, 0] == pytest.approx(STOP_TIME, abs=1e-12)
    assert np.ptp(ours[:, header.index("phi_Q")]) > 0.1


def test_master_matches_fmpy_with_chosen_output_variables(plant_fmu, tmp_path):
    chosen = ["cable_slack", "T", "phi_L"]
    header, ours = run_master(plant_fmu, tmp_path, ["--output-variables", ",".join(chosen)])
    ref = run_fmpy(plant_fmu, output=chosen)
    # both order the columns as fmpy's Recorder: Reals in model order, then Booleans
    assert header == ["time", "phi_L", "T", "cable_slack"]
    assert_same(header, ours, ref)
