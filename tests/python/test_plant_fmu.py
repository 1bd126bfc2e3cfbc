"""FMI 2.0 Co-Simulation conformance and physics tests for QuadLoadPlant.fmu.

Physics (see physics.md): planar quadrotor carrying a load on a cable of length l.
State x = [y_L, z_L, phi_L, phi_Q, dy_L, dz_L, dphi_L, dphi_Q].
Taut cable:
    a       = (F cos(phi_Q - phi_L) + m_Q l dphi_L^2) / (m_Q + m_L)
    ddy_L   = -sin(phi_L) a,   ddz_L = cos(phi_L) a - g
    ddphi_L = F sin(phi_Q - phi_L) / (m_Q l),   ddphi_Q = M / J_Q,   T = m_L a
Slack cable (T would be < 0): quadrotor flies freely, load is ballistic; the cable becomes
taut again when the distance reaches l, through an inelastic momentum-conserving impulse.

Co-simulation semantics used by the reference integrations: fmpy applies the input table value
at t_k (np.interp of the table) and then calls doStep(t_k, h); inputs are held over the step.
Outputs recorded at t_k (k >= 1) are read before the inputs of the next step are set, so the
tension output T(t_k) is computed with the thrusts of the step that ended at t_k.
"""
import math
import re
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu
from scipy.integrate import quad, solve_ivp

# --------------------------------------------------------------------------------------------
# Nominal parameters (modelDescription start values) and variable names
# --------------------------------------------------------------------------------------------
PARAMS = dict(m_Q=0.5, m_L=0.08, l=1.0, J_Q=2.32e-3, l_Q=0.2, g=9.81)
HOVER_PER_ROTOR = (PARAMS["m_Q"] + PARAMS["m_L"]) * PARAMS["g"] / 2  # 2.8449 N

STATES = ["y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q"]
CALCULATED = ["y_Q", "z_Q", "dy_Q", "dz_Q", "T"]
REAL_OUTPUTS = STATES + CALCULATED
OUTPUTS = REAL_OUTPUTS + ["cable_slack"]
ANGLES = {"phi_L", "phi_Q"}

H = 0.01  # communication step
EPS_T = 1e-9  # margin for comparing grid times

ODE_TOL = dict(method="DOP853", rtol=1e-12, atol=1e-12)


def params_with(**overrides):
    p = dict(PARAMS)
    p.update(overrides)
    return p


# --------------------------------------------------------------------------------------------
# Input signals (functions of the grid time t_k -> (F1, F2))
# --------------------------------------------------------------------------------------------
def hover_input(t, m_L=PARAMS["m_L"]):
    f = (PARAMS["m_Q"] + m_L) * PARAMS["g"] / 2
    return f, f


def sinusoidal_input(t):
    """Smooth differential thrust (pitch excitation) plus a common-mode variation, around hover."""
    diff = 0.04 * math.sin(2 * math.pi * 1.0 * t)
    common = 0.4 * math.sin(2 * math.pi * 0.7 * t)
    return HOVER_PER_ROTOR + common - diff, HOVER_PER_ROTOR + common + diff


def slack_maneuver_input(t, t0=0.0):
    """Bang-bang pitch pulse: F2 = 10 N for 0.05 s then F1 = 10 N for 0.05 s (phi_Q -> ~2.155 rad,
    i.e. ~123 deg, dphi_Q -> 0), then equal thrusts 2 N + 2 N pushing the quadrotor down past the
    load: the cable goes slack (T would be < 0), the quadrotor flies beside the load and the cable
    becomes taut again with a jerk (~0.39 s after the start of the pulse)."""
    if t < t0 - EPS_T:
        return HOVER_PER_ROTOR, HOVER_PER_ROTOR
    if t < t0 + 0.05 - EPS_T:
        return 0.0, 10.0
    if t < t0 + 0.10 - EPS_T:
        return 10.0, 0.0
    return 2.0, 2.0


def free_fall_input(t):
    return 0.0, 0.0


# --------------------------------------------------------------------------------------------
# Simulation helpers
# --------------------------------------------------------------------------------------------
def grid(stop_time):
    n = int(round(stop_time / H))
    return np.arange(n + 1) * H


def input_table(ts, u_fn):
    table = np.zeros(len(ts), dtype=[("time", np.double), ("F1", np.double), ("F2", np.double)])
    table["time"] = ts
    u = np.array([u_fn(t) for t in ts], dtype=float)
    table["F1"], table["F2"] = u[:, 0], u[:, 1]
    return table


def held_inputs(times, table):
    """Thrusts the FMU holds over the step starting at each recorded time."""
    return np.column_stack([np.interp(times, table["time"], table["F1"]),
                            np.interp(times, table["time"], table["F2"])])


def run_fmu(unzipdir, md, stop_time, u_fn, start_values=None, relative_tolerance=None):
    ts = grid(stop_time)
    table = input_table(ts, u_fn)
    res = simulate_fmu(
        unzipdir,
        model_description=md,
        start_time=0.0,
        stop_time=stop_time,
        step_size=H,
        output_interval=H,  # for CS fmpy takes the communication step from output_interval
        relative_tolerance=relative_tolerance,
        start_values=dict(start_values or {}),
        input=table,
        output=OUTPUTS,
    )
    assert len(res) == len(ts), f"expected {len(ts)} samples, got {len(res)}"
    np.testing.assert_allclose(res["time"], ts, rtol=0, atol=1e-12)
    return res, table


def initial_state(start_values):
    return np.array([float(start_values.get(n, 0.0)) for n in STATES])


def angle_diff(a, b):
    return (np.asarray(a) - np.asarray(b) + np.pi) % (2 * np.pi) - np.pi


def assert_matches(res, ref, names, tol, what):
    """Compare FMU outputs with a reference, report the worst sample."""
    times = res["time"]
    for name in names:
        got = np.asarray(res[name], dtype=float)
        exp = np.asarray(ref[name], dtype=float)
        err = np.abs(angle_diff(got, exp)) if name in ANGLES else np.abs(got - exp)
        k = int(np.argmax(err))
        assert err[k] <= tol, (
            f"{what}: {name} differs from the reference by {err[k]:.3e} > {tol:g} at t={times[k]:.4f} "
            f"(FMU {got[k]!r}, reference {exp[k]!r})")


# --------------------------------------------------------------------------------------------
# Independent reference models (physics.md)
# --------------------------------------------------------------------------------------------
def taut_rhs(t, x, F1, F2, p):
    y_L, z_L, phi_L, phi_Q, dy_L, dz_L, dphi_L, dphi_Q = x
    F = F1 + F2
    a = (F * math.cos(phi_Q - phi_L) + p["m_Q"] * p["l"] * dphi_L ** 2) / (p["m_Q"] + p["m_L"])
    return [dy_L, dz_L, dphi_L, dphi_Q,
            -math.sin(phi_L) * a,
            math.cos(phi_L) * a - p["g"],
            F * math.sin(phi_Q - phi_L) / (p["m_Q"] * p["l"]),
            p["l_Q"] * (F2 - F1) / p["J_Q"]]


def taut_tension(x, F1, F2, p):
    _, _, phi_L, phi_Q, _, _, dphi_L, _ = x
    F = F1 + F2
    return p["m_L"] * (F * math.cos(phi_Q - phi_L) + p["m_Q"] * p["l"] * dphi_L ** 2) / (p["m_Q"] + p["m_L"])


def slack_rhs(t, s, F1, F2, p):
    """Slack state s = [y_L, z_L, y_Q, z_Q, phi_Q, dy_L, dz_L, dy_Q, dz_Q, dphi_Q]."""
    _, _, _, _, phi_Q, dy_L, dz_L, dy_Q, dz_Q, dphi_Q = s
    F = F1 + F2
    return [dy_L, dz_L, dy_Q, dz_Q, dphi_Q,
            0.0, -p["g"],
            -math.sin(phi_Q) * F / p["m_Q"],
            math.cos(phi_Q) * F / p["m_Q"] - p["g"],
            p["l_Q"] * (F2 - F1) / p["J_Q"]]


def taut_to_slack(x, p):
    y_L, z_L, phi_L, phi_Q, dy_L, dz_L, dphi_L, dphi_Q = x
    l = p["l"]
    return np.array([y_L, z_L, y_L - l * math.sin(phi_L), z_L + l * math.cos(phi_L), phi_Q,
                     dy_L, dz_L, dy_L - l * math.cos(phi_L) * dphi_L, dz_L - l * math.sin(phi_L) * dphi_L,
                     dphi_Q])


def cable_distance(s):
    return math.hypot(s[2] - s[0], s[3] - s[1])


def slack_to_taut(s, p):
    """Inelastic, momentum-conserving impulse along the cable, then back to taut coordinates."""
    y_L, z_L, y_Q, z_Q, phi_Q, dy_L, dz_L, dy_Q, dz_Q, dphi_Q = s
    e = np.array([y_Q - y_L, z_Q - z_L])
    e /= np.linalg.norm(e)
    v_L, v_Q = np.array([dy_L, dz_L]), np.array([dy_Q, dz_Q])
    v_rad = e @ (v_Q - v_L)
    impulse = v_rad * p["m_Q"] * p["m_L"] / (p["m_Q"] + p["m_L"])
    v_L = v_L + impulse / p["m_L"] * e
    v_Q = v_Q - impulse / p["m_Q"] * e
    phi_L = math.atan2(-e[0], e[1])
    tangent = np.array([-math.cos(phi_L), -math.sin(phi_L)])  # d q / d phi_L * (-1): v_Q - v_L = l dphi_L tangent
    dphi_L = tangent @ (v_Q - v_L) / p["l"]
    return np.array([y_L, z_L, phi_L, phi_Q, v_L[0], v_L[1], dphi_L, dphi_Q])


def reference_hybrid(x0, times, U, p, rigid=False):
    """Step-by-step reference integration with piecewise-constant thrusts U[k] on [t_k, t_k+1].

    Returns a dict of arrays named like the FMU outputs (T at t_k uses the thrusts of the step
    that ended at t_k, U[0] at t_0)."""
    n = len(times)
    out = {name: np.zeros(n) for name in OUTPUTS}
    mode, x = "taut", np.array(x0, dtype=float)
    s = None

    def record(k, u):
        if mode == "taut":
            y_L, z_L, phi_L, phi_Q, dy_L, dz_L, dphi_L, dphi_Q = x
            vals = dict(zip(STATES, x))
            vals.update(y_Q=y_L - p["l"] * math.sin(phi_L), z_Q=z_L + p["l"] * math.cos(phi_L),
                        dy_Q=dy_L - p["l"] * math.cos(phi_L) * dphi_L,
                        dz_Q=dz_L - p["l"] * math.sin(phi_L) * dphi_L,
                        T=taut_tension(x, u[0], u[1], p), cable_slack=0.0)
        else:
            y_L, z_L, y_Q, z_Q, phi_Q, dy_L, dz_L, dy_Q, dz_Q, dphi_Q = s
            ry, rz, vy, vz = y_Q - y_L, z_Q - z_L, dy_Q - dy_L, dz_Q - dz_L
            vals = dict(y_L=y_L, z_L=z_L, phi_L=math.atan2(-ry, rz), phi_Q=phi_Q, dy_L=dy_L, dz_L=dz_L,
                        dphi_L=(-rz * vy + ry * vz) / (ry * ry + rz * rz), dphi_Q=dphi_Q,
                        y_Q=y_Q, z_Q=z_Q, dy_Q=dy_Q, dz_Q=dz_Q, T=0.0, cable_slack=1.0)
        for name, v in vals.items():
            out[name][k] = v

    record(0, U[0])
    for k in range(n - 1):
        F1, F2 = U[k]
        t, t_end = times[k], times[k + 1]
        guard = 0
        while t < t_end:
            guard += 1
            assert guard < 100, "reference: too many mode switches in one step"
            if mode == "taut":
                # a thrust jump at t_k can make the tension negative at once
                if not rigid and taut_tension(x, F1, F2, p) < -1e-12:
                    mode, s = "slack", taut_to_slack(x, p)
                    continue

                def ev_taut(tt, xx, *args):
                    return taut_tension(xx, F1, F2, p)

                ev_taut.terminal, ev_taut.direction = True, -1
                sol = solve_ivp(taut_rhs, (t, t_end), x, args=(F1, F2, p),
                                events=None if rigid else ev_taut, **ODE_TOL)
                assert sol.success, sol.message
                if sol.status == 1:
                    t, x = sol.t_events[0][0], sol.y_events[0][0]
                    mode, s = "slack", taut_to_slack(x, p)
                else:
                    t, x = t_end, sol.y[:, -1]
            else:
                # (only a genuinely separating velocity: not the round-off left by a switch to slack)
                if cable_distance(s) >= p["l"] and \
                        np.dot([s[2] - s[0], s[3] - s[1]], [s[7] - s[5], s[8] - s[6]]) > 1e-9:
                    mode, x = "taut", slack_to_taut(s, p)
                    continue

                def ev_slack(tt, ss, *args):
                    return cable_distance(ss) - p["l"]

                ev_slack.terminal, ev_slack.direction = True, 1
                sol = solve_ivp(slack_rhs, (t, t_end), s, args=(F1, F2, p), events=ev_slack, **ODE_TOL)
                assert sol.success, sol.message
                if sol.status == 1:
                    t, s = sol.t_events[0][0], sol.y_events[0][0]
                    mode, x = "taut", slack_to_taut(s, p)
                else:
                    t, s = t_end, sol.y[:, -1]
        record(k + 1, U[k])
    return out


def reference_taut(x0, times, U, p):
    return reference_hybrid(x0, times, U, p, rigid=True)


# --------------------------------------------------------------------------------------------
# Direct FMI 2.0 access (reset, FMU state, several instances)
# --------------------------------------------------------------------------------------------
class Plant:
    """Thin wrapper around fmpy's FMU2Slave; records [REAL_OUTPUTS..., cable_slack] per sample."""

    def __init__(self, unzipdir, md, instance_name):
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.type = {v.name: v.type for v in md.modelVariables}
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=instance_name)
        self.fmu.instantiate()
        self.alive = True
        self.real_vrs = [self.vr[n] for n in REAL_OUTPUTS]
        self.bool_vrs = [self.vr["cable_slack"]]
        self.input_vrs = [self.vr["F1"], self.vr["F2"]]

    def set(self, values):
        for name, value in (values or {}).items():
            if self.type[name] == "Boolean":
                self.fmu.setBoolean([self.vr[name]], [bool(value)])
            else:
                self.fmu.setReal([self.vr[name]], [float(value)])

    def initialize(self, start_values=None, u0=(HOVER_PER_ROTOR, HOVER_PER_ROTOR), tolerance=None):
        self.fmu.setupExperiment(tolerance=tolerance, startTime=0.0)
        self.set(start_values)
        self.fmu.enterInitializationMode()
        self.fmu.setReal(self.input_vrs, list(u0))
        self.fmu.exitInitializationMode()

    def outputs(self):
        return np.array(self.fmu.getReal(self.real_vrs) + [float(bool(b)) for b in self.fmu.getBoolean(self.bool_vrs)])

    def run(self, k0, k1, u_fn):
        """doStep from t_k0 to t_k1 with inputs u_fn(t_k) held on each step; returns the outputs at
        t_k0+1 .. t_k1."""
        rows = []
        for k in range(k0, k1):
            t = k * H
            self.fmu.setReal(self.input_vrs, list(u_fn(t)))
            self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)
            rows.append(self.outputs())
        return np.array(rows)

    def free(self):
        if self.alive:
            self.alive = False
            try:
                self.fmu.terminate()
            finally:
                self.fmu.freeInstance()


def as_record(rows, times):
    """Rows from Plant.run -> dict like a simulate_fmu result (for assert_matches)."""
    rec = {"time": np.asarray(times)}
    for i, name in enumerate(OUTPUTS):
        rec[name] = rows[:, i]
    return rec


@pytest.fixture
def plants(plant_unzipdir, plant_model_description):
    """Factory of Plant instances, all freed at teardown."""
    made = []

    def make(name):
        p = Plant(plant_unzipdir, plant_model_description, name)
        made.append(p)
        return p

    yield make
    for p in made:
        p.free()


# ============================================================================================
# 1-2. Static conformance
# ============================================================================================
def test_validate_fmu(plant_fmu):
    problems = validate_fmu(str(plant_fmu))
    assert problems == [], "fmpy.validate_fmu found problems:\n" + "\n".join(problems)


from fmu_checks import run_fmutool_check  # noqa: E402


def test_fmutool_check(fmutool_exe, plant_fmu, tmp_path):
    rc, records, unparsed, text = run_fmutool_check(fmutool_exe, plant_fmu, tmp_path)
    print(text)
    errors = [msg for level, msg in records if level in ("ERROR", "CRITICAL")]
    assert not errors, "fmutool -check reported errors:\n" + "\n".join(errors)
    assert not unparsed, "unexpected fmutool output (traceback?):\n" + "\n".join(unparsed)
    assert rc == 0, f"fmutool -check exited with status {rc}:\n{text}"
    messages = [msg for _, msg in records]
    assert any("seems to be compliant with FMI-2.0" in m for m in messages), text
    assert any("No semantic error against the FMI-2 standard" in m for m in messages), text
    assert list(tmp_path.iterdir()) == [], "fmutool -check must not write files"


def test_fmutool_check_detects_broken_copy(fmutool_exe, plant_fmu, tmp_path):
    """Self-check of the parsing above: a copy with a bad causality and GUID must be rejected."""
    broken = tmp_path / "broken.fmu"
    with zipfile.ZipFile(plant_fmu) as src, zipfile.ZipFile(broken, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            data = src.read(item.filename)
            if item.filename == "modelDescription.xml":
                xml = data.decode("utf-8")
                assert 'causality="input"' in xml
                xml = xml.replace('causality="input"', 'causality="inptu"', 1)
                xml = re.sub(r'guid="[^"]*"', 'guid=""', xml, count=1)
                data = xml.encode("utf-8")
            dst.writestr(item, data)
    rc, records, unparsed, text = run_fmutool_check(fmutool_exe, broken, tmp_path)
    errors = [msg for level, msg in records if level in ("ERROR", "CRITICAL")]
    assert errors, f"fmutool did not flag the broken copy:\n{text}"
    assert any("inptu" in e for e in errors), text
    assert rc != 0, text


def test_model_description_interface(plant_model_description):
    md = plant_model_description
    assert md.fmiVersion == "2.0"
    assert md.coSimulation is not None, "must be a Co-Simulation FMU"
    assert md.coSimulation.canGetAndSetFMUstate, "canGetAndSetFMUstate must be true"
    assert md.coSimulation.canSerializeFMUstate, "canSerializeFMUstate must be true"
    vars_ = {v.name: v for v in md.modelVariables}
    expected_params = dict(PARAMS, rtol=1e-6)
    for name, value in expected_params.items():
        v = vars_[name]
        assert (v.type, v.causality, v.variability) == ("Real", "parameter", "fixed"), name
        assert float(v.start) == pytest.approx(value, rel=1e-12), name
    v = vars_["rigid_rod"]
    assert (v.type, v.causality, v.variability) == ("Boolean", "parameter", "fixed")
    assert v.start in (False, "false", "0", 0)
    for name in ("F1", "F2"):
        v = vars_[name]
        assert (v.type, v.causality) == ("Real", "input"), name
        assert float(v.start) == pytest.approx(HOVER_PER_ROTOR, abs=1e-12), name
    for name in STATES:
        v = vars_[name]
        assert (v.type, v.causality, v.initial) == ("Real", "output", "exact"), name
        assert v.start is not None, name
    for name in CALCULATED:
        v = vars_[name]
        assert (v.type, v.causality) == ("Real", "output"), name
        assert v.initial in (None, "calculated"), name
    v = vars_["cable_slack"]
    assert (v.type, v.causality) == ("Boolean", "output")


# ============================================================================================
# 3. Hover equilibrium
# ============================================================================================
@pytest.mark.parametrize("start", [{}, {"y_L": 1.0, "z_L": 2.0}], ids=["origin", "y1_z2"])
def test_hover_is_an_equilibrium(plant_unzipdir, plant_model_description, start):
    res, _ = run_fmu(plant_unzipdir, plant_model_description, 10.0, hover_input, start_values=start)
    x0 = initial_state(start)
    for i, name in enumerate(STATES):
        err = np.abs(res[name] - x0[i])
        k = int(np.argmax(err))
        assert err[k] <= 1e-9, f"hover: {name} drifted to {res[name][k]!r} at t={res['time'][k]:.2f}"
    p = PARAMS
    np.testing.assert_allclose(res["y_Q"], x0[0], rtol=0, atol=1e-9)
    np.testing.assert_allclose(res["z_Q"], x0[1] + p["l"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(res["dy_Q"], 0.0, rtol=0, atol=1e-9)
    np.testing.assert_allclose(res["dz_Q"], 0.0, rtol=0, atol=1e-9)
    np.testing.assert_allclose(res["T"], p["m_L"] * p["g"], rtol=0, atol=1e-9)
    assert not res["cable_slack"].any()


# ============================================================================================
# 4. Taut dynamics against an independent integration
# ============================================================================================
def test_taut_dynamics_match_reference(plant_unzipdir, plant_model_description):
    res, table = run_fmu(plant_unzipdir, plant_model_description, 3.0, sinusoidal_input,
                         relative_tolerance=1e-10)
    U = held_inputs(res["time"], table)
    ref = reference_taut(np.zeros(8), res["time"], U, PARAMS)
    # the taut model is valid only with positive tension, and the excitation must be non-trivial
    assert ref["T"].min() > 0.1, f"test design: reference tension min {ref['T'].min()}"
    assert np.abs(ref["phi_Q"]).max() > 0.1 and np.abs(ref["y_L"]).max() > 0.01
    assert (res["T"] > 0).all(), f"tension not positive: min {res['T'].min()} at t={res['time'][np.argmin(res['T'])]}"
    assert not res["cable_slack"].any()
    assert_matches(res, ref, REAL_OUTPUTS, 1e-6, "sinusoidal thrust, taut")


# ============================================================================================
# 5. Slack cable maneuver
# ============================================================================================
SLACK_STOP = 1.5


@pytest.fixture(scope="module")
def slack_run(plant_unzipdir, plant_model_description):
    return run_fmu(plant_unzipdir, plant_model_description, SLACK_STOP, slack_maneuver_input,
                   relative_tolerance=1e-10)


def slack_flags(res):
    return np.asarray(res["cable_slack"]).astype(bool)


def test_slack_goes_slack_and_taut_again(slack_run):
    res, _ = slack_run
    slack = slack_flags(res)
    t = res["time"]
    assert slack.any(), "cable_slack never became true in the slack maneuver " \
                        f"(min T {res['T'].min()}, max |phi_Q - phi_L| {np.abs(angle_diff(res['phi_Q'], res['phi_L'])).max()})"
    first = int(np.argmax(slack))
    assert (~slack[first:]).any(), f"cable went slack at t~{t[first]} but never became taut again"
    # tension: zero when slack, non-negative when taut
    assert np.abs(res["T"][slack]).max() < 1e-12, "T must be 0 while slack"
    assert res["T"][~slack].min() >= -1e-9, f"negative tension {res['T'][~slack].min()} with a taut cable"


def test_slack_load_is_ballistic(slack_run):
    res, _ = slack_run
    slack = slack_flags(res)
    g = PARAMS["g"]
    pairs = np.flatnonzero(slack[:-1] & slack[1:])
    assert len(pairs) >= 5, "test design: expected several consecutive slack samples"
    for k in pairs:
        t = res["time"][k]
        dy, dz = res["dy_L"][k], res["dz_L"][k]
        checks = {
            "dy_L": (res["dy_L"][k + 1], dy),
            "dz_L": (res["dz_L"][k + 1], dz - g * H),
            "y_L": (res["y_L"][k + 1], res["y_L"][k] + dy * H),
            "z_L": (res["z_L"][k + 1], res["z_L"][k] + dz * H - 0.5 * g * H * H),
        }
        for name, (got, exp) in checks.items():
            assert abs(got - exp) <= 1e-9, \
                f"slack load not ballistic on step t={t:.2f}->{t + H:.2f}: {name} {got!r} expected {exp!r}"


def test_slack_geometry(slack_run):
    res, _ = slack_run
    slack = slack_flags(res)
    l = PARAMS["l"]
    ry, rz = res["y_Q"] - res["y_L"], res["z_Q"] - res["z_L"]
    d = np.hypot(ry, rz)
    k = int(np.argmax(d))
    assert d[k] <= l + 1e-9, f"load-quadrotor distance {d[k]!r} exceeds l at t={res['time'][k]}"
    assert np.abs(d[~slack] - l).max() <= 1e-9, "taut cable must have length l"
    assert d[slack].min() < l - 1e-3, "test design: the slack phase must shorten the distance"
    # while slack, phi_L is the angle of the load->quadrotor line, dphi_L its rate
    phi, dphi = res["phi_L"][slack], res["dphi_L"][slack]
    np.testing.assert_allclose(ry[slack], -d[slack] * np.sin(phi), rtol=0, atol=1e-9)
    np.testing.assert_allclose(rz[slack], d[slack] * np.cos(phi), rtol=0, atol=1e-9)
    vy, vz = (res["dy_Q"] - res["dy_L"])[slack], (res["dz_Q"] - res["dz_L"])[slack]
    np.testing.assert_allclose(dphi, (-rz[slack] * vy + ry[slack] * vz) / d[slack] ** 2, rtol=0, atol=1e-8)


def external_impulse(phi_Q0, dphi_Q0, F1, F2, h, p):
    """Integral over one step of F b(phi_Q(t)) - (m_Q + m_L) g e_z, b = (-sin, cos)."""
    F = F1 + F2
    alpha = p["l_Q"] * (F2 - F1) / p["J_Q"]

    def phi(t):
        return phi_Q0 + dphi_Q0 * t + 0.5 * alpha * t * t

    iy, _ = quad(lambda t: -math.sin(phi(t)), 0.0, h, epsabs=1e-15, epsrel=1e-13, limit=200)
    iz, _ = quad(lambda t: math.cos(phi(t)), 0.0, h, epsabs=1e-15, epsrel=1e-13, limit=200)
    return np.array([F * iy, F * iz - (p["m_Q"] + p["m_L"]) * p["g"] * h])


def check_momentum_balance(res, table, p, tol=1e-6):
    """Returns the indices of the re-tautening steps; asserts the balance on every step."""
    U = held_inputs(res["time"], table)
    m_Q, m_L = p["m_Q"], p["m_L"]
    mom = np.column_stack([m_Q * res["dy_Q"] + m_L * res["dy_L"], m_Q * res["dz_Q"] + m_L * res["dz_L"]])
    n = len(res)
    for k in range(n - 1):
        F1, F2 = U[k]
        alpha = p["l_Q"] * (F2 - F1) / p["J_Q"]
        phi0, dphi0 = res["phi_Q"][k], res["dphi_Q"][k]
        t = res["time"][k]
        # pitch is decoupled: exact quadratic polynomial on each step
        assert abs(angle_diff(res["phi_Q"][k + 1], phi0 + dphi0 * H + 0.5 * alpha * H * H)) <= 1e-9, \
            f"phi_Q not consistent with M/J_Q on step t={t:.2f}"
        assert abs(res["dphi_Q"][k + 1] - (dphi0 + alpha * H)) <= 1e-9, \
            f"dphi_Q not consistent with M/J_Q on step t={t:.2f}"
        dp = mom[k + 1] - mom[k]
        expected = external_impulse(phi0, dphi0, F1, F2, H, p)
        err = np.abs(dp - expected).max()
        assert err <= tol, (f"momentum balance violated on step t={t:.2f}->{t + H:.2f}: "
                            f"dp={dp}, integral of external forces={expected}, error {err:.3e}; "
                            f"cable_slack {res['cable_slack'][k]}->{res['cable_slack'][k + 1]}")


def test_slack_momentum_balance_across_jerk(slack_run):
    res, table = slack_run
    p = PARAMS
    slack = slack_flags(res)
    check_momentum_balance(res, table, p)
    jerks = np.flatnonzero(slack[:-1] & ~slack[1:])
    assert len(jerks) >= 1, "no re-tautening step found"
    g = p["g"]
    for k in jerks:
        # the cable impulse must really act on the load in the jerk step (not ballistic)
        dv = np.array([res["dy_L"][k + 1] - res["dy_L"][k], res["dz_L"][k + 1] - res["dz_L"][k] + g * H])
        assert np.hypot(*dv) > 0.1, f"no visible cable impulse on the load at t={res['time'][k]:.2f}: {dv}"


def test_slack_maneuver_matches_hybrid_reference(slack_run):
    res, table = slack_run
    U = held_inputs(res["time"], table)
    ref = reference_hybrid(np.zeros(8), res["time"], U, PARAMS)
    ref_slack = ref["cable_slack"].astype(bool)
    got_slack = slack_flags(res)
    bad = np.flatnonzero(ref_slack != got_slack)
    assert len(bad) == 0, (f"cable_slack differs from the hybrid reference at t={res['time'][bad][:5]} "
                           f"(reference slack intervals start {res['time'][np.flatnonzero(np.diff(ref_slack.astype(int)))]})")
    assert_matches(res, ref, REAL_OUTPUTS, 1e-6, "slack maneuver vs hybrid reference")


# ============================================================================================
# 6. Free fall: no chatter
# ============================================================================================
def test_free_fall_does_not_chatter(plant_unzipdir, plant_model_description):
    res, _ = run_fmu(plant_unzipdir, plant_model_description, 1.0, free_fall_input)
    t = res["time"]
    g = PARAMS["g"]
    assert not slack_flags(res).any(), \
        f"cable_slack became true in free fall at t={t[slack_flags(res)][:5]} (T = 0 exactly: must stay taut)"
    assert np.abs(res["T"]).max() <= 1e-12, f"T in free fall: max |T| = {np.abs(res['T']).max()}"
    np.testing.assert_allclose(res["z_L"], -0.5 * g * t ** 2, rtol=0, atol=1e-9)
    np.testing.assert_allclose(res["dz_L"], -g * t, rtol=0, atol=1e-9)
    np.testing.assert_allclose(res["z_Q"], PARAMS["l"] - 0.5 * g * t ** 2, rtol=0, atol=1e-9)
    for name in ("y_L", "phi_L", "phi_Q", "dy_L", "dphi_L", "dphi_Q", "y_Q", "dy_Q"):
        assert np.abs(res[name]).max() <= 1e-12, f"{name} must stay 0 in free fall, max {np.abs(res[name]).max()}"


# ============================================================================================
# 7. Rigid rod: never slack, tension may be negative
# ============================================================================================
def test_rigid_rod_never_slack(plant_unzipdir, plant_model_description):
    res, table = run_fmu(plant_unzipdir, plant_model_description, SLACK_STOP, slack_maneuver_input,
                         start_values={"rigid_rod": True}, relative_tolerance=1e-10)
    assert not slack_flags(res).any(), "rigid rod must never be slack"
    k = int(np.argmin(res["T"]))
    assert res["T"][k] < -0.1, f"rigid rod: tension should become clearly negative, min T {res['T'][k]}"
    d = np.hypot(res["y_Q"] - res["y_L"], res["z_Q"] - res["z_L"])
    assert np.abs(d - PARAMS["l"]).max() <= 1e-9
    U = held_inputs(res["time"], table)
    ref = reference_taut(np.zeros(8), res["time"], U, PARAMS)
    assert_matches(res, ref, REAL_OUTPUTS, 1e-6, "rigid rod vs taut reference")


# ============================================================================================
# 8. fmi2Reset and FMU state
# ============================================================================================
RUN1_START = {"m_L": 0.1, "rtol": 1e-3, "y_L": 0.3, "z_L": -0.2}
RUN2_START = {"y_L": 1.0, "z_L": 2.0, "phi_L": 0.05, "dy_L": 0.1}
N_1S = int(round(1.0 / H))


def test_reset_then_reuse_equals_fresh_instance(plants):
    a = plants("reused")
    # run 1: non-default parameters, ends with a slack cable (pulse at t=0.7)
    a.initialize(RUN1_START, u0=slack_maneuver_input(0.0, t0=0.7))
    rows1 = a.run(0, N_1S, lambda t: slack_maneuver_input(t, t0=0.7))
    assert rows1[-1, -1] == 1.0, "test design: run 1 should end with a slack cable"
    a.fmu.reset()
    a.initialize(RUN2_START, u0=slack_maneuver_input(0.0))
    first2 = a.outputs()
    rows2 = a.run(0, N_1S, slack_maneuver_input)

    fresh = plants("fresh")
    fresh.initialize(RUN2_START, u0=slack_maneuver_input(0.0))
    first_fresh = fresh.outputs()
    rows_fresh = fresh.run(0, N_1S, slack_maneuver_input)

    assert np.array_equal(first2, first_fresh), f"after reset: initial outputs {first2} vs fresh {first_fresh}"
    assert np.abs(rows1 - rows2).max() > 1e-3, "test design: the two runs should differ"
    diff = np.flatnonzero((rows2 != rows_fresh).any(axis=1))
    assert len(diff) == 0, (f"run after fmi2Reset differs from a fresh instance from t={(diff[0] + 1) * H:.2f}: "
                            f"{dict(zip(OUTPUTS, rows2[diff[0]]))} vs {dict(zip(OUTPUTS, rows_fresh[diff[0]]))}")


@pytest.mark.parametrize("t_save", [0.3, 0.5], ids=["save_while_slack", "save_while_taut"])
def test_fmu_state_roundtrip(plants, t_save):
    k_save = int(round(t_save / H))
    a = plants("state")
    a.initialize(RUN2_START, u0=slack_maneuver_input(0.0))
    a.run(0, k_save, slack_maneuver_input)
    at_save = a.outputs()
    state = a.fmu.getFMUstate()
    blob = a.fmu.serializeFMUstate(state)
    assert isinstance(blob, bytes) and len(blob) > 0
    cont = a.run(k_save, N_1S, slack_maneuver_input)

    a.fmu.setFMUstate(state)
    assert np.array_equal(a.outputs(), at_save), "outputs after setFMUstate differ from the saved point"
    again = a.run(k_save, N_1S, slack_maneuver_input)
    assert np.array_equal(cont, again), "continuation after setFMUstate differs"

    restored = a.fmu.deSerializeFMUstate(blob)
    a.fmu.setFMUstate(restored)
    assert np.array_equal(a.outputs(), at_save), "outputs after deSerialize/setFMUstate differ"
    again2 = a.run(k_save, N_1S, slack_maneuver_input)
    assert np.array_equal(cont, again2), "continuation after deSerializeFMUstate differs"
    a.fmu.freeFMUstate(restored)
    a.fmu.freeFMUstate(state)

    # the serialized state also restores into another, initialized instance
    b = plants("state_other")
    b.initialize()
    other = b.fmu.deSerializeFMUstate(blob)
    b.fmu.setFMUstate(other)
    b.fmu.freeFMUstate(other)
    assert np.array_equal(b.outputs(), at_save)
    assert np.array_equal(b.run(k_save, N_1S, slack_maneuver_input), cont), \
        "serialized state restored in another instance gives a different continuation"
    if t_save == 0.3:
        assert at_save[-1] == 1.0, "test design: t=0.3 should be in the slack phase"


# ============================================================================================
# 9. Two instances side by side
# ============================================================================================
def test_two_instances_are_independent(plants):
    m_L_b = 0.2
    starts = {"a": {}, "b": {"m_L": m_L_b}}
    both = {name: plants(f"side_by_side_{name}") for name in starts}
    for name, plant in both.items():
        plant.initialize(starts[name], u0=slack_maneuver_input(0.0), tolerance=1e-10)
    rows = {name: [] for name in starts}
    for k in range(N_1S):  # interleaved stepping
        for name, plant in both.items():
            rows[name].append(plant.run(k, k + 1, slack_maneuver_input)[0])
    rows = {name: np.array(r) for name, r in rows.items()}

    times = np.arange(1, N_1S + 1) * H
    assert np.abs(rows["a"] - rows["b"]).max() > 1e-3, "instances with different m_L gave the same result"
    for name, start in starts.items():
        alone = plants(f"alone_{name}")
        alone.initialize(start, u0=slack_maneuver_input(0.0), tolerance=1e-10)
        rows_alone = alone.run(0, N_1S, slack_maneuver_input)
        alone.free()
        diff = np.flatnonzero((rows[name] != rows_alone).any(axis=1))
        assert len(diff) == 0, f"instance {name} differs from a single-instance run from t={times[diff[0]]:.2f}"
        # and each one is physically right for its own m_L
        ts = np.arange(N_1S + 1) * H
        U = np.array([slack_maneuver_input(t) for t in ts])
        ref = reference_hybrid(np.zeros(8), ts, U, params_with(**{k: v for k, v in start.items()}))
        ref_after = {n: ref[n][1:] for n in OUTPUTS}
        assert_matches(as_record(rows[name], times), ref_after, OUTPUTS, 1e-6, f"instance {name} (m_L={start.get('m_L', PARAMS['m_L'])})")
