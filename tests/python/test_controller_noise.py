"""Measurement noise of the tracker FMUs under fmpy (LqrTracker.fmu, MpcTracker.fmu in closed
loop with QuadLoadPlant.fmu): the noise parameters are declared as fixed parameters starting at
0, zero deviations with any seed fly the noiseless loop exactly, a deviation changes the
commands but the loop keeps tracking inside the thrust limits, the same seed after fmi2Reset
gives the same commands, another seed other ones, and a negative deviation is refused."""
import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave

STATES = ["y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q"]
SIGMAS = ["sigma_position", "sigma_angle", "sigma_velocity", "sigma_rate"]
NOISY = [0.001, 0.001, 0.003, 0.005]
H = 0.01


def slave(md, unzipdir, name):
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    fmu.instantiate()
    return fmu


def refs(md):
    return {v.name: v.valueReference for v in md.modelVariables}


def fly(plant, controller, sigma, seed, seconds=4.0, reset_first=False):
    """A Gauss-Seidel loop (the controller first); the commands and the last second's mean
    distance of the load from the reference."""
    (pm, pz), (cm, cz) = plant, controller
    pv, cv = refs(pm), refs(cm)
    p, c = slave(pm, pz, "plant"), slave(cm, cz, "controller")
    if reset_first:
        c.setupExperiment(startTime=0.0)
        c.enterInitializationMode()
        c.setReal([cv[n] for n in SIGMAS], [0.2] * 4)
        c.exitInitializationMode()
        c.reset()
    for f in (p, c):
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
    c.setReal([cv[n] for n in SIGMAS], sigma)
    c.setInteger([cv["noise_seed"]], [seed])
    p.exitInitializationMode()
    c.setReal([cv[s] for s in STATES], p.getReal([pv[s] for s in STATES]))
    c.exitInitializationMode()
    steps = int(round(seconds / H))
    commands, late = [], []
    for k in range(steps):
        x = p.getReal([pv[s] for s in STATES])
        c.setReal([cv[s] for s in STATES], x)
        u = c.getReal([cv["F1"], cv["F2"]])
        commands.append(u)
        p.setReal([pv["F1"], pv["F2"]], u)
        c.doStep(k * H, H)
        p.doStep(k * H, H)
        if k >= steps - 100:
            y, z = p.getReal([pv["y_L"], pv["z_L"]])
            ry, rz = c.getReal([cv["y_L_ref"], cv["z_L_ref"]])
            late.append(np.hypot(y - ry, z - rz))
    for f in (p, c):
        f.terminate()
        f.freeInstance()
    return np.array(commands), float(np.mean(late))


@pytest.fixture(scope="module")
def plant(plant_model_description, plant_unzipdir):
    return plant_model_description, plant_unzipdir


@pytest.mark.parametrize("name", ["LqrTracker", "MpcTracker"])
def test_noise_parameters_are_declared(controller_model_descriptions, name):
    variables = {v.name: v for v in controller_model_descriptions[name].modelVariables}
    for s in SIGMAS + ["noise_seed"]:
        v = variables[s]
        assert (v.causality, v.variability) == ("parameter", "fixed"), s
        assert float(v.start) == 0.0, s
    assert variables["noise_seed"].type == "Integer"


@pytest.mark.parametrize("name", ["LqrTracker", "MpcTracker"])
def test_noisy_measurements_change_the_commands_reproducibly_and_within_bounds(
        plant, controller_model_descriptions, controller_unzipdirs, name):
    controller = (controller_model_descriptions[name], controller_unzipdirs[name])
    clean, clean_error = fly(plant, controller, [0.0] * 4, 0)
    seeded, _ = fly(plant, controller, [0.0] * 4, 12345)
    assert np.array_equal(clean, seeded), "zero deviations: no noise, whatever the seed"
    noisy, noisy_error = fly(plant, controller, NOISY, 3)
    again, _ = fly(plant, controller, NOISY, 3, reset_first=True)
    other, _ = fly(plant, controller, NOISY, 4)
    assert np.array_equal(noisy, again), "the same seed after a reset: the same noise"
    assert not np.array_equal(noisy, clean)
    assert not np.array_equal(noisy, other)
    assert np.all((noisy >= 0.0) & (noisy <= 5.7 + 1e-9))
    assert clean_error < 0.01 and noisy_error < 0.05, (clean_error, noisy_error)


@pytest.mark.parametrize("name", ["LqrTracker", "MpcTracker"])
def test_a_negative_deviation_is_refused(controller_model_descriptions, controller_unzipdirs, name):
    md, unzipdir = controller_model_descriptions[name], controller_unzipdirs[name]
    c = slave(md, unzipdir, "negative")
    c.setupExperiment(startTime=0.0)
    c.enterInitializationMode()
    c.setReal([refs(md)["sigma_velocity"]], [-0.01])
    with pytest.raises(FMICallException):
        c.exitInitializationMode()
    c.freeInstance()
