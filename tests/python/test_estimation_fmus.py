"""The sensor and estimator FMUs (QuadLoadSensor, QuadrotorSensor, QuadLoadEstimator,
QuadrotorEstimator) under fmpy: fmpy validate and fmutool -check clean; fmpy's own master
(simulate_fmu) runs each alone with its inputs from a table; and a chain QuadLoadPlant ->
QuadLoadSensor -> QuadLoadEstimator stepped by hand through fmpy (the plant under a flip that
slackens the cable) gives readings with the sensor's statistics and an estimate closer to the
truth than the readings, the same again after fmi2Reset."""
import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from conftest import built_fmu, unzipped
from fmu_checks import run_fmutool_check

SENSORS = ("QuadLoadSensor", "QuadrotorSensor")
ESTIMATORS = ("QuadLoadEstimator", "QuadrotorEstimator")
LOAD_CHANNELS = ["y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q",
                 "y_Q", "z_Q", "dy_Q", "dz_Q"]
STATES = LOAD_CHANNELS[:8]
# Noise level 1 of the issue: 1 cm, 0.01 rad, 0.05 m/s, 0.05 rad/s.
SIGMA = {"sigma_position": 0.01, "sigma_angle": 0.01, "sigma_velocity": 0.05, "sigma_rate": 0.05}
H = 0.01


@pytest.mark.parametrize("name", SENSORS + ESTIMATORS)
def test_validate_fmu(name):
    problems = validate_fmu(str(built_fmu(f"{name}.fmu")))
    assert problems == [], f"fmpy.validate_fmu found problems in {name}.fmu:\n" + "\n".join(problems)


@pytest.mark.parametrize("name", SENSORS + ESTIMATORS)
def test_fmutool_check(fmutool_exe, name, tmp_path):
    rc, records, unparsed, text = run_fmutool_check(fmutool_exe, built_fmu(f"{name}.fmu"), tmp_path)
    errors = [msg for level, msg in records if level in ("ERROR", "CRITICAL")]
    assert not errors, f"fmutool -check reported errors for {name}.fmu:\n" + "\n".join(errors)
    assert not unparsed, "unexpected fmutool output (traceback?):\n" + "\n".join(unparsed)
    assert rc == 0, f"fmutool -check exited with status {rc}:\n{text}"
    messages = [msg for _, msg in records]
    assert any("seems to be compliant with FMI-2.0" in m for m in messages), text
    assert list(tmp_path.iterdir()) == [], "fmutool -check must not write files"


def input_table(names, seconds, value):
    t = np.arange(0.0, seconds + H / 2, H)
    dtype = [("time", np.float64)] + [(n, np.float64) for n in names]
    rows = np.zeros(len(t), dtype=dtype)
    rows["time"] = t
    for n in names:
        rows[n] = value(n, t)
    return rows


@pytest.mark.parametrize("name", SENSORS)
def test_a_sensor_under_simulate_fmu(name):
    """fmpy's master feeds the true values from a table: the readings are the truth plus
    noise of the stated deviation (1 cm on the positions), none before the latency."""
    fmu = built_fmu(f"{name}.fmu")
    md = read_model_description(str(fmu))
    truth = [v.name for v in md.modelVariables if v.causality == "input"]
    table = input_table(truth, 5.0, lambda n, t: 0.3 * np.sin(t) + (0.5 if n in ("z", "z_L") else 0.0))
    result = simulate_fmu(str(fmu), stop_time=5.0, output_interval=H, input=table,
                          start_values=dict(SIGMA, latency=3, noise_seed=4),
                          output=[f"{n}_meas" for n in truth] + ["valid"])
    valid = result["valid"].astype(bool)
    # fmpy records a row after each step, of the sample taken at the step's start: the first
    # reading arrives after the 3 samples of latency, one row later or not as the first row
    # is the initial one.
    lost = int(np.argmax(valid))
    assert lost in (3, 4) and valid[lost:].all(), valid[:8]
    t, measured = result["time"][lost:], result[f"{truth[0]}_meas"][lost:]
    # The delay that explains the readings best: the latency, and the row convention's step.
    spread = {d: np.std(measured - 0.3 * np.sin(t - d * H)) for d in range(8)}
    delay = min(spread, key=spread.get)
    assert delay in (3, 4), spread
    error = measured - 0.3 * np.sin(t - delay * H)
    assert abs(error.mean()) < 0.003 and 0.008 < error.std() < 0.012, (error.mean(), error.std())


@pytest.mark.parametrize("name", ESTIMATORS)
def test_an_estimator_under_simulate_fmu(name):
    """fmpy's master feeds noise-free readings of a hover and the hover thrusts: the estimate
    is the hover, every output finite, every variance positive."""
    fmu = built_fmu(f"{name}.fmu")
    md = read_model_description(str(fmu))
    inputs = [v.name for v in md.modelVariables if v.causality == "input" and v.type == "Real"]
    load = name == "QuadLoadEstimator"
    hover = 0.5 * (0.58 if load else 0.5) * 9.81

    def value(n, t):
        if n in ("F1", "F2"):
            return np.full_like(t, hover)
        return np.full_like(t, 1.0 if n == "z_Q_meas" else 0.0)

    table = input_table(inputs, 2.0, value)
    outputs = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    result = simulate_fmu(str(fmu), stop_time=2.0, output_interval=H, input=table,
                          start_values=SIGMA, output=outputs + ["initialized", "nis_channels"])
    for n in outputs:
        assert np.isfinite(result[n]).all(), n
        if n.startswith("var_"):
            assert (result[n][1:] > 0).all(), n
    est = [n for n in outputs if n.endswith("_est") and n != "mass_error_est"]
    for n in est:
        assert np.abs(result[n][-1]) < 1e-3, (n, result[n][-1])
    assert result["initialized"].all()


def slave(md, unzipdir, name):
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    fmu.instantiate()
    return fmu


def refs(md):
    return {v.name: v.valueReference for v in md.modelVariables}


def flip(k):
    return (0.0, 4.0) if k < 12 else (4.0, 0.0) if k < 24 else (2.0, 2.0)


@pytest.fixture(scope="module")
def chain(tmp_path_factory):
    names = ("QuadLoadPlant", "QuadLoadSensor", "QuadLoadEstimator")
    fmus = {n: built_fmu(f"{n}.fmu") for n in names}
    return {n: (read_model_description(str(f)), unzipped(f, tmp_path_factory)) for n, f in fmus.items()}


def fly_chain(chain, steps=150, reset_first=False):
    (pm, pz), (sm, sz), (em, ez) = chain["QuadLoadPlant"], chain["QuadLoadSensor"], chain["QuadLoadEstimator"]
    pv, sv, ev = refs(pm), refs(sm), refs(em)
    p, s, e = slave(pm, pz, "plant"), slave(sm, sz, "sensor"), slave(em, ez, "estimator")
    if reset_first:
        for f in (s, e):
            f.setupExperiment(startTime=0.0)
            f.enterInitializationMode()
            f.exitInitializationMode()
            for k in range(5):
                f.doStep(k * H, H)
            f.reset()
    for f in (p, s, e):
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
    for f, v in ((s, sv), (e, ev)):
        f.setReal([v[n] for n in SIGMA], list(SIGMA.values()))
    s.setInteger([sv["noise_seed"]], [11])
    for f in (p, s, e):
        f.exitInitializationMode()
    truth, readings, estimates, last = [], [], [], (0.0, 0.0)
    for k in range(steps):
        x = p.getReal([pv[n] for n in LOAD_CHANNELS])
        s.setReal([sv[n] for n in LOAD_CHANNELS], x)
        z = s.getReal([sv[f"{n}_meas"] for n in LOAD_CHANNELS])
        valid = s.getBoolean([sv["valid"]])
        e.setReal([ev[f"{n}_meas"] for n in LOAD_CHANNELS], z)
        e.setBoolean([ev["valid"]], valid)
        e.setReal([ev["F1"], ev["F2"]], list(last))
        estimates.append(e.getReal([ev[f"{n}_est"] for n in STATES]))
        truth.append(x[:8])
        readings.append(z[:8])
        u = flip(k)
        p.setReal([pv["F1"], pv["F2"]], list(u))
        for f in (s, e, p):
            f.doStep(k * H, H)
        last = u
    for f in (p, s, e):
        f.terminate()
        f.freeInstance()
    return np.array(truth), np.array(readings), np.array(estimates)


def test_a_chain_through_fmpy_estimates_better_than_it_reads(chain):
    truth, readings, estimates = fly_chain(chain)
    reading_error = readings[20:, :2] - truth[20:, :2]
    estimate_error = estimates[20:, :2] - truth[20:, :2]
    rms = lambda e: np.sqrt((e ** 2).sum(axis=1).mean())
    assert 0.011 < rms(reading_error) < 0.017, rms(reading_error)
    assert rms(estimate_error) < rms(reading_error) / 3, (rms(estimate_error), rms(reading_error))


def test_a_reset_chain_flies_the_same(chain):
    a = fly_chain(chain, steps=60)
    b = fly_chain(chain, steps=60, reset_first=True)
    for x, y in zip(a, b):
        assert np.array_equal(x, y)
