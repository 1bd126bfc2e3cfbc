"""Model Exchange: QuadLoadPlant.fmu's ME interface under fmpy (CVode) against its CS interface,
and the project's master (`quadload simulate --interface me`, Dormand-Prince with event
location) against fmpy on the plant and on three independent C Model Exchange FMUs
(tests/data/me_models.c: a bouncing ball, an oscillator, a ticker with time events).

Two integrators that share nothing must find the same trajectories (to their tolerances, here
1e-10) and the same event times (to 1e-8). fmpy records the rows before and after each event
at the same time, as the master does: repeated time stamps are the events.
"""
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import REPO
from test_master_vs_fmpy import master_command, read_result

DATA = REPO / "tests" / "data"
RTOL = 1e-10
STATES = ["y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q"]
# The flip: a moment pitches the quadrotor past 90 degrees from the cable (slack), the opposite
# moment stops it, then equal thrusts until the cable is taut again.
FLIP = [(0.0, 0.0, 4.0), (0.12, 0.0, 4.0), (0.12, 4.0, 0.0), (0.24, 4.0, 0.0), (0.24, 2.0, 2.0),
        (2.0, 2.0, 2.0)]
STOP = 2.0
STEP = 0.01


def flip_input():
    return np.array(FLIP, dtype=[("time", float), ("F1", float), ("F2", float)])


def event_times(time):
    time = np.asarray(time)
    return time[:-1][np.diff(time) == 0]


def on_grid(result, name, step=STEP):
    """The column's values at the output grid (the first row at each grid time)."""
    t = np.asarray(result["time"])
    keep = np.abs(np.round(t / step) * step - t) < 1e-9
    keep[1:] &= np.diff(t) != 0
    return t[keep], np.asarray(result[name])[keep]


def master_run(fmu, tmp_path, extra=()):
    out = tmp_path / f"{fmu.stem}_master.csv"
    cmd = master_command() + [str(fmu), "--interface", "me", "--relative-tolerance", repr(RTOL),
                              "--output", str(out), "--quiet", *extra]
    run = subprocess.run(cmd, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    header, rows = read_result(out)
    return {name: rows[:, k] for k, name in enumerate(header)}


@pytest.fixture(scope="module")
def me_models(tmp_path_factory):
    """The three C models as FMUs, compiled here."""
    out = tmp_path_factory.mktemp("me_models")
    fmus = {}
    for number, name in [(1, "ball"), (2, "oscillator"), (3, "ticker")]:
        so = out / f"{name}.so"
        subprocess.run(["cc", "-shared", "-fPIC", "-O1", f"-DMODEL={number}", "-o", str(so),
                        str(DATA / "me_models.c"), "-lm"], check=True)
        fmu = out / f"{name}.fmu"
        with zipfile.ZipFile(fmu, "w") as z:
            z.write(DATA / f"me_{name}.xml", "modelDescription.xml")
            z.write(so, f"binaries/linux64/{name}.so")
        fmus[name] = fmu
    return fmus


def test_the_plant_declares_both_interfaces(plant_fmu):
    md = read_model_description(str(plant_fmu))
    assert md.coSimulation is not None and md.modelExchange is not None
    assert md.modelExchange.providesDirectionalDerivative
    assert md.coSimulation.providesDirectionalDerivative
    assert md.numberOfEventIndicators == 2
    states = [d.variable.derivative.name for d in md.derivatives]
    assert states == STATES + ["r", "dr"]
    assert validate_fmu(str(plant_fmu)) == []


@pytest.fixture(scope="module")
def flip_runs(plant_fmu):
    common = dict(stop_time=STOP, output_interval=STEP, relative_tolerance=RTOL,
                  input=flip_input(), output=STATES + ["cable_slack"])
    me = simulate_fmu(str(plant_fmu), fmi_type="ModelExchange", **common)
    cs = simulate_fmu(str(plant_fmu), fmi_type="CoSimulation", **common)
    return me, cs


def test_model_exchange_and_co_simulation_fly_the_flip_alike(flip_runs):
    me, cs = flip_runs
    slack = np.asarray(me["cable_slack"])
    first = np.argmax(slack > 0.5)
    assert slack[first] > 0.5, "the flip must slacken the cable"
    assert np.any(slack[first:] < 0.5), "and the cable must be taut again"
    for name in STATES:
        t_me, x_me = on_grid(me, name)
        t_cs, x_cs = on_grid(cs, name)
        np.testing.assert_allclose(t_me, t_cs, atol=1e-12)
        np.testing.assert_allclose(x_me, x_cs, rtol=0, atol=1e-6, err_msg=name)


def test_our_master_finds_the_plants_events_where_cvode_finds_them(plant_fmu, flip_runs, tmp_path):
    me, _ = flip_runs
    table = tmp_path / "flip.csv"
    table.write_text("time,F1,F2\n" + "".join(f"{t!r},{a!r},{b!r}\n" for t, a, b in FLIP))
    ours = master_run(plant_fmu, tmp_path, ["--stop-time", repr(STOP), "--step", repr(STEP),
                                            "--input", str(table)])
    # The input steps at 0.12 and 0.24 are events of both hosts; the cable's switches the rest.
    theirs, mine = event_times(me["time"]), event_times(ours["time"])
    assert len(mine) >= 4, mine
    assert len(theirs) == len(mine), (theirs, mine)
    np.testing.assert_allclose(mine, theirs, rtol=0, atol=1e-8)
    for name in STATES:
        _, a = on_grid(me, name)
        _, b = on_grid(ours, name)
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-6, err_msg=name)


@pytest.mark.parametrize("name", ["ball", "oscillator", "ticker"])
def test_our_master_runs_independent_model_exchange_fmus_as_fmpy_does(me_models, name, tmp_path):
    fmu = me_models[name]
    assert validate_fmu(str(fmu)) == []
    step = 0.01
    theirs = simulate_fmu(str(fmu), fmi_type="ModelExchange", relative_tolerance=RTOL,
                          output_interval=step)
    ours = master_run(fmu, tmp_path, ["--step", repr(step)])
    assert len(event_times(theirs["time"])) == {"ball": 4, "oscillator": 0, "ticker": 4}[name]
    np.testing.assert_allclose(event_times(ours["time"]), event_times(theirs["time"]),
                               rtol=0, atol=1e-8)
    for variable in theirs.dtype.names[1:]:
        t_a, a = on_grid(theirs, variable, step)
        t_b, b = on_grid(ours, variable, step)
        np.testing.assert_allclose(t_b, t_a, atol=1e-12)
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-7, err_msg=f"{name}.{variable}")
