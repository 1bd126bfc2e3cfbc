"""FMI 2.0 Co-Simulation conformance and physics tests for QuadrotorPlant.fmu, the plain planar
quadrotor without a load (the paper's first vehicle).

Physics (physics/src/quadrotor.rs): state x = [y, z, phi, dy, dz, dphi], inputs F1, F2, with
the collective thrust F = F1 + F2 along (-sin phi, cos phi) and the moment M = l_Q (F2 - F1):
    m_Q ddy = -F sin(phi),   m_Q ddz = F cos(phi) - m_Q g,   J_Q ddphi = M.
Closed forms checked here: hover (F1 = F2 = m_Q g / 2, level, at rest) is an equilibrium; with
the rotors off the centre flies a parabola and the pitch rate stays constant; the pitch alone
follows M / J_Q (a quadratic in time) whatever the thrust. A maneuver is checked against an
independent scipy integration of the same equations.

Co-simulation semantics as in test_plant_fmu.py: fmpy applies the input table's value at t_k and
then calls doStep(t_k, h); the inputs are held over each step.
"""
import math

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu
from scipy.integrate import solve_ivp

from fmu_checks import run_fmutool_check

PARAMS = dict(m_Q=0.5, J_Q=2.32e-3, l_Q=0.2, g=9.81)
HOVER_PER_ROTOR = PARAMS["m_Q"] * PARAMS["g"] / 2  # 2.4525 N
STATES = ["y", "z", "phi", "dy", "dz", "dphi"]
OUTPUTS = STATES + ["F", "M"]
H = 0.01

# Capabilities the load plant declares; the plain quadrotor must declare (and honour) the same.
CAPABILITIES = ["needsExecutionTool", "canHandleVariableCommunicationStepSize", "canInterpolateInputs",
                "maxOutputDerivativeOrder", "canRunAsynchronuously", "canBeInstantiatedOnlyOncePerProcess",
                "canNotUseMemoryManagementFunctions", "canGetAndSetFMUstate", "canSerializeFMUstate"]
# Directional derivatives and Model Exchange are the load plant's alone (issue 13): the plain
# quadrotor declares neither.


def grid(stop_time):
    return np.arange(int(round(stop_time / H)) + 1) * H


def run(unzipdir, md, stop_time, start_values=None, input_fn=None, relative_tolerance=None):
    """simulate_fmu on the 10 ms grid; `input_fn(t) -> (F1, F2)` becomes the input table."""
    ts = grid(stop_time)
    table = None
    if input_fn is not None:
        table = np.zeros(len(ts), dtype=[("time", np.double), ("F1", np.double), ("F2", np.double)])
        table["time"] = ts
        u = np.array([input_fn(t) for t in ts], dtype=float)
        table["F1"], table["F2"] = u[:, 0], u[:, 1]
    res = simulate_fmu(unzipdir, model_description=md, start_time=0.0, stop_time=stop_time,
                       output_interval=H, relative_tolerance=relative_tolerance,
                       start_values=dict(start_values or {}), input=table, output=OUTPUTS)
    assert len(res) == len(ts), f"expected {len(ts)} samples, got {len(res)}"
    np.testing.assert_allclose(res["time"], ts, rtol=0, atol=1e-12)
    return res, table


def rhs(t, x, F1, F2, p=PARAMS):
    _, _, phi, dy, dz, dphi = x
    F = F1 + F2
    return [dy, dz, dphi,
            -F * math.sin(phi) / p["m_Q"],
            F * math.cos(phi) / p["m_Q"] - p["g"],
            p["l_Q"] * (F2 - F1) / p["J_Q"]]


# ============================================================================================
# Static conformance
# ============================================================================================
def test_validate_fmu(quadrotor_fmu):
    problems = validate_fmu(str(quadrotor_fmu))
    assert problems == [], "fmpy.validate_fmu found problems:\n" + "\n".join(problems)


def test_fmutool_check(fmutool_exe, quadrotor_fmu, tmp_path):
    rc, records, unparsed, text = run_fmutool_check(fmutool_exe, quadrotor_fmu, tmp_path)
    print(text)
    errors = [msg for level, msg in records if level in ("ERROR", "CRITICAL")]
    assert not errors, "fmutool -check reported errors:\n" + "\n".join(errors)
    assert not unparsed, "unexpected fmutool output (traceback?):\n" + "\n".join(unparsed)
    assert rc == 0, f"fmutool -check exited with status {rc}:\n{text}"
    messages = [msg for _, msg in records]
    assert any("seems to be compliant with FMI-2.0" in m for m in messages), text
    assert any("No semantic error against the FMI-2 standard" in m for m in messages), text
    assert list(tmp_path.iterdir()) == [], "fmutool -check must not write files"


def test_model_description_interface(quadrotor_model_description, plant_model_description):
    md, plant = quadrotor_model_description, plant_model_description
    assert md.fmiVersion == "2.0" and md.coSimulation is not None
    assert md.guid != plant.guid
    for name in CAPABILITIES:
        assert getattr(md.coSimulation, name) == getattr(plant.coSimulation, name), name
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    assert not md.coSimulation.providesDirectionalDerivative and md.modelExchange is None
    for name in ("startTime", "stopTime", "tolerance", "stepSize"):
        assert getattr(md.defaultExperiment, name) == getattr(plant.defaultExperiment, name), name
    assert [c.name for c in md.logCategories] == [c.name for c in plant.logCategories]
    vars_, plant_vars = ({v.name: v for v in m.modelVariables} for m in (md, plant))
    # The parameters they share are declared alike (start, unit, min, max).
    for name in list(PARAMS) + ["rtol"]:
        v, w = vars_[name], plant_vars[name]
        assert (v.type, v.causality, v.variability) == ("Real", "parameter", "fixed"), name
        for attribute in ("start", "unit", "min", "max"):
            assert getattr(v, attribute) == getattr(w, attribute), f"{name}.{attribute}"
    for name in ("F1", "F2"):
        v = vars_[name]
        assert (v.type, v.causality) == ("Real", "input"), name
        assert float(v.start) == HOVER_PER_ROTOR, name
    # The states are the outputs with initial="exact", in the physics core's order.
    exact = [v.name for v in md.modelVariables if v.causality == "output" and v.initial == "exact"]
    assert exact == STATES
    for name in ("F", "M"):
        v = vars_[name]
        assert (v.type, v.causality, v.initial, v.start) == ("Real", "output", "calculated", None), name
    assert [u.variable.name for u in md.outputs] == OUTPUTS
    assert [u.variable.name for u in md.initialUnknowns] == ["F", "M"]
    # States at a communication point do not depend on the inputs set there; F and M do.
    deps = {u.variable.name: [d.name for d in u.dependencies] for u in md.outputs}
    assert all(deps[s] == [] for s in STATES), deps
    assert deps["F"] == deps["M"] == ["F1", "F2"], deps


# ============================================================================================
# Closed forms through fmpy.simulate_fmu
# ============================================================================================
@pytest.mark.parametrize("start", [{}, {"y": 1.5, "z": -2.0}], ids=["origin", "y1.5_z-2"])
def test_hover_is_an_exact_equilibrium(quadrotor_unzipdir, quadrotor_model_description, start):
    res, _ = run(quadrotor_unzipdir, quadrotor_model_description, 5.0, start_values=start)
    for name in STATES:
        expected = start.get(name, 0.0)
        assert np.array_equal(res[name], np.full(len(res), expected)), \
            f"hover: {name} moved, max |{name} - {expected}| = {np.abs(res[name] - expected).max()}"
    assert np.all(res["F"] == PARAMS["m_Q"] * PARAMS["g"]) and np.all(res["M"] == 0.0)


@pytest.mark.parametrize("relative_tolerance", [None, 1e-3, 1e-9])
def test_free_fall_follows_the_closed_form(quadrotor_unzipdir, quadrotor_model_description,
                                           relative_tolerance):
    x0 = dict(y=0.3, z=2.0, phi=0.4, dy=1.0, dz=2.0, dphi=-3.0)
    res, _ = run(quadrotor_unzipdir, quadrotor_model_description, 2.0,
                 start_values=dict(x0, F1=0.0, F2=0.0), relative_tolerance=relative_tolerance)
    t, g = res["time"], PARAMS["g"]
    closed = dict(y=x0["y"] + x0["dy"] * t,
                  z=x0["z"] + x0["dz"] * t - 0.5 * g * t ** 2,
                  phi=x0["phi"] + x0["dphi"] * t,
                  dy=np.full(len(t), x0["dy"]),
                  dz=x0["dz"] - g * t,
                  dphi=np.full(len(t), x0["dphi"]))
    # A polynomial of degree 2 is within Dormand-Prince 5(4)'s exactness: only rounding remains,
    # far inside any tolerance.
    for name in STATES:
        np.testing.assert_allclose(res[name], closed[name], rtol=0, atol=1e-10, err_msg=name)
    assert np.all(res["F"] == 0.0) and np.all(res["M"] == 0.0)


def test_pitch_follows_the_moment_and_a_maneuver_matches_scipy(quadrotor_unzipdir,
                                                               quadrotor_model_description):
    def thrusts(t):
        common = 1.0 * math.sin(3.0 * t)
        moment = 0.05 * math.cos(7.0 * t)
        return HOVER_PER_ROTOR + common - moment, HOVER_PER_ROTOR + common + moment

    x0 = [0.2, 1.0, 0.05, -0.1, 0.3, 0.2]
    res, table = run(quadrotor_unzipdir, quadrotor_model_description, 2.0,
                     start_values=dict(zip(STATES, x0)), input_fn=thrusts, relative_tolerance=1e-10)
    t = res["time"]
    U = np.column_stack([np.interp(t, table["time"], table["F1"]), np.interp(t, table["time"], table["F2"])])
    p = PARAMS
    # Pitch: on each step the moment is constant, so phi is exactly quadratic there.
    for k in range(len(t) - 1):
        alpha = p["l_Q"] * (U[k, 1] - U[k, 0]) / p["J_Q"]
        phi0, w0 = res["phi"][k], res["dphi"][k]
        assert abs(res["phi"][k + 1] - (phi0 + w0 * H + 0.5 * alpha * H * H)) <= 1e-12, f"phi, step {k}"
        assert abs(res["dphi"][k + 1] - (w0 + alpha * H)) <= 1e-12, f"dphi, step {k}"
    # F and M at t_k (k >= 1) are read before the next step's inputs are set: those of the
    # step that ended there; at t_0, of the first step.
    held = np.vstack([U[:1], U[:-1]])
    assert np.array_equal(res["F"], held[:, 0] + held[:, 1])
    assert np.array_equal(res["M"], (held[:, 1] - held[:, 0]) * p["l_Q"])
    # The whole state against scipy's DOP853 with the same held inputs.
    x = np.array(x0)
    ref = [x]
    for k in range(len(t) - 1):
        sol = solve_ivp(rhs, (t[k], t[k + 1]), x, args=tuple(U[k]), method="DOP853", rtol=1e-12, atol=1e-12)
        assert sol.success, sol.message
        x = sol.y[:, -1]
        ref.append(x)
    ref = np.array(ref)
    assert np.abs(ref[:, 2]).max() > 0.3 and np.abs(ref[:, 0]).max() > 0.5, "test design: pitch and travel"
    for i, name in enumerate(STATES):
        err = np.abs(res[name] - ref[:, i])
        k = int(np.argmax(err))
        assert err[k] <= 1e-8, f"{name} differs from scipy by {err[k]:.3e} at t={t[k]:.2f}"
