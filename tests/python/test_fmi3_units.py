"""The FMI 3.0 archives of every FMU (`quadload fmu` writes them into OUT/fmi3/, beside the
FMI 2.0 ones), through fmpy's FMI 3.0 host: `fmpy validate` finds no problem, fmpy simulates
each (the plant in Co-Simulation and Model Exchange, the trackers, sensors and estimators in
Co-Simulation) and the
flights equal the FMI 2.0 archives' to 1e-9, the FMU state serializes and restores bit for
bit, the adjoint derivatives are the transposed directional ones, and misuse is refused.

The inputs are time signals that no shipped scenario uses (thrusts that swing the cable slack
and taut, states that sweep around the reference), from a seed of this file's own.
"""
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu, extract
from fmpy.validation import validate_fmu

from conftest import fmu_dir
from fmu_checks import run_fmutool_check

UNITS = {
    "QuadLoadPlant": ["CoSimulation", "ModelExchange"],
    "QuadrotorPlant": ["CoSimulation"],
    "LqrTracker": ["CoSimulation"],
    "MpcTracker": ["CoSimulation"],
    "QuadrotorLqr": ["CoSimulation"],
    "QuadrotorMpc": ["CoSimulation"],
    "QuadLoadSensor": ["CoSimulation"],
    "QuadrotorSensor": ["CoSimulation"],
    "QuadLoadEstimator": ["CoSimulation"],
    "QuadrotorEstimator": ["CoSimulation"],
}
STOP = 2.0
# Outputs that measure the host's wall clock (the MPC's QP solve time): not a function of the
# flight, so no run, of either version, repeats them.
WALL_CLOCK = {"qp_solve_time"}
SEED = 290_3


def fmi3_fmu(name):
    path = fmu_dir() / "fmi3" / f"{name}.fmu"
    if not path.is_file():
        pytest.fail(f"{path} does not exist: package the FMUs with `quadload fmu` "
                    f"(scripts/package-fmus.sh)", pytrace=False)
    return path


def fmi2_fmu(name):
    return fmu_dir() / f"{name}.fmu"


@pytest.mark.parametrize("name", sorted(UNITS))
def test_fmpy_validate_finds_no_problem(name):
    assert validate_fmu(str(fmi3_fmu(name))) == []


@pytest.mark.parametrize("name", sorted(UNITS))
def test_fmutool_check_finds_an_fmi3_unit_without_errors(fmutool_exe, name, tmp_path):
    rc, records, unparsed, text = run_fmutool_check(fmutool_exe, fmi3_fmu(name), tmp_path)
    errors = [msg for level, msg in records if level in ("ERROR", "CRITICAL")]
    assert not errors and not unparsed and rc == 0, text
    messages = [msg for _, msg in records]
    assert any("seems to be compliant with FMI-3.0" in m for m in messages), text
    assert any("No semantic error against the FMI-3 standard" in m for m in messages), text


@pytest.mark.parametrize("name", sorted(UNITS))
def test_one_description_of_version_3_and_the_fmi2_archives_library(name):
    with zipfile.ZipFile(fmi3_fmu(name)) as z3, zipfile.ZipFile(fmi2_fmu(name)) as z2:
        names = z3.namelist()
        assert names.count("modelDescription.xml") == 1
        assert f"binaries/x86_64-linux/{name}.so" in names
        assert not any(n.startswith("binaries/linux64/") for n in names)
        # The same shared library serves both versions; the same resources ship in both.
        assert z3.read(f"binaries/x86_64-linux/{name}.so") == z2.read(f"binaries/linux64/{name}.so")
        resources = lambda z: {n: z.read(n) for n in z.namelist() if n.startswith("resources/") and not n.endswith("/")}
        assert resources(z3) == resources(z2)
    md3 = read_model_description(str(fmi3_fmu(name)))
    md2 = read_model_description(str(fmi2_fmu(name)))
    assert md3.fmiVersion == "3.0" and md2.fmiVersion == "2.0"
    assert md3.guid == md2.guid
    by_name = {v.name: v for v in md3.modelVariables}

    def value(start):
        try:
            return float(start)
        except (TypeError, ValueError):
            return start

    for v in md2.modelVariables:
        w = by_name[v.name]
        assert (w.causality, w.variability, value(w.start), w.unit, value(w.min), value(w.max)) == \
            (v.causality, v.variability, value(v.start), v.unit, value(v.min), value(v.max)), v.name


def input_signals(md, rng, times):
    """A structured input array over `times`: each Float64 input around its start value, a
    sum of two sines of random frequency and phase (thrusts swing by up to 2.5 N, enough to
    slacken the load's cable; a tracker's measured states by a tenth of their unit)."""
    inputs = [v for v in md.modelVariables if v.causality == "input" and v.type in ("Real", "Float64")]
    if not inputs:
        return None
    columns = [("time", np.float64)] + [(v.name, np.float64) for v in inputs]
    signal = np.zeros(len(times), dtype=columns)
    signal["time"] = times
    for v in inputs:
        start = float(v.start or 0.0)
        amplitude = 2.5 if v.name in ("F1", "F2") else 0.1
        f1, f2 = rng.uniform(0.3, 3.0, 2)
        p1, p2 = rng.uniform(0, 2 * np.pi, 2)
        signal[v.name] = start + amplitude * (0.6 * np.sin(2 * np.pi * f1 * times + p1)
                                              + 0.4 * np.sin(2 * np.pi * f2 * times + p2))
    return signal


def flights(name, fmi_type, seed):
    rng = np.random.default_rng(seed)
    md2 = read_model_description(str(fmi2_fmu(name)))
    times = np.linspace(0.0, STOP, 201)
    signal = input_signals(md2, rng, times)
    outputs = [v.name for v in md2.modelVariables if v.causality == "output"]
    kwargs = dict(fmi_type=fmi_type, stop_time=STOP, output_interval=0.01, input=signal, output=outputs)
    r2 = simulate_fmu(str(fmi2_fmu(name)), **kwargs)
    r3 = simulate_fmu(str(fmi3_fmu(name)), **kwargs)
    return r2, r3, outputs


@pytest.mark.parametrize("name,fmi_type", [(n, t) for n in sorted(UNITS) for t in UNITS[n]])
def test_fmpy_flies_the_fmi3_unit_as_the_fmi2_one(name, fmi_type):
    r2, r3, outputs = flights(name, fmi_type, SEED)
    assert len(r2) == len(r3) > 100
    np.testing.assert_allclose(r3["time"], r2["time"], rtol=0, atol=1e-12)
    moved = 0
    for o in (o for o in outputs if o not in WALL_CLOCK):
        a, b = np.asarray(r2[o], dtype=float), np.asarray(r3[o], dtype=float)
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-9, err_msg=f"{name} {fmi_type} {o}")
        moved += np.ptp(a) > 1e-6
    # The comparison means something: the flight moved.
    assert moved >= 2, f"{name}: the outputs hardly change"


def test_the_load_plants_flight_went_slack_and_taut_again():
    """The plant comparison covers the hybrid cable: the signal slackens it."""
    r2, r3, _ = flights("QuadLoadPlant", "CoSimulation", SEED)
    slack = np.asarray(r3["cable_slack"], dtype=bool)
    assert slack.any() and not slack.all()


class Unit3:
    """One FMI 3.0 instance driven call by call through fmpy.fmi3."""

    def __init__(self, name, tmp_path, model_exchange=False):
        from fmpy.fmi3 import FMU3Model, FMU3Slave

        self.md = read_model_description(str(fmi3_fmu(name)))
        unzipdir = extract(str(fmi3_fmu(name)), unzipdir=str(tmp_path / name))
        self.messages = []

        def log(env, status, category, message):
            self.messages.append((status, message.decode()))

        cls = FMU3Model if model_exchange else FMU3Slave
        interface = self.md.modelExchange if model_exchange else self.md.coSimulation
        self.fmu = cls(guid=self.md.guid, unzipDirectory=unzipdir,
                       modelIdentifier=interface.modelIdentifier, instanceName="u3")
        self.fmu.instantiate(logMessage=log) if model_exchange else self.fmu.instantiate(logMessage=log)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}

    def free(self):
        self.fmu.freeInstance()


def test_the_fmu_state_serializes_and_restores_bit_for_bit(tmp_path):
    u = Unit3("QuadLoadPlant", tmp_path)
    fmu, vr = u.fmu, u.vr
    fmu.setFloat64([vr["F1"], vr["F2"]], [1.0, 4.5])
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    t = 0.0
    for _ in range(30):
        fmu.doStep(t, 0.01)
        t += 0.01
    state = fmu.getFMUState()
    blob = fmu.serializeFMUState(state)
    names = ["y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q", "T"]
    run = []
    for _ in range(40):
        fmu.doStep(t + 0.01 * len(run), 0.01)
        run.append(fmu.getFloat64([vr[n] for n in names]))
    restored = fmu.deserializeFMUState(blob)
    fmu.setFMUState(restored)
    again = []
    for k in range(40):
        fmu.doStep(t + 0.01 * k, 0.01)
        again.append(fmu.getFloat64([vr[n] for n in names]))
    assert again == run, "a restored state continues bit for bit"
    fmu.freeFMUState(state)
    fmu.freeFMUState(restored)
    fmu.terminate()
    u.free()


def test_adjoint_derivatives_are_the_transposed_directional_ones(tmp_path):
    u = Unit3("QuadLoadPlant", tmp_path, model_exchange=True)
    fmu, vr = u.fmu, u.vr
    fmu.setFloat64([vr["F1"], vr["F2"], vr["phi_L"], vr["dphi_Q"]], [3.1, 2.7, 0.3, -0.4])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    derivatives = [d.variable for d in u.md.derivatives]
    states = [d.derivative for d in derivatives]
    unknowns = [d.valueReference for d in derivatives]
    knowns = [s.valueReference for s in states] + [vr["F1"], vr["F2"]]
    jacobian = np.array([fmu.getDirectionalDerivative(unknowns, [k], [1.0]) for k in knowns]).T
    rng = np.random.default_rng(SEED)
    for _ in range(3):
        v = rng.normal(size=len(unknowns))
        adjoint = fmu.getAdjointDerivative(unknowns, knowns, list(v), nSensitivity=len(knowns))
        np.testing.assert_allclose(adjoint, jacobian.T @ v, rtol=1e-14, atol=1e-14)
    # A derivative of the thrusts is nonzero (the check is not of zeros).
    assert np.abs(jacobian[:, -2:]).max() > 0.1
    fmu.terminate()
    u.free()


def test_misuse_is_refused_with_a_message(tmp_path):
    from fmpy.fmi3 import fmi3Error

    u = Unit3("LqrTracker", tmp_path)
    fmu, vr = u.fmu, u.vr
    cases = [
        ("a step before initialization", lambda: fmu.doStep(0.0, 0.01)),
        ("an unknown value reference", lambda: fmu.getFloat64([123_456])),
        ("a Boolean's reference read as Float64", lambda: fmu.getFloat64([vr["keep_moment"]])),
        ("an output set", lambda: fmu.setFloat64([vr["F1"]], [1.0])),
        ("a non-finite parameter", lambda: fmu.setFloat64([vr["F_max"]], [float("nan")])),
        ("a parameter below its minimum", lambda: fmu.setFloat64([vr["sample_period"]], [0.0])),
        ("a type with no variables", lambda: fmu.getInt64([0])),
    ]
    for what, call in cases:
        before = len(u.messages)
        with pytest.raises(Exception) as e:
            call()
        assert "fmi3Error" in str(e.value) or getattr(e.value, "status", None) == fmi3Error, what
        assert len(u.messages) > before, f"{what}: no message through the logger"
    u.free()


PLANT_STATES = ["y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q"]


def flip_thrusts(rng, stop, h):
    """Rotor thrusts in random flips on the step grid: a strong moment one way, then as long the
    other way (the quadrotor pitches past the cable and it goes slack), then near hover until it
    is taut again. Each switch is given twice, so that fmpy holds the thrusts constant between
    the grid's points."""
    rows, t = [], 0.0
    while t < stop:
        flip = rng.integers(8, 15) * h
        weak, strong = rng.uniform(0.0, 0.5), rng.uniform(3.5, 4.5)
        one_way = (weak, strong) if rng.uniform() < 0.5 else (strong, weak)
        hover = tuple(rng.uniform(1.8, 2.2, 2))
        for f, d in ((one_way, flip), (one_way[::-1], flip), (hover, rng.integers(30, 50) * h)):
            end = min(round(t + d, 10), stop)
            rows += [(t, *f), (end, *f)]
            t = end
    return np.array(rows, dtype=[("time", np.float64), ("F1", np.float64), ("F2", np.float64)])


@pytest.mark.parametrize("seed", [SEED + 1, 71_117])
def test_the_plant_returns_early_at_the_cables_switches_and_flies_the_same_flight(seed):
    """fmpy's FMI 3.0 Co-Simulation with early return and event mode: the plant stops its step
    at each switch of the cable (slack or taut), asks for event mode, and the flight at every
    communication point equals the flight of a host that steps over the switches."""
    h, stop = 0.01, 1.5
    signal = flip_thrusts(np.random.default_rng(seed), stop, h)
    outputs = PLANT_STATES + ["T", "cable_slack"]
    kwargs = dict(fmi_type="CoSimulation", stop_time=stop, output_interval=h, input=signal,
                  output=outputs)
    plain = simulate_fmu(str(fmi3_fmu("QuadLoadPlant")), **kwargs)
    early = simulate_fmu(str(fmi3_fmu("QuadLoadPlant")), early_return_allowed=True,
                         use_event_mode=True, **kwargs)
    on_grid = np.abs(early["time"] / h - np.round(early["time"] / h)) < 1e-7
    assert np.all(np.abs(plain["time"] / h - np.round(plain["time"] / h)) < 1e-7)
    stops = np.unique(early["time"][~on_grid])
    assert len(stops) >= 2, f"seed {seed}: the plant returned early {len(stops)} times"
    # Each stop is a switch: the cable's mode there differs from the communication point before.
    slack = np.asarray(early["cable_slack"], dtype=bool)
    for t in stops:
        i = np.flatnonzero(early["time"] == t)[-1]
        before = np.flatnonzero(on_grid & (early["time"] < t))[-1]
        assert slack[i] != slack[before], f"seed {seed}: a stop at t = {t} without a switch"
    # At the communication points, the same flight. At a point where the thrusts switch, fmpy's
    # event mode records a second row after setting the new thrusts (the tension depends on
    # them); the plain run records the point before: compare the first row of each time.
    grid_rows = {}
    for i in np.flatnonzero(on_grid):
        grid_rows.setdefault(round(early["time"][i] / h), i)
    plain_rows = {round(t / h): i for i, t in enumerate(plain["time"])}
    assert set(grid_rows) == set(plain_rows)
    for name in PLANT_STATES + ["T"]:
        a = np.array([plain[name][plain_rows[k]] for k in sorted(plain_rows)])
        b = np.array([early[name][grid_rows[k]] for k in sorted(plain_rows)])
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-9, err_msg=f"seed {seed}: {name}")
    assert slack.any() and not slack.all()


def test_event_mode_is_refused_to_a_host_that_did_not_ask_for_it(tmp_path):
    from fmpy.fmi3 import FMU3Slave

    md = read_model_description(str(fmi3_fmu("QuadLoadPlant")))
    assert md.coSimulation.hasEventMode and md.coSimulation.mightReturnEarlyFromDoStep
    for name in ("LqrTracker", "QuadLoadSensor"):
        other = read_model_description(str(fmi3_fmu(name))).coSimulation
        assert not other.hasEventMode and not other.mightReturnEarlyFromDoStep, name
    unzipdir = extract(str(fmi3_fmu("QuadLoadPlant")), unzipdir=str(tmp_path / "plant"))
    messages = []
    fmu = FMU3Slave(guid=md.guid, unzipDirectory=unzipdir,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="plain")
    fmu.instantiate(logMessage=lambda env, status, category, message: messages.append(message.decode()))
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    with pytest.raises(Exception):
        fmu.enterEventMode()
    assert any("eventModeUsed = false" in m for m in messages), messages
    fmu.terminate()
    fmu.freeInstance()
