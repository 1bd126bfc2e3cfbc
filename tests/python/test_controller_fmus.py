"""FMI 2.0 Co-Simulation tests for the tracking controllers LqrTracker.fmu and MpcTracker.fmu,
alone and in closed loop with QuadLoadPlant.fmu, driven through fmpy's FMU2Slave; and for the
plain quadrotor's QuadrotorLqr.fmu and QuadrotorMpc.fmu with QuadrotorPlant.fmu (section 4:
conformance, interface, closed loops judged against an independent reference model).

The controllers embed the window scenario's planned reference (resources/reference.csv): a
flight of about 3.2 s of the load from (y_L, z_L) = (0, 0) to (6, 0), at rest at both ends.
The closed loops fly 5 s (the reset and instance tests shorter) with a 10 ms communication
step, the default sample_period.

Master algorithms (H = 10 ms, t_k = k H):
  Gauss-Seidel   x_k = plant outputs -> controller inputs -> read F1, F2 -> plant inputs ->
                 doStep both.  The command applied on [t_k, t_k+1) is computed from x_k.
  Jacobi         read every output first (plant x_k, controller F1, F2), then set every input,
                 then doStep both.  The controller's command read at t_k was computed at t_k-1
                 from x_k-1, so each command is applied one step later.

Reference (control/src/reference.rs): at sample time t the reference state is one classic RK4
step of the taut model (with the controller's own parameters) from the last knot at or before
t, with that knot's input; after the last knot it is the final state.  The check below uses an
independent implementation of the taut equations (as in test_plant_fmu.py):
    a       = (F cos(phi_Q - phi_L) + m_Q l dphi_L^2) / (m_Q + m_L)
    ddy_L   = -sin(phi_L) a,   ddz_L = cos(phi_L) a - g
    ddphi_L = F sin(phi_Q - phi_L) / (m_Q l),   ddphi_Q = l_Q (F2 - F1) / J_Q
"""
import csv
import itertools
import math
import re
import shutil
import subprocess
from ctypes import byref
from pathlib import Path

import numpy as np
import pytest
from fmpy import calloc, free
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
from fmpy.logging import addLoggerProxy
from fmpy.validation import validate_fmu
from conftest import built_fmu, model_description_of

# --------------------------------------------------------------------------------------------
# Constants
# --------------------------------------------------------------------------------------------
STATES = ["y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q"]
CONTROLLERS = ["LqrTracker", "MpcTracker"]
QUADROTOR_CONTROLLERS = ["QuadrotorLqr", "QuadrotorMpc"]
PARAMS = dict(m_Q=0.5, m_L=0.08, l=1.0, J_Q=2.32e-3, l_Q=0.2, g=9.81)

H = 0.01  # communication step = default sample_period
FLIGHT = 5.0  # seconds of every closed loop
GOAL = np.array([6.0, 0.0])
F_MIN, F_MAX = 0.0, 5.7  # default thrust limits of the controllers
F_MAX_TIGHT = 3.8  # test 3

# Convergence thresholds (load position at t = 5 s against the goal)
GS_FINAL_TOL = 0.02
JACOBI_FINAL_TOL = 0.05
DETUNED_FINAL_TOL = 0.05


# --------------------------------------------------------------------------------------------
# Logging: one logger for every instance, routed by instance name
# --------------------------------------------------------------------------------------------
# fmpy's native logger proxy (which formats the FMU's printf-style messages) keeps one Python
# target for the whole process: once installed, this logger also receives the messages of
# instances made with fmpy's default callbacks, so it prints every message exactly as fmpy's
# default logger does, and records it by instance name.
LOG = {}
_LOG_CALLBACKS = None


def _log_message(env, instance_name, status, category, message):
    name = instance_name.decode("utf-8", "replace") if instance_name else ""
    text = message.decode("utf-8", "replace") if message else ""
    label = ["OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING"][status] if 0 <= status <= 5 else str(status)
    print(f"[{label}] {text}")
    LOG.setdefault(name, []).append((status, category.decode("utf-8", "replace") if category else "", text))


def log_callbacks():
    global _LOG_CALLBACKS
    if _LOG_CALLBACKS is None:
        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(_log_message)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(byref(cb))
        _LOG_CALLBACKS = cb  # kept alive for the whole process (the proxy points at it)
    return _LOG_CALLBACKS


_instance_numbers = itertools.count()


# --------------------------------------------------------------------------------------------
# Direct FMI 2.0 access
# --------------------------------------------------------------------------------------------
class Unit:
    """Thin wrapper around fmpy's FMU2Slave: values by name, whatever their type."""

    def __init__(self, unzipdir, md, label):
        self.md = md
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.type = {v.name: v.type for v in md.modelVariables}
        self.name = f"{label}#{next(_instance_numbers)}"
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=self.name)
        self.fmu.instantiate(callbacks=log_callbacks())
        self.alive = True
        self.stepping = False  # initialized and no call failed: fmi2Terminate is allowed

    # values ---------------------------------------------------------------------------------
    def set(self, values):
        for name, value in (values or {}).items():
            vr, kind = [self.vr[name]], self.type[name]
            if kind == "Real":
                self.fmu.setReal(vr, [float(value)])
            elif kind == "Integer":
                self.fmu.setInteger(vr, [int(value)])
            elif kind == "Boolean":
                self.fmu.setBoolean(vr, [bool(value)])
            elif kind == "String":
                self.fmu.setString(vr, [str(value)])
            else:
                raise AssertionError(f"{name}: unexpected type {kind}")

    def set_reals(self, names, values):
        self.fmu.setReal([self.vr[n] for n in names], [float(v) for v in values])

    def reals(self, names):
        return np.array(self.fmu.getReal([self.vr[n] for n in names]))

    def integers(self, names):
        return np.array(self.fmu.getInteger([self.vr[n] for n in names]))

    def has(self, name):
        return name in self.vr

    # life cycle -----------------------------------------------------------------------------
    def initialize(self, params=None, inputs=None):
        """setupExperiment(0) -> parameters -> init mode -> inputs -> exitInitializationMode."""
        self.fmu.setupExperiment(startTime=0.0)
        self.set(params)
        self.fmu.enterInitializationMode()
        self.set(inputs)
        self.fmu.exitInitializationMode()
        self.stepping = True

    def step(self, t, h=H):
        try:
            self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        except Exception:
            self.stepping = False
            raise

    def reset(self):
        self.stepping = False
        self.fmu.reset()

    def messages(self, min_status=0):
        return [m for s, _, m in LOG.get(self.name, []) if s >= min_status]

    def free(self):
        if self.alive:
            self.alive = False
            try:
                if self.stepping:
                    self.fmu.terminate()
            finally:
                self.fmu.freeInstance()


@pytest.fixture
def units(plant_unzipdir, plant_model_description, controller_unzipdirs, controller_model_descriptions):
    """Factory of Unit instances ("QuadLoadPlant", "LqrTracker", "MpcTracker"), freed at teardown."""
    made = []
    dirs = dict(controller_unzipdirs, QuadLoadPlant=plant_unzipdir)
    mds = dict(controller_model_descriptions, QuadLoadPlant=plant_model_description)

    def make(fmu_name, label=None):
        u = Unit(dirs[fmu_name], mds[fmu_name], label or fmu_name)
        made.append(u)
        return u

    yield make
    for u in made:
        u.free()


# --------------------------------------------------------------------------------------------
# Closed loop
# --------------------------------------------------------------------------------------------
class Flight:
    """Samples k = 0 .. n-1 at t_k (what the master saw at t_k) plus the final plant state."""

    def __init__(self, name, goal=GOAL):
        self.name = name
        self.goal = np.asarray(goal)
        self.t, self.x, self.u, self.ref, self.err = [], [], [], [], []
        self.qp_iterations, self.fallback_count, self.qp_solve_time, self.qp_path = [], [], [], []

    def finish(self, x_final):
        for attr in ("t", "x", "u", "ref", "err", "qp_iterations", "fallback_count", "qp_solve_time", "qp_path"):
            setattr(self, attr, np.array(getattr(self, attr)))
        self.x_final = np.asarray(x_final)
        self.final_error = float(np.hypot(*(self.x_final[:2] - self.goal)))
        return self

    def rms_error(self):
        """RMS of the load position error |(y_L, z_L) - (y_L_ref, z_L_ref)| over the samples
        (Gauss-Seidel: both taken at the same sample instant)."""
        e = np.hypot(self.x[:, 0] - self.ref[:, 0], self.x[:, 1] - self.ref[:, 1])
        return float(np.sqrt(np.mean(e ** 2)))

    def describe(self):
        return (f"{self.name}: final tracked position ({self.x_final[0]:.5f}, {self.x_final[1]:.5f}), "
                f"error {self.final_error:.3e} m, thrusts in [{self.u.min():.4f}, {self.u.max():.4f}] N")


def fly(plant, ctrl, seconds=FLIGHT, scheme="gauss-seidel", plant_params=None, ctrl_params=None,
        states=STATES, position_ref=("y_L_ref", "z_L_ref"), goal=GOAL):
    """Initializes plant and controller (the controller gets the plant's initial state as its
    inputs) and flies the closed loop; returns a Flight. `states` are the measured states (the
    first two the tracked position), `position_ref` the controller's outputs of the reference's
    tracked position: the load vehicle's by default."""
    assert scheme in ("gauss-seidel", "jacobi")
    plant.initialize(plant_params)
    ctrl.initialize(ctrl_params, inputs=dict(zip(states, plant.reals(states))))
    mpc = ctrl.has("qp_iterations")
    f = Flight(f"{ctrl.md.modelName} ({scheme})", goal)
    for k in range(int(round(seconds / H))):
        t = k * H
        x = plant.reals(states)
        if scheme == "gauss-seidel":
            ctrl.set_reals(states, x)
            u = ctrl.reals(["F1", "F2"])
        else:
            u = ctrl.reals(["F1", "F2"])  # held command, computed at t_k-1 from x_k-1
            ctrl.set_reals(states, x)
        ref = ctrl.reals([*position_ref, "tracking_error"])
        f.t.append(t)
        f.x.append(x)
        f.u.append(u)
        f.ref.append(ref[:2])
        f.err.append(ref[2])
        if mpc:
            it, fb, path = ctrl.integers(["qp_iterations", "fallback_count", "qp_path"])
            f.qp_iterations.append(it)
            f.fallback_count.append(fb)
            f.qp_path.append(path)
            f.qp_solve_time.append(ctrl.reals(["qp_solve_time"])[0])
        plant.set_reals(["F1", "F2"], u)
        ctrl.step(t)
        plant.step(t)
    return f.finish(plant.reals(states))


def assert_thrusts_within(f, lo, hi):
    u = f.u
    bad = np.flatnonzero((u < lo).any(axis=1) | (u > hi).any(axis=1))
    assert len(bad) == 0, (f"{f.name}: thrust command outside [{lo}, {hi}] N at t={f.t[bad[0]]:.2f}: "
                           f"{u[bad[0]]} ({len(bad)} samples; range [{u.min()!r}, {u.max()!r}])")


def assert_mpc_healthy(f):
    fb = f.fallback_count
    assert fb.max() == 0, (f"{f.name}: the QP failed (fallback_count = {fb.max()}, first at "
                           f"t={f.t[np.argmax(fb > 0)]:.2f})")
    # qp_path: 0 unconstrained optimum (no iterations), 1 guessed bounds, 2 dual active set,
    # 3 softened rows, 4 Clarabel; 5 would be a fallback.
    path, it = f.qp_path, f.qp_iterations
    assert ((path >= 0) & (path <= 4)).all(), f"{f.name}: qp_path outside 0..4: {sorted(set(path.tolist()))}"
    iterative = path > 0
    assert (it[iterative] > 0).all(), f"{f.name}: an iterative QP path reported 0 iterations"
    assert (it[~iterative] == 0).all(), f"{f.name}: the unconstrained path reported iterations"
    assert (f.qp_solve_time > 0).all() and np.isfinite(f.qp_solve_time).all(), \
        f"{f.name}: qp_solve_time not positive/finite: range [{f.qp_solve_time.min()}, {f.qp_solve_time.max()}]"


# --------------------------------------------------------------------------------------------
# Independent reference model
# --------------------------------------------------------------------------------------------
def taut_derivative(x, F1, F2, p):
    y_L, z_L, phi_L, phi_Q, dy_L, dz_L, dphi_L, dphi_Q = x
    F = F1 + F2
    a = (F * math.cos(phi_Q - phi_L) + p["m_Q"] * p["l"] * dphi_L ** 2) / (p["m_Q"] + p["m_L"])
    return np.array([
        dy_L, dz_L, dphi_L, dphi_Q,
        -math.sin(phi_L) * a,
        math.cos(phi_L) * a - p["g"],
        F * math.sin(phi_Q - phi_L) / (p["m_Q"] * p["l"]),
        p["l_Q"] * (F2 - F1) / p["J_Q"],
    ])


# RK4 steps per knot interval of the planner and of quadload_reference::Reference::at.
RK4_SUBSTEPS = 3


def rk4(x, F1, F2, h, p, derivative=taut_derivative):
    k1 = derivative(x, F1, F2, p)
    k2 = derivative(x + k1 * (h / 2), F1, F2, p)
    k3 = derivative(x + k2 * (h / 2), F1, F2, p)
    k4 = derivative(x + k3 * h, F1, F2, p)
    return x + (k1 + 2 * k2 + 2 * k3 + k4) * (h / 6)


def load_reference(path, states=STATES):
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    t = np.array([float(r["time"]) for r in rows])
    x = np.array([[float(r[n]) for n in states] for r in rows])
    u = np.array([[float(r["F1"]), float(r["F2"])] for r in rows])
    return t, x, u


def reference_state(ref, t, p=PARAMS, derivative=taut_derivative):
    times, xs, us = ref
    if t >= times[-1]:
        return xs[-1]
    if t <= times[0]:
        return xs[0]
    k = int(np.searchsorted(times, t, side="right")) - 1
    # quadload_reference::Reference::at: RK4_SUBSTEPS equal RK4 steps per interval, the last
    # one shortened to end at t (the planner's own discretization).
    dt = (times[k + 1] - times[k]) / RK4_SUBSTEPS
    tau = t - times[k]
    full = min(int(math.floor(tau / dt)), RK4_SUBSTEPS - 1)
    x = xs[k]
    for _ in range(full):
        x = rk4(x, us[k, 0], us[k, 1], dt, p, derivative)
    return rk4(x, us[k, 0], us[k, 1], tau - full * dt, p, derivative)


@pytest.fixture(scope="module")
def embedded_reference(controller_unzipdirs):
    """The reference both controller FMUs embed (identical files), as (times, states, inputs)."""
    paths = {n: Path(d) / "resources" / "reference.csv" for n, d in controller_unzipdirs.items()}
    for n, p in paths.items():
        assert p.is_file(), f"{n}.fmu has no resources/reference.csv (build it with `quadload fmu --reference`)"
    texts = {n: p.read_text() for n, p in paths.items()}
    assert texts["LqrTracker"] == texts["MpcTracker"], "the two controllers embed different references"
    ref = load_reference(paths["LqrTracker"])
    times, xs, _ = ref
    # test design: the window plan, (0, 0) -> (6, 0), at rest at both ends, about 3 s
    assert times[0] == 0.0 and 2.5 < times[-1] < 3.4, f"unexpected reference duration {times[0]}..{times[-1]}"
    np.testing.assert_allclose(xs[0], np.zeros(8), atol=1e-12)
    np.testing.assert_allclose(xs[-1], [6, 0, 0, 0, 0, 0, 0, 0], atol=1e-12)
    return ref


# ============================================================================================
# 1. Static conformance
# ============================================================================================
from fmu_checks import run_fmutool_check  # noqa: E402


@pytest.fixture(scope="module")
def every_controller_fmu(controller_fmus, quadrotor_controller_fmus):
    """Both vehicles' controller FMUs by name."""
    return dict(controller_fmus, **quadrotor_controller_fmus)


@pytest.mark.parametrize("name", CONTROLLERS + QUADROTOR_CONTROLLERS)
def test_validate_fmu(every_controller_fmu, name):
    problems = validate_fmu(str(every_controller_fmu[name]))
    assert problems == [], f"fmpy.validate_fmu found problems in {name}.fmu:\n" + "\n".join(problems)


@pytest.mark.parametrize("name", CONTROLLERS + QUADROTOR_CONTROLLERS)
def test_fmutool_check(fmutool_exe, every_controller_fmu, name, tmp_path):
    rc, records, unparsed, text = run_fmutool_check(fmutool_exe, every_controller_fmu[name], tmp_path)
    print(text)
    errors = [msg for level, msg in records if level in ("ERROR", "CRITICAL")]
    assert not errors, f"fmutool -check reported errors for {name}.fmu:\n" + "\n".join(errors)
    assert not unparsed, "unexpected fmutool output (traceback?):\n" + "\n".join(unparsed)
    assert rc == 0, f"fmutool -check exited with status {rc}:\n{text}"
    messages = [msg for _, msg in records]
    assert any("seems to be compliant with FMI-2.0" in m for m in messages), text
    assert any("No semantic error against the FMI-2 standard" in m for m in messages), text
    assert list(tmp_path.iterdir()) == [], "fmutool -check must not write files"


@pytest.mark.parametrize("name", CONTROLLERS)
def test_model_description_interface(controller_model_descriptions, plant_model_description, name):
    md = controller_model_descriptions[name]
    assert md.fmiVersion == "2.0" and md.coSimulation is not None
    assert md.coSimulation.modelIdentifier == name
    vars_ = {v.name: v for v in md.modelVariables}
    plant_vars = {v.name: v for v in plant_model_description.modelVariables}
    for s in STATES:  # connect by name: controller inputs = plant outputs
        assert (vars_[s].type, vars_[s].causality) == ("Real", "input"), s
        assert plant_vars[s].causality == "output", s
    outputs = {"F1": "Real", "F2": "Real", "tracking_error": "Real", "y_L_ref": "Real", "z_L_ref": "Real",
               "load_force_y": "Real", "load_force_z": "Real", "load_mass_error": "Real"}
    # Ours by default (the moment first, offset-free tracking); false gives the paper's.
    for flag in ("keep_moment", "offset_free"):
        assert (vars_[flag].type, vars_[flag].causality, vars_[flag].start) == ("Boolean", "parameter", "true"), flag
    assert vars_["observer_forgetting"].type == "Real" and float(vars_["observer_forgetting"].start) == 0.98
    if name == "MpcTracker":
        outputs.update(qp_solve_time="Real", qp_iterations="Integer", fallback_count="Integer",
                       obstacle_slack="Real", qp_path="Integer")
    assert {n for n, v in vars_.items() if v.causality == "output"} == set(outputs)
    for n, kind in outputs.items():
        assert vars_[n].type == kind, n
    params = dict(PARAMS, F_min=F_MIN, F_max=F_MAX, sample_period=H)
    for n, value in params.items():
        v = vars_[n]
        assert (v.type, v.causality) == ("Real", "parameter"), n
        assert float(v.start) == pytest.approx(value, rel=1e-12), n
    assert vars_["reference"].type == "String" and vars_["reference"].start in ("", None)
    if name == "LqrTracker":
        assert (vars_["lqr_mode"].type, int(vars_["lqr_mode"].start)) == ("Integer", 1)
    else:
        assert (vars_["N"].type, int(vars_["N"].start)) == ("Integer", 20)
        assert vars_["phi_Q_max"].type == "Real"


# ============================================================================================
# 2. Closed loop with the plant
# ============================================================================================
@pytest.fixture(scope="module")
def nominal_flights(plant_unzipdir, plant_model_description, controller_unzipdirs,
                    controller_model_descriptions):
    """Gauss-Seidel and Jacobi flights of both controllers with nominal parameters."""
    dirs = dict(controller_unzipdirs, QuadLoadPlant=plant_unzipdir)
    mds = dict(controller_model_descriptions, QuadLoadPlant=plant_model_description)
    flights, made = {}, []
    try:
        for name in CONTROLLERS:
            for scheme in ("gauss-seidel", "jacobi"):
                plant = Unit(dirs["QuadLoadPlant"], mds["QuadLoadPlant"], f"plant-{name}-{scheme}")
                ctrl = Unit(dirs[name], mds[name], f"{name}-{scheme}")
                made += [plant, ctrl]
                flights[name, scheme] = fly(plant, ctrl, scheme=scheme)
    finally:
        for u in made:
            u.free()
    return flights


@pytest.mark.parametrize("name", CONTROLLERS)
def test_closed_loop_gauss_seidel_reaches_goal(nominal_flights, name):
    f = nominal_flights[name, "gauss-seidel"]
    print(f.describe(), f"; RMS tracking error {f.rms_error():.3e} m")
    assert f.final_error < GS_FINAL_TOL, f.describe()
    assert_thrusts_within(f, F_MIN, F_MAX)
    # test design: the flight really moved the load along the reference (not hovering at the start)
    assert f.x[:, 0].max() > 5.9, "test design: the load should have flown to y_L ~ 6"
    np.testing.assert_allclose(f.ref[-1], GOAL, rtol=0, atol=1e-12)  # past the plan: the goal
    assert np.ptp(f.u) > 1.0, "test design: the commands should vary during the maneuver"
    if name == "MpcTracker":
        assert_mpc_healthy(f)


@pytest.mark.parametrize("name", CONTROLLERS)
def test_closed_loop_reference_outputs(nominal_flights, embedded_reference, name):
    """y_L_ref, z_L_ref and tracking_error at each sample are those of the embedded reference."""
    f = nominal_flights[name, "gauss-seidel"]
    xr = np.array([reference_state(embedded_reference, t) for t in f.t])
    dev = np.abs(f.ref - xr[:, :2]).max(axis=1)
    k = int(np.argmax(dev))
    assert dev[k] <= 1e-9, (f"{name}: (y_L_ref, z_L_ref) = {f.ref[k]} at t={f.t[k]:.2f}, the embedded "
                            f"reference gives {xr[k, :2]}")
    err = np.linalg.norm(f.x - xr, axis=1)
    k = int(np.argmax(np.abs(f.err - err)))
    assert abs(f.err[k] - err[k]) <= 1e-9, \
        f"{name}: tracking_error {f.err[k]!r} at t={f.t[k]:.2f}, |x - x_ref| = {err[k]!r}"


@pytest.mark.parametrize("name", CONTROLLERS)
def test_closed_loop_jacobi_still_converges(nominal_flights, name):
    f = nominal_flights[name, "jacobi"]
    gs = nominal_flights[name, "gauss-seidel"]
    print(f.describe())
    assert f.final_error < JACOBI_FINAL_TOL, f.describe()
    assert_thrusts_within(f, F_MIN, F_MAX)
    if name == "MpcTracker":
        assert_mpc_healthy(f)
    # test design: the one-step delay is really there (the two schemes differ)
    assert np.abs(f.u - gs.u).max() > 1e-3, "Jacobi and Gauss-Seidel flights gave the same commands"


@pytest.mark.parametrize("name", CONTROLLERS)
def test_command_timing(units, nominal_flights, name):
    """The command of a sample instant is computed from the inputs set there: at the first read
    of F1/F2 after setting them, or at the latest at doStep from that instant (and then held)."""
    xs = nominal_flights[name, "gauss-seidel"].x[:120]
    reads, steps = units(name, "read-then-step"), units(name, "step-only")
    for c in (reads, steps):
        c.initialize(inputs=dict(zip(STATES, xs[0])))
    u_read, u_held, u_again = [], [], []
    for k, x in enumerate(xs):
        t = k * H
        if k > 0:
            u_held.append(steps.reals(["F1", "F2"]))  # before new inputs: the command of t_k-1
        for c in (reads, steps):
            c.set_reals(STATES, x)
        u_read.append(reads.reals(["F1", "F2"]))
        u_again.append(reads.reals(["F1", "F2"]))  # a second read at the same instant: held
        for c in (reads, steps):
            c.step(t)
    u_read, u_held, u_again = map(np.array, (u_read, u_held, u_again))
    assert np.array_equal(u_read, u_again)
    diff = np.flatnonzero((u_held != u_read[:-1]).any(axis=1))
    assert len(diff) == 0, (f"{name}: command computed at doStep from t={diff[0] * H:.2f} is "
                            f"{u_held[diff[0]]}, the one read there after setting the inputs {u_read[diff[0]]}")
    assert np.abs(np.diff(u_read, axis=0)).max() > 1e-3, "test design: commands should change"


# ============================================================================================
# 3. Tighter thrust limit: MPC against clipped LQR
# ============================================================================================
def test_tight_thrust_limit_mpc_beats_lqr(units, embedded_reference):
    flights = {}
    for name in CONTROLLERS:
        flights[name] = fly(units("QuadLoadPlant", f"plant-tight-{name}"), units(name, f"{name}-tight"),
                            ctrl_params={"F_max": F_MAX_TIGHT})
    lqr, mpc = flights["LqrTracker"], flights["MpcTracker"]
    rms = {n: f.rms_error() for n, f in flights.items()}
    print(f"\nF_max = {F_MAX_TIGHT} N: RMS load-position error LQR {rms['LqrTracker']:.4f} m, "
          f"MPC {rms['MpcTracker']:.4f} m")
    for f in flights.values():
        print(f.describe())
    # test design: the reference needs more than the tight limit, so the limit is binding
    assert embedded_reference[2].max() > F_MAX_TIGHT
    assert mpc.u.max() <= F_MAX_TIGHT, f"MPC exceeded F_max = {F_MAX_TIGHT}: {mpc.u.max()!r}"
    assert_thrusts_within(mpc, F_MIN, F_MAX_TIGHT)
    assert_thrusts_within(lqr, F_MIN, F_MAX_TIGHT)  # the LQR clips
    assert mpc.u.max() > F_MAX_TIGHT - 1e-3, "test design: the MPC should use the full thrust range"
    assert_mpc_healthy(mpc)
    assert rms["MpcTracker"] < rms["LqrTracker"], \
        f"MPC RMS {rms['MpcTracker']:.4f} m is not below LQR RMS {rms['LqrTracker']:.4f} m with F_max = {F_MAX_TIGHT}"
    # the MPC handles the limit: it still brings the load to the goal
    assert mpc.final_error < GS_FINAL_TOL, mpc.describe()


# ============================================================================================
# 4. Heavier load than the controllers' model
# ============================================================================================
def test_heavier_load_still_converges(units, nominal_flights):
    m_L_plant = 1.1 * PARAMS["m_L"]  # 0.088 kg; the controllers keep m_L = 0.08
    flights = {}
    for name in CONTROLLERS:
        flights[name] = fly(units("QuadLoadPlant", f"plant-heavy-{name}"), units(name, f"{name}-heavy"),
                            plant_params={"m_L": m_L_plant})
    rms = {n: f.rms_error() for n, f in flights.items()}
    print(f"\nplant m_L = {m_L_plant:.3f} kg, controllers m_L = {PARAMS['m_L']} kg: RMS load-position error "
          f"LQR {rms['LqrTracker']:.4f} m, MPC {rms['MpcTracker']:.4f} m "
          f"(nominal: LQR {nominal_flights['LqrTracker', 'gauss-seidel'].rms_error():.4f} m, "
          f"MPC {nominal_flights['MpcTracker', 'gauss-seidel'].rms_error():.4f} m)")
    for name, f in flights.items():
        print(f.describe())
        assert f.final_error < DETUNED_FINAL_TOL, f.describe()
        assert_thrusts_within(f, F_MIN, F_MAX)
        # test design: the mismatch is visible (the flight differs from the nominal one)
        assert np.abs(f.x - nominal_flights[name, "gauss-seidel"].x).max() > 1e-3
    assert_mpc_healthy(flights["MpcTracker"])


# ============================================================================================
# 5. fmi2Reset, FMU state and independent instances
# ============================================================================================
RESET_SECONDS = 1.0
RUN1_PARAMS = {"F_max": 4.5, "Q_y_L": 30.0, "R_F1": 0.3}


@pytest.mark.parametrize("name", CONTROLLERS)
def test_reset_then_reuse_equals_fresh_instance(units, name):
    ctrl = units(name, f"{name}-reused")
    run1 = fly(units("QuadLoadPlant", "plant-run1"), ctrl, RESET_SECONDS, ctrl_params=RUN1_PARAMS)
    ctrl.reset()
    # parameters are back to their start values
    np.testing.assert_array_equal(ctrl.reals(["F_max", "Q_y_L", "R_F1"]), [F_MAX, 10.0, 0.1])
    run2 = fly(units("QuadLoadPlant", "plant-run2"), ctrl, RESET_SECONDS)
    fresh = fly(units("QuadLoadPlant", "plant-fresh"), units(name, f"{name}-fresh"), RESET_SECONDS)

    assert np.abs(run1.u - run2.u).max() > 1e-3, "test design: the two runs should differ"
    for attr in ("u", "ref", "err", "x", "x_final") + (("qp_iterations", "fallback_count") if name == "MpcTracker" else ()):
        a, b = getattr(run2, attr), getattr(fresh, attr)
        assert np.array_equal(a, b), (f"{name}: after fmi2Reset, {attr} differs from a fresh instance "
                                      f"(max difference {np.abs(np.asarray(a, float) - np.asarray(b, float)).max()!r})")


def step_loop(plant, ctrl, k0, k1):
    """Gauss-Seidel steps t_k0 -> t_k1; returns the controller outputs read at each t_k."""
    rows = []
    for k in range(k0, k1):
        t = k * H
        ctrl.set_reals(STATES, plant.reals(STATES))
        rows.append(controller_outputs(ctrl, timing=False))
        plant.set_reals(["F1", "F2"], rows[-1][:2])
        ctrl.step(t)
        plant.step(t)
    return np.array(rows)


def controller_outputs(ctrl, integers=True, timing=True):
    """F1, F2, tracking_error, y_L_ref, z_L_ref (+ for the MPC: with timing qp_solve_time, a
    wall-clock time, and with integers fallback_count, qp_iterations)."""
    names = ["F1", "F2", "tracking_error", "y_L_ref", "z_L_ref"]
    if not ctrl.has("qp_iterations"):
        return ctrl.reals(names)
    out = list(ctrl.reals(names + (["qp_solve_time"] if timing else [])))
    if integers:
        out += list(ctrl.integers(["fallback_count", "qp_iterations"]))
    return np.array(out, dtype=float)


K_SAVE, K_END = 100, 200


@pytest.mark.parametrize("name", CONTROLLERS)
def test_fmu_state_roundtrip(units, name):
    """Save plant and controller at t = 1 s in a closed loop; setFMUstate and a serialized copy
    (also in other instances) give the same outputs at the saved point and the same flight on."""
    plant, ctrl = units("QuadLoadPlant", "plant-state"), units(name, f"{name}-state")
    plant.initialize()
    ctrl.initialize(inputs=dict(zip(STATES, plant.reals(STATES))))
    step_loop(plant, ctrl, 0, K_SAVE)
    # qp_iterations is left out here: see test_mpc_qp_iterations_survive_deserialization
    at_save = controller_outputs(ctrl, integers=False)
    ps, cs = plant.fmu.getFMUstate(), ctrl.fmu.getFMUstate()
    pblob, cblob = plant.fmu.serializeFMUstate(ps), ctrl.fmu.serializeFMUstate(cs)
    cont = step_loop(plant, ctrl, K_SAVE, K_END)

    plant.fmu.setFMUstate(ps)
    ctrl.fmu.setFMUstate(cs)
    assert np.array_equal(controller_outputs(ctrl, integers=False), at_save), "outputs after setFMUstate differ"
    again = step_loop(plant, ctrl, K_SAVE, K_END)
    assert np.array_equal(cont, again), \
        f"{name}: continuation after setFMUstate differs (max {np.abs(cont - again).max()!r})"
    plant.fmu.freeFMUstate(ps)
    ctrl.fmu.freeFMUstate(cs)

    p2, c2 = units("QuadLoadPlant", "plant-state-other"), units(name, f"{name}-state-other")
    p2.initialize()
    c2.initialize({"F_max": 4.0, "Q_y_L": 1.0})  # the serialized state brings its own parameters
    for unit, blob in ((p2, pblob), (c2, cblob)):
        st = unit.fmu.deSerializeFMUstate(blob)
        unit.fmu.setFMUstate(st)
        unit.fmu.freeFMUstate(st)
    assert np.array_equal(controller_outputs(c2, integers=False), at_save), \
        f"{name}: outputs after deSerializeFMUstate differ: {controller_outputs(c2, integers=False)} vs {at_save}"
    other = step_loop(p2, c2, K_SAVE, K_END)
    assert np.array_equal(cont, other), \
        f"{name}: continuation from a deserialized state differs (max {np.abs(cont - other).max()!r})"


def test_mpc_qp_iterations_survive_deserialization(units):
    plant, ctrl = units("QuadLoadPlant", "plant-iters"), units("MpcTracker", "mpc-iters")
    other = units("MpcTracker", "mpc-iters-other")
    plant.initialize()
    ctrl.initialize(inputs=dict(zip(STATES, plant.reals(STATES))))
    other.initialize()
    mismatches = []
    for k in range(0, 200):
        step_loop(plant, ctrl, k, k + 1)
        saved = ctrl.integers(["qp_iterations", "qp_path"])  # of the sample at t_k, held until t_k+1
        st = ctrl.fmu.getFMUstate()
        blob = ctrl.fmu.serializeFMUstate(st)
        ctrl.fmu.freeFMUstate(st)
        st = other.fmu.deSerializeFMUstate(blob)
        other.fmu.setFMUstate(st)
        other.fmu.freeFMUstate(st)
        restored = other.integers(["qp_iterations", "qp_path"])
        if list(restored) != list(saved):
            mismatches.append((round((k + 1) * H, 2), saved, restored))
    assert not mismatches, f"qp_iterations, qp_path (t, saved, after deSerializeFMUstate): {mismatches[:8]} ({len(mismatches)} of 200)"


@pytest.mark.parametrize("name", CONTROLLERS)
def test_two_instances_are_independent(units, name):
    f_max = {"a": F_MAX, "b": F_MAX_TIGHT}
    seconds = 3.5
    n = int(round(seconds / H))
    pairs = {k: (units("QuadLoadPlant", f"plant-{k}"), units(name, f"{name}-{k}")) for k in f_max}
    for k, (plant, ctrl) in pairs.items():
        plant.initialize()
        ctrl.initialize({"F_max": f_max[k]}, inputs=dict(zip(STATES, plant.reals(STATES))))
    u = {k: [] for k in f_max}
    for i in range(n):  # interleaved: a and b alternate at every call
        t = i * H
        xs = {k: p.reals(STATES) for k, (p, _) in pairs.items()}
        for k, (_, c) in pairs.items():
            c.set_reals(STATES, xs[k])
        for k, (p, c) in pairs.items():
            u[k].append(c.reals(["F1", "F2"]))
            p.set_reals(["F1", "F2"], u[k][-1])
        for k, (p, c) in pairs.items():
            c.step(t)
        for k, (p, c) in pairs.items():
            p.step(t)
    u = {k: np.array(v) for k, v in u.items()}
    assert np.abs(u["a"] - u["b"]).max() > 1e-3, "instances with different F_max gave the same commands"
    assert u["b"].max() <= F_MAX_TIGHT and u["a"].max() > F_MAX_TIGHT, \
        f"each instance must use its own F_max: max thrust a {u['a'].max()}, b {u['b'].max()}"
    for k in f_max:
        alone = fly(units("QuadLoadPlant", f"plant-alone-{k}"), units(name, f"{name}-alone-{k}"), seconds,
                    ctrl_params={"F_max": f_max[k]})
        diff = np.flatnonzero((u[k] != alone.u).any(axis=1))
        assert len(diff) == 0, (f"{name} instance {k} (F_max = {f_max[k]}) side by side differs from a "
                                f"single-instance run from t={diff[0] * H:.2f}: {u[k][diff[0]]} vs {alone.u[diff[0]]}")


# ============================================================================================
# 6. Bad input
# ============================================================================================
FMI_ERROR = r"failed with status 3 \(error\)"


@pytest.mark.parametrize("name", CONTROLLERS)
@pytest.mark.parametrize("param, bad, good", [("Q_y_L", -1.0, 1.0), ("F_max", float("nan"), F_MAX_TIGHT)],
                         ids=["Q_y_L=-1", "F_max=nan"])
def test_bad_parameter_value_is_refused(units, name, param, bad, good):
    ok = units(name, "good-value")
    ok.set({param: good})  # positive control: a valid value is accepted
    assert ok.reals([param])[0] == good
    c = units(name, "bad-value")
    with pytest.raises(Exception, match=FMI_ERROR):
        c.set({param: bad})
    assert any(param in m for m in c.messages(min_status=3)), \
        f"no error message naming {param}; log: {LOG.get(c.name)}"


@pytest.mark.parametrize("name", CONTROLLERS)
def test_reference_parameter(units, controller_unzipdirs, tmp_path, name):
    """An explicit reference (a path or a file: URI) replaces the embedded one; a file that does
    not exist makes exitInitializationMode fail."""
    embedded = Path(controller_unzipdirs[name]) / "resources" / "reference.csv"
    copy = tmp_path / "copy of reference.csv"
    shutil.copyfile(embedded, copy)
    # the same plan shifted by +1 m in y_L (the dynamics do not depend on y_L)
    shifted = tmp_path / "shifted.csv"
    with open(embedded, newline="") as src, open(shifted, "w", newline="") as dst:
        rows = list(csv.reader(src))
        col = rows[0].index("y_L")
        for r in rows[1:]:
            r[col] = repr(float(r[col]) + 1.0)
        csv.writer(dst).writerows(rows)
    x0 = {"y_L": 0.1, "z_L": -0.05, "dy_L": 0.2}
    # The MPC embeds the plan's corridor too; it is used with the embedded reference only, so
    # an explicit reference comes with its corridor given explicitly as well.
    embedded_corridor = Path(controller_unzipdirs[name]) / "resources" / "corridor.csv"
    corridor_copy = None
    if embedded_corridor.is_file():
        corridor_copy = tmp_path / "copy of corridor.csv"
        shutil.copyfile(embedded_corridor, corridor_copy)

    def first_sample(reference, start, corridor=None, blind=False):
        c = units(name, "explicit-reference")
        c.fmu.setupExperiment(startTime=0.0)
        c.fmu.enterInitializationMode()
        params = {"reference": reference, **start}
        if corridor is not None:
            params["corridor"] = corridor
        if blind:
            params["obstacle_constraints"] = False
        c.set(params)
        c.fmu.exitInitializationMode()
        c.fmu.doStep(0.0, H)
        c.set_reals(STATES, [start.get(n, 0.0) for n in STATES])
        return c.reals(["F1", "F2", "y_L_ref", "z_L_ref", "tracking_error"])

    default = first_sample("", x0)
    by_path = None if corridor_copy is None else str(corridor_copy)
    by_uri = None if corridor_copy is None else corridor_copy.as_uri()
    assert np.array_equal(first_sample(str(copy), x0, by_path), default), "same file by path: different outputs"
    assert np.array_equal(first_sample(copy.as_uri(), x0, by_uri), default), "same file by file: URI: different outputs"
    # The corridor's lines stay where the obstacles are: compare the shifted plan without them.
    blind = name == "MpcTracker"
    default = first_sample("", x0, blind=blind)
    moved = first_sample(shifted.as_uri(), dict(x0, y_L=x0["y_L"] + 1.0), blind=blind)
    assert moved[2] == pytest.approx(default[2] + 1.0, abs=1e-12), \
        f"the shifted reference is not used: y_L_ref {moved[2]} (embedded {default[2]})"
    # same relative situation -> same commands, tracking error and z_L_ref
    np.testing.assert_allclose(moved[[0, 1, 3, 4]], default[[0, 1, 3, 4]], rtol=0, atol=1e-9)

    for missing, file_name in ((str(tmp_path / "no such reference.csv"), "no such reference.csv"),
                               ((tmp_path / "nope.csv").as_uri(), "nope.csv")):
        c = units(name, "missing-reference")
        c.fmu.setupExperiment(startTime=0.0)
        c.fmu.enterInitializationMode()
        c.set({"reference": missing})  # accepted: the file is read when initialization ends
        with pytest.raises(Exception, match=FMI_ERROR):
            c.fmu.exitInitializationMode()
        errors = c.messages(min_status=3)
        assert any(file_name in m for m in errors), \
            f"exitInitializationMode failed without an error message naming {file_name}: {errors}"


@pytest.mark.parametrize("name", CONTROLLERS)
def test_step_not_whole_samples_fails(units, name):
    # positive controls: one sample, two samples (whole multiple), half samples
    ok = units(name, "good-steps")
    ok.initialize()
    t = 0.0
    for h in (H, 2 * H, H / 2, H / 2):
        ok.step(t, h)
        t += h
    c = units(name, "bad-step")
    c.initialize()
    with pytest.raises(Exception, match=FMI_ERROR):
        c.step(0.0, 0.015)
    assert any("0.015" in m for m in c.messages(min_status=3)), f"log: {LOG.get(c.name)}"


# ============================================================================================
# 4. The plain quadrotor's controllers (QuadrotorLqr.fmu, QuadrotorMpc.fmu) with QuadrotorPlant
# ============================================================================================
# They embed a plain quadrotor's reference (scripts/package-fmus.sh): the centre of mass from
# hover at (0, 1) to hover at (1.5, 2) in 3 s, then 3 s at rest.
QUADROTOR_STATES = ["y", "z", "phi", "dy", "dz", "dphi"]
QUADROTOR_ESTIMATES = ["F_y_est", "F_z_est", "mass_error_est"]
QUADROTOR_PARAMS = dict(m_Q=0.5, J_Q=2.32e-3, l_Q=0.2, g=9.81)
QUADROTOR_FLIGHT = 7.0


def quadrotor_derivative(x, F1, F2, p):
    """m_Q ddy = -F sin(phi), m_Q ddz = F cos(phi) - m_Q g, J_Q ddphi = l_Q (F2 - F1)."""
    y, z, phi, dy, dz, dphi = x
    F = F1 + F2
    return np.array([
        dy, dz, dphi,
        -F * math.sin(phi) / p["m_Q"],
        F * math.cos(phi) / p["m_Q"] - p["g"],
        p["l_Q"] * (F2 - F1) / p["J_Q"],
    ])


@pytest.fixture(scope="module")
def quadrotor_reference(quadrotor_controller_unzipdirs):
    """The reference both quadrotor controllers embed (identical files)."""
    paths = {n: Path(d) / "resources" / "reference.csv" for n, d in quadrotor_controller_unzipdirs.items()}
    for n, p in paths.items():
        assert p.is_file(), f"{n}.fmu has no resources/reference.csv (package it with scripts/package-fmus.sh)"
    texts = {n: p.read_text() for n, p in paths.items()}
    assert texts["QuadrotorLqr"] == texts["QuadrotorMpc"], "the two controllers embed different references"
    ref = load_reference(paths["QuadrotorLqr"], QUADROTOR_STATES)
    times, xs, _ = ref
    # test design: the tracked point moves by more than a metre and ends at rest
    assert np.hypot(*(xs[-1][:2] - xs[0][:2])) > 1.0
    np.testing.assert_allclose(xs[-1][2:], 0.0, atol=1e-3)
    return ref


@pytest.fixture(scope="module")
def quadrotor_flights(quadrotor_unzipdir, quadrotor_model_description, quadrotor_controller_unzipdirs,
                      quadrotor_controller_model_descriptions, quadrotor_reference):
    """Gauss-Seidel and Jacobi flights of both quadrotor controllers, nominal parameters."""
    goal = quadrotor_reference[1][-1][:2]
    flights, made = {}, []
    try:
        for name in QUADROTOR_CONTROLLERS:
            for scheme in ("gauss-seidel", "jacobi"):
                plant = Unit(quadrotor_unzipdir, quadrotor_model_description, f"quadrotor-{name}-{scheme}")
                ctrl = Unit(quadrotor_controller_unzipdirs[name], quadrotor_controller_model_descriptions[name],
                            f"{name}-{scheme}")
                made += [plant, ctrl]
                x0 = quadrotor_reference[1][0]
                flights[name, scheme] = fly(plant, ctrl, seconds=QUADROTOR_FLIGHT, scheme=scheme,
                                            plant_params=dict(zip(QUADROTOR_STATES, x0)),
                                            states=QUADROTOR_STATES, position_ref=("y_ref", "z_ref"), goal=goal)
    finally:
        for u in made:
            u.free()
    return flights


@pytest.mark.parametrize("name", QUADROTOR_CONTROLLERS)
def test_quadrotor_controller_interface(quadrotor_controller_model_descriptions, quadrotor_model_description,
                                        name):
    md = quadrotor_controller_model_descriptions[name]
    assert md.fmiVersion == "2.0" and md.coSimulation.modelIdentifier == name
    vars_ = {v.name: v for v in md.modelVariables}
    plant_vars = {v.name: v for v in quadrotor_model_description.modelVariables}
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    # Connect by name: the measured states are the plant's outputs, then the estimator's force
    # and mass error (`use_estimated_forces`), each an output of QuadrotorEstimator.
    assert inputs == QUADROTOR_STATES + QUADROTOR_ESTIMATES, inputs
    for s in QUADROTOR_STATES:
        assert vars_[s].type == "Real" and plant_vars[s].causality == "output", s
    estimator = {v.name: v for v in model_description_of(built_fmu("QuadrotorEstimator.fmu")).modelVariables}
    for s in QUADROTOR_ESTIMATES:
        assert vars_[s].type == "Real" and float(vars_[s].start) == 0.0, s
        assert estimator[s].causality == "output", s
    outputs = {"F1", "F2", "tracking_error", "y_ref", "z_ref", "force_y", "force_z", "mass_error"}
    if name == "QuadrotorMpc":
        outputs |= {"qp_solve_time", "qp_iterations", "fallback_count", "obstacle_slack", "qp_path"}
    assert {n for n, v in vars_.items() if v.causality == "output"} == outputs
    for n, value in dict(QUADROTOR_PARAMS, F_min=F_MIN, F_max=F_MAX, sample_period=H).items():
        assert (vars_[n].type, vars_[n].causality) == ("Real", "parameter"), n
        assert float(vars_[n].start) == pytest.approx(value, rel=1e-12), n
    # The plant's own parameters are declared alike (the same model by default).
    for n in QUADROTOR_PARAMS:
        assert float(plant_vars[n].start) == float(vars_[n].start), n


@pytest.mark.parametrize("name", QUADROTOR_CONTROLLERS)
def test_quadrotor_closed_loop_reaches_the_goal_on_the_reference(quadrotor_flights, quadrotor_reference, name):
    f = quadrotor_flights[name, "gauss-seidel"]
    print(f.describe(), f"; RMS tracking error {f.rms_error():.3e} m")
    assert f.final_error < 2e-3, f.describe()
    assert_thrusts_within(f, F_MIN, F_MAX)
    # Judged on the flown states against the reference of an independent model.
    xr = np.array([reference_state(quadrotor_reference, t, QUADROTOR_PARAMS, quadrotor_derivative) for t in f.t])
    flown_error = np.hypot(f.x[:, 0] - xr[:, 0], f.x[:, 1] - xr[:, 1])
    assert flown_error.max() < 0.02, f"{name}: flown position error {flown_error.max():.4f} m"
    # The controller's reference outputs are that reference.
    dev = np.abs(f.ref - xr[:, :2]).max()
    assert dev <= 1e-9, f"{name}: (y_ref, z_ref) deviate from the embedded reference by {dev!r}"
    err = np.linalg.norm(f.x - xr, axis=1)
    assert np.abs(f.err - err).max() <= 1e-9, f"{name}: tracking_error is not |x - x_ref|"
    assert np.ptp(f.u) > 0.1, "test design: the commands should vary during the maneuver"
    if name == "QuadrotorMpc":
        assert_mpc_healthy(f)


@pytest.mark.parametrize("name", QUADROTOR_CONTROLLERS)
def test_quadrotor_closed_loop_jacobi_still_converges(quadrotor_flights, name):
    f, gs = quadrotor_flights[name, "jacobi"], quadrotor_flights[name, "gauss-seidel"]
    print(f.describe())
    assert f.final_error < 5e-3, f.describe()
    assert_thrusts_within(f, F_MIN, F_MAX)
    assert np.abs(f.u - gs.u).max() > 1e-4, "Jacobi and Gauss-Seidel flights gave the same commands"


@pytest.mark.parametrize("name", QUADROTOR_CONTROLLERS)
def test_quadrotor_controller_under_fmpy_simulate(quadrotor_controller_fmus, quadrotor_reference, name):
    """fmpy's own master (simulate_fmu) runs the controller alone, its inputs held at the
    reference's first state: it initializes from its embedded reference and commands finite
    thrusts within the rotor limits at every step."""
    from fmpy import simulate_fmu
    x0 = quadrotor_reference[1][0]
    result = simulate_fmu(str(quadrotor_controller_fmus[name]), stop_time=0.5, output_interval=H,
                          start_values=dict(zip(QUADROTOR_STATES, x0)), output=["F1", "F2", "tracking_error"])
    assert len(result) >= 50
    assert np.isfinite(result["F1"]).all() and np.isfinite(result["F2"]).all()
    for rotor in ("F1", "F2"):
        assert (result[rotor] >= F_MIN).all() and (result[rotor] <= F_MAX).all(), rotor
