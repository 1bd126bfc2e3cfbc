"""External forces on QuadLoadPlant.fmu (F_Ly, F_Lz on the load, F_Qy, F_Qz on the quadrotor)
under fmpy: declared as inputs starting at 0, a steady push on the load leans the cable by the
analytic angle and holds there, and from rest the push moves the load as an independent
integration of the two bodies and their link says, in Co-Simulation and in Model Exchange with
CVode.

The reference here is written from Newton's law for each body with the tension solved from the
link's constraint (the relative acceleration along the cable is -l dphi_L^2), not from the
closed-form equations the plant uses.
"""
import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu
from scipy.integrate import solve_ivp

P = dict(m_Q=0.5, m_L=0.08, l=1.0, J_Q=2.32e-3, l_Q=0.2, g=9.81)
STATES = ["y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q"]
FORCES = ["F_Ly", "F_Lz", "F_Qy", "F_Qz"]
M = P["m_Q"] + P["m_L"]


def test_the_forces_are_inputs_of_both_interfaces_and_the_fmu_validates(plant_fmu):
    md = read_model_description(str(plant_fmu))
    variables = {v.name: v for v in md.modelVariables}
    for name, vr in zip(FORCES, [22, 23, 24, 25]):
        v = variables[name]
        assert (v.type, v.causality, v.variability) == ("Real", "input", "continuous"), name
        assert v.valueReference == vr, name
        assert float(v.start) == 0.0, name
        assert v.unit == "N", name
    assert validate_fmu(str(plant_fmu)) == []


def newton_rhs(t, x, u, f):
    """The taut link from Newton's law per body and the constraint: T solves
    (a_Q - a_L) . q = -l dphi_L^2 with a_L = (T q + F_L) / m_L - g e_z and
    a_Q = (F b - T q + F_Q) / m_Q - g e_z."""
    _, _, phi_l, phi_q, dy, dz, w, wq = x
    thrust, moment = u[0] + u[1], P["l_Q"] * (u[1] - u[0])
    q = np.array([-math.sin(phi_l), math.cos(phi_l)])
    q_perp = np.array([-math.cos(phi_l), -math.sin(phi_l)])
    b = np.array([-math.sin(phi_q), math.cos(phi_q)])
    f_l, f_q = np.array(f[:2]), np.array(f[2:])
    push = (thrust * b + f_q) / P["m_Q"] - f_l / P["m_L"]
    tension = (push @ q + P["l"] * w * w) / (1 / P["m_Q"] + 1 / P["m_L"])
    gravity = np.array([0.0, -P["g"]])
    a_l = (tension * q + f_l) / P["m_L"] + gravity
    a_q = (thrust * b - tension * q + f_q) / P["m_Q"] + gravity
    ddphi_l = (a_q - a_l) @ q_perp / P["l"]
    return [dy, dz, w, wq, a_l[0], a_l[1], ddphi_l, moment / P["J_Q"]]


def leaning(push):
    """The state at rest with a steady horizontal push on the load, and the thrusts that hold it:
    tan phi_L = F / (m_L g), tan phi_Q = F / ((m_Q + m_L) g)."""
    phi_l = math.atan(push / (P["m_L"] * P["g"]))
    phi_q = math.atan(push / (M * P["g"]))
    half = 0.5 * math.hypot(push, M * P["g"])
    return dict(phi_L=phi_l, phi_Q=phi_q, F1=half, F2=half, F_Ly=push)


def simulate(plant_fmu, fmi_type, start_values, stop_time, output_interval=0.01):
    return simulate_fmu(str(plant_fmu), fmi_type=fmi_type, stop_time=stop_time,
                        output_interval=output_interval, relative_tolerance=1e-10,
                        start_values=start_values, output=STATES + ["T", "cable_slack"])


@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
def test_a_steady_push_on_the_load_leans_the_cable_by_the_analytic_angle(plant_fmu, fmi_type):
    push = 0.3
    start = leaning(push)
    res = simulate(plant_fmu, fmi_type, start, 3.0)
    # The Newton reference agrees that this is an equilibrium.
    x0 = [0, 0, start["phi_L"], start["phi_Q"], 0, 0, 0, 0]
    assert np.max(np.abs(newton_rhs(0, x0, [start["F1"], start["F2"]], [push, 0, 0, 0]))) < 1e-12
    for name, value in zip(STATES, x0):
        np.testing.assert_allclose(res[name], value, rtol=0, atol=1e-7, err_msg=name)
    np.testing.assert_allclose(res["T"], math.hypot(push, P["m_L"] * P["g"]), rtol=1e-9)
    assert not np.any(res["cable_slack"])
    assert math.tan(res["phi_L"][-1]) == pytest.approx(push / (P["m_L"] * P["g"]), rel=1e-6)


@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
def test_a_push_from_rest_moves_the_load_as_newtons_law_says(plant_fmu, fmi_type):
    """Hover, load hanging; then a steady push on the load and a smaller one on the quadrotor.
    At first the load accelerates sideways by F_Ly / m_L (the cable is vertical, the push across
    it carries no tension); then both swing as the reference integration says."""
    hover = M * P["g"] / 2
    forces = [0.2, 0.05, -0.1, 0.08]
    start = dict(F1=hover, F2=hover, z_L=1.0, **dict(zip(FORCES, forces)))
    stop = 1.0
    res = simulate(plant_fmu, fmi_type, start, stop)
    x0 = [0, 1.0, 0, 0, 0, 0, 0, 0]
    ref = solve_ivp(newton_rhs, (0, stop), x0, args=([hover, hover], forces), method="DOP853",
                    rtol=1e-12, atol=1e-12, dense_output=True)
    assert ref.success
    t = np.asarray(res["time"])
    expected = ref.sol(t)
    for k, name in enumerate(STATES):
        np.testing.assert_allclose(res[name], expected[k], rtol=0, atol=1e-6, err_msg=name)
    # The first instants, in closed form: y_L = (F_Ly / m_L) t^2 / 2 to first order.
    early = 0.01
    y_early = np.interp(early, t, res["y_L"])
    assert y_early == pytest.approx(0.5 * forces[0] / P["m_L"] * early ** 2, rel=2e-2)
    assert res["y_L"][-1] > 0.05
    assert not np.any(res["cable_slack"])


@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
def test_zero_forces_are_the_undisturbed_plant(plant_fmu, fmi_type):
    start = dict(F1=2.9, F2=2.8, phi_L=0.1)
    plain = simulate(plant_fmu, fmi_type, start, 1.0)
    zeros = simulate(plant_fmu, fmi_type, dict(start, **{f: 0.0 for f in FORCES}), 1.0)
    for name in STATES + ["T"]:
        assert np.array_equal(plain[name], zeros[name]), name
