"""Solve the window scenario's NLP with CasADi (its bundled IPOPT and MUMPS) and with quadload,
in one run, and print our solve time over CasADi's.

quadload exports the exact NLP its first start solves (variable layout, bounds, collision
blocks, warm start) with `quadload plan --export-nlp`; this script rebuilds the same objective
and constraints symbolically in CasADi (3 RK4 substeps per interval, tension and pitch Bezier
rows at the substep states, box corners inside the world box, OBCA for the quadrotor, load and
link at the knots and at 1/3 and 2/3 of every interval), so both IPOPTs start from the same point
with the same options. Every row is checked against quadload's own values: quadload is run once
with IPOPT at print level 12 and max_iter 0, and its curr_c / curr_d and objective at IPOPT's
starting point are compared with CasADi's g and f there. quadload runs with `--starts 1
--workers 1`, and its time is plan.json's `starts[0].solve_seconds` (the exported start).

usage: python bench/casadi_window.py [SCENARIO.toml] [--repeat N]
Needs target/release/quadload (cargo build --release --workspace) and the casadi package
(installed into .venv on first use).
"""
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def ensure_casadi():
    try:
        import casadi  # noqa: F401
    except ImportError:
        print("casadi_window: installing casadi into the venv", file=sys.stderr)
        subprocess.check_call([sys.executable, "-m", "pip", "install", "-q", "casadi"])


def build(d):
    """The exported NLP in CasADi, row for row (see planner/src/nlp.rs for the Rust side).

    The arithmetic mirrors the Rust code's order of operations (physics/src/taut.rs,
    physics/src/rk4.rs, planner/src/nlp/dynamics.rs, `ObcaNlp::world_values`,
    `ObcaNlp::obca_local`), so the values agree to rounding.
    """
    import casadi as ca

    n = d["n"]
    lay, rows = d["layout"], d["rows"]
    p = d["params"]
    S = d["substeps"]
    z = ca.SX.sym("z", lay["n_vars"])
    h = z[0]
    x = lambda k: [z[lay["x0"] + 8 * k + i] for i in range(8)]
    u = lambda k: [z[lay["u0"] + 2 * k + j] for j in range(2)]
    mt = p["m_Q"] + p["m_L"]
    mql = p["m_Q"] * p["l"]

    # taut::derivative_generic
    def f(s, v):
        F = v[0] + v[1]
        M = (v[1] - v[0]) * p["l_Q"]
        sin_l, cos_l = ca.sin(s[2]), ca.cos(s[2])
        sin_s, cos_s = ca.sin(s[3] - s[2]), ca.cos(s[3] - s[2])
        w = s[6]
        a = (F * cos_s + w * w * mql) / mt
        return [s[4], s[5], s[6], s[7], -(sin_l * a), cos_l * a - p["g"], F * sin_s / mql, M / p["J_Q"]]

    # rk4::step_generic
    def rk4(s, v, dt):
        add = lambda s, k, c: [s[i] + k[i] * c for i in range(8)]
        half = dt * 0.5
        k1 = f(s, v)
        k2 = f(add(s, k1, half), v)
        k3 = f(add(s, k2, half), v)
        k4 = f(add(s, k3, dt), v)
        sixth = dt / 6.0
        return [s[i] + (k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]) * sixth for i in range(8)]

    # taut::tension_generic
    def tension(s, v):
        F = v[0] + v[1]
        w = s[6]
        return (F * ca.cos(s[3] - s[2]) + w * w * mql) * (p["m_L"] / mt)

    # dynamics::interval_packed: Phi and the path rows (tension at the S + 1 substep states,
    # then the pitch's 2 S - 1 Bezier rows).
    n_tension, n_pitch = S + 1, 2 * S - 1
    n_path_all = n_tension + n_pitch

    def interval(s, v):
        dt = h * (1.0 / S)
        path = [None] * n_path_all
        path[0] = tension(s, v)
        for j in range(S):
            path[n_tension + 2 * j] = s[3] + s[7] * dt * 0.5
            s = rk4(s, v, dt)
            path[1 + j] = tension(s, v)
            if j + 1 < S:
                path[n_tension + 2 * j + 1] = s[3]
        return s, path

    g = [None] * rows["m"]
    assert rows["n_path"] % n == 0, "path rows are not a whole number per interval"
    per = rows["n_path"] // n
    first = n_path_all - per  # 0 for a cable; n_tension for a rod (no tension rows)
    assert first in (0, n_tension), f"unexpected {per} path rows per interval"
    for k in range(n):
        phi, path = interval(x(k), u(k))
        xk1 = x(k + 1)
        for i in range(8):
            g[rows["dynamics"] + 8 * k + i] = xk1[i] - phi[i]
        for r in range(per):
            g[rows["path"] + per * k + r] = path[first + r]

    # World box rows: every corner (y, z) of the kept bodies at the kept interior knots. The
    # export gives only the row range, so the knots and bodies are re-derived as
    # planner/src/solve.rs `build_nlp` picks them (see world_rows).
    for row, k, body in world_rows(d):
        s = x(k)
        along, turns = PLACEMENT[body["kind"]]
        sl, cl = ca.sin(s[2]), ca.cos(s[2])
        centre = (s[0] - sl * (along * p["l"]), s[1] + cl * (along * p["l"]))
        st, ct = (ca.sin(s[3]), ca.cos(s[3])) if turns else (sl, cl)
        for c in corners(body["g"]):
            g[row] = centre[0] + ct * c[0] - st * c[1]
            g[row + 1] = centre[1] + st * c[0] + ct * c[1]
            row += 2

    # OBCA, 4 rows per block, blocks in export order (ObcaNlp::obca_local).
    r = rows["obca"]
    for blk in d["blocks"]:
        s = None
        for k, w in blk["knots"]:
            if w != 0.0:
                term = [w * e for e in x(k)]
                s = term if s is None else [a + b for a, b in zip(s, term)]
        A, b, G, gv = blk["A"], blk["b"], blk["G"], blk["g"]
        nl = len(b)
        lam = [z[blk["lambda"] + i] for i in range(nl)]
        mu = [z[blk["mu"] + j] for j in range(4)]
        along, turns = PLACEMENT[blk["body"]]
        a = along * p["l"]
        sl, cl = ca.sin(s[2]), ca.cos(s[2])
        t = (s[0] - a * sl, s[1] + a * cl)
        theta = s[3] if turns else s[2]
        st, ct = ca.sin(theta), ca.cos(theta)
        w = [0.0, 0.0]
        for i in range(nl):
            w = [w[0] + lam[i] * A[i][0], w[1] + lam[i] * A[i][1]]
        c1 = -sum_(gv[j] * mu[j] for j in range(4)) + sum_(
            lam[i] * (A[i][0] * t[0] + A[i][1] * t[1] - b[i]) for i in range(nl))
        rw = (ct * w[0] + st * w[1], -st * w[0] + ct * w[1])
        g[r] = c1
        for q in range(2):
            g[r + 1 + q] = sum_(G[j][q] * mu[j] for j in range(4)) + rw[q]
        g[r + 3] = w[0] * w[0] + w[1] * w[1]
        r += 4
    assert r == rows["m"], "the OBCA blocks do not end at the last row"
    assert all(e is not None for e in g), "a constraint row was not rebuilt"
    T = n * h
    hover = d["hover"]
    Rm = d["R"]
    obj = d["q1"] * T + d["q2"] * T * T
    for k in range(n):
        du = [u(k)[a] - hover[a] for a in range(2)]
        for a_ in range(2):
            for c in range(2):
                obj = obj + du[a_] * Rm[a_][c] * du[c]
    return {"x": z, "f": obj, "g": ca.vertcat(*g)}


# BodyKind::placement: (centre along the link from the load, as a fraction of l; turns with phi_Q)
PLACEMENT = {"quadrotor": (1.0, True), "load": (0.0, False), "link": (0.5, False)}
BODY_ORDER = ("quadrotor", "load", "link")  # NlpSpec::bodies, planner/src/solve.rs nlp_spec
# Not in the export: PlanOptions' default prune distance (planner/src/plan.rs) and
# DEFAULT_LINK_DIAMETER (planner/src/scenario/model.rs), used only if no block names the link.
PRUNE_DISTANCE = 1.0


def sum_(terms):
    """Left fold from the first term, as Rust's `Iterator::sum` from 0.0."""
    acc = 0.0
    for t in terms:
        acc = acc + t
    return acc


def corners(gv):
    """BodySpec::corners: counter-clockwise from (-g[2], -g[3])."""
    return [(-gv[2], -gv[3]), (gv[0], -gv[3]), (gv[0], gv[1]), (-gv[2], gv[1])]


def world_rows(d):
    """(first row, knot, body) of every kept (interior knot, body) pair, 8 rows each.

    The export has only rows.world / rows.n_world, so this re-derives ObcaNlp::with_blocks'
    choice with build_nlp's filter (solve.rs): bodies in NlpSpec order, the link only if it is
    wider than the narrowest other box, and a pair only where a corner of the box placed at
    the warm start's knot comes within the prune distance of a world wall. The world box is
    read from the y_L, z_L variable bounds of an interior knot."""
    import math

    lay, rows, p, z0 = d["layout"], d["rows"], d["params"], d["z0"]
    if rows["n_world"] == 0:
        return []
    bodies = {}
    for blk in d["blocks"]:
        bodies.setdefault(blk["body"], blk["g"])
    missing = [b for b in BODY_ORDER if b not in bodies]
    if missing:
        raise SystemExit(f"casadi_window: no collision block names {missing}, so the export lacks "
                         "their boxes and the world rows cannot be rebuilt")
    half = {b: min(bodies[b]) for b in BODY_ORDER}
    narrowest = min(half["quadrotor"], half["load"])
    world_bodies = [b for b in BODY_ORDER if b != "link" or half[b] > narrowest]
    i = lay["x0"] + 8
    wy, wz = (d["xl"][i], d["xu"][i]), (d["xl"][i + 1], d["xu"][i + 1])
    out, row = [], rows["world"]
    for k in range(1, d["n"]):
        s = z0[lay["x0"] + 8 * k: lay["x0"] + 8 * k + 8]
        for b in world_bodies:
            along, turns = PLACEMENT[b]
            sl, cl = math.sin(s[2]), math.cos(s[2])
            centre = (s[0] - along * p["l"] * sl, s[1] + along * p["l"] * cl)
            ang = s[3] if turns else s[2]
            sa, ca_ = math.sin(ang), math.cos(ang)
            near = any(min(v[0] - wy[0], wy[1] - v[0], v[1] - wz[0], wz[1] - v[1]) < PRUNE_DISTANCE
                       for v in ((ca_ * c[0] - sa * c[1] + centre[0], sa * c[0] + ca_ * c[1] + centre[1])
                                 for c in corners(bodies[b])))
            if near:
                out.append((row, k, {"kind": b, "g": bodies[b]}))
                row += 8
    if row - rows["world"] != rows["n_world"]:
        raise SystemExit(f"casadi_window: re-derived {row - rows['world']} world rows, the export has "
                         f"{rows['n_world']} (prune distance not {PRUNE_DISTANCE}?)")
    return out



def ipopt_vectors(text, names):
    """The DenseVectors `names` of an IPOPT print-level-12 log (1-based `name[ i]= v` lines)."""
    import re
    out = {}
    lines = text.splitlines()
    for i, line in enumerate(lines):
        m = re.match(r'\s*DenseVector "([^"]+)" with (\d+) elements:', line)
        if not m or m.group(1) not in names or m.group(1) in out:
            continue
        size, v = int(m.group(2)), []
        nxt = lines[i + 1]
        if "Homogeneous vector" in nxt:
            v = [float(nxt.split()[-1])] * size
        else:
            for entry in lines[i + 1: i + 1 + size]:
                v.append(float(entry.split("=")[-1]))
        out[m.group(1)] = v
    return out


def check_rows(exe, scenario, d, nlp, tmp):
    """Every row against quadload's own values: runs quadload with IPOPT at print level 12 and
    max_iter 0, reads the point IPOPT starts from (curr_x, the warm start pushed inside its
    bounds, fixed variables removed) and quadload's constraint values there (curr_c: rows with
    gl = gu, minus gl; curr_d: the others), and evaluates CasADi's g and f at the same point.
    Returns (largest |difference| over all rows, largest relative difference, objective
    values at that point (CasADi, quadload), rows compared)."""
    import casadi as ca
    run = subprocess.run([str(exe), "plan", str(scenario), "--out", str(Path(tmp) / "check"),
                          "--workers", "1", "--starts", "1", "--print-level", "12",
                          "--ipopt", "max_iter=0"], capture_output=True, text=True)
    vec = ipopt_vectors(run.stdout, {"curr_x", "curr_c", "curr_d"})
    if len(vec) != 3:
        raise SystemExit("casadi_window: quadload's IPOPT log (print level 12) has no curr_x/curr_c/curr_d")
    xl, xu, gl, gu = d["xl"], d["xu"], d["gl"], d["gu"]
    free = [i for i in range(len(xl)) if xl[i] != xu[i]]
    assert len(free) == len(vec["curr_x"]), "fixed variables do not match IPOPT's count"
    zc = list(xl)
    for i, v in zip(free, vec["curr_x"]):
        zc[i] = v
    F = ca.Function("fg", [nlp["x"]], [nlp["f"], nlp["g"]])
    f_val, g_val = F(zc)
    g_val = [float(v) for v in ca.vertsplit(g_val)]
    eq = [r for r in range(len(gl)) if gl[r] == gu[r]]
    ineq = [r for r in range(len(gl)) if gl[r] != gu[r]]
    assert (len(eq), len(ineq)) == (len(vec["curr_c"]), len(vec["curr_d"])), "row split differs"
    worst, worst_rel = 0.0, 0.0
    for rows, ours, shift in ((eq, vec["curr_c"], True), (ineq, vec["curr_d"], False)):
        for r, q in zip(rows, ours):
            c = g_val[r] - (gl[r] if shift else 0.0)
            worst = max(worst, abs(c - q))
            worst_rel = max(worst_rel, abs(c - q) / max(1.0, abs(q)))
    # quadload's objective at that point (max_iter 0: the final point is the first).
    f_ours = float("nan")
    for line in run.stdout.splitlines():
        if line.startswith("Objective......"):
            f_ours = float(line.split()[-1])
    return worst, worst_rel, float(f_val), f_ours, len(gl)


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    repeat = 3
    if "--repeat" in sys.argv:
        repeat = int(sys.argv[sys.argv.index("--repeat") + 1])
        args = [a for a in args if a != str(repeat)]
    scenario = Path(args[0]) if args else ROOT / "scenarios" / "window.toml"
    exe = ROOT / "target" / "release" / "quadload"
    if not exe.is_file():
        sys.exit(f"casadi_window: {exe} is missing: run `cargo build --release --workspace` first")
    ensure_casadi()
    import casadi as ca

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        nlp_json = out / "nlp.json"
        run_ours = [str(exe), "plan", str(scenario), "--out", str(out), "--quiet",
                    "--workers", "1", "--starts", "1", "--export-nlp", str(nlp_json)]
        subprocess.run(run_ours, check=True, stdout=subprocess.DEVNULL)
        d = json.loads(nlp_json.read_text())
        nlp = build(d)
        worst, worst_rel, f_casadi, f_ours, n_rows = check_rows(exe, scenario, d, nlp, tmp)
        base = {"tol": d["ipopt"]["tol"], "max_iter": d["ipopt"]["max_iter"],
                "mu_strategy": d["ipopt"]["mu_strategy"],
                "linear_solver": d["ipopt"]["linear_solver"], "print_level": 0,
                "sb": "yes", "nlp_lower_bound_inf": -1e19, "nlp_upper_bound_inf": 1e19}
        # CasADi twice: with the options quadload adds to IPOPT's defaults (the same NLP with
        # the same options) and with IPOPT's defaults alone; the ratio is taken against the
        # faster of the two.
        configs = {"same options": {**base, **d["ipopt"].get("extra", {})}, "IPOPT defaults": base}
        solvers, build_seconds = {}, 0.0
        for name, ipopt_opts in configs.items():
            build_started = time.perf_counter()
            solvers[name] = ca.nlpsol("window", "ipopt", nlp,
                                      {"ipopt": ipopt_opts, "print_time": False, "record_time": True})
            build_seconds += time.perf_counter() - build_started
        bounds = {k: d[k] for k in ("xl", "xu", "gl", "gu")}
        ours, theirs = [], {name: [] for name in configs}
        # Interleaved, so that a slow spell of the (shared) machine hits every tool alike.
        for i in range(repeat):
            subprocess.run(run_ours, check=True, stdout=subprocess.DEVNULL)
            plan = json.loads((out / "plan.json").read_text())
            first = plan["starts"][0]
            first["solves"] = plan["solves"]
            ours.append(first)
            for name, solver in solvers.items():
                t0 = time.perf_counter()
                sol = solver(x0=d["z0"], lbx=bounds["xl"], ubx=bounds["xu"], lbg=bounds["gl"], ubg=bounds["gu"])
                wall = time.perf_counter() - t0
                st = solver.stats()
                theirs[name].append({"seconds": wall, "ipopt_seconds": st.get("t_wall_total", float("nan")),
                                     "iterations": st["iter_count"], "status": st["return_status"],
                                     "objective": float(sol["f"])})
    spread = lambda v: f"median {statistics.median(v):.3f} s (min {min(v):.3f}, max {max(v):.3f})"
    our_times = [p["solve_seconds"] for p in ours]
    our_t = statistics.median(our_times)
    extra = ", ".join(f"{k} = {v}" for k, v in d["ipopt"].get("extra", {}).items()) or "none"
    print(f"scenario {d['scenario']}: {d['layout']['n_vars']} variables, {d['rows']['m']} constraints, "
          f"N = {d['n']}, {d['substeps']} RK4 substeps, {len(d['blocks'])} OBCA blocks, "
          f"{d['rows']['n_world']} world rows; options quadload adds to IPOPT's defaults: {extra}")
    print(f"rows: all {n_rows} rebuilt; at IPOPT's starting point max |CasADi g - quadload g| = {worst:.2e} "
          f"(relative {worst_rel:.2e}); objective CasADi {f_casadi:.15g}, quadload {f_ours:.15g}")
    print(f"quadload (first start): {ours[0]['status']}, iterations {[p['iterations'] for p in ours]}, "
          f"objective {ours[0]['objective']:.10f}, solve {spread(our_times)} over {repeat} runs "
          f"({ours[0]['solves']} IPOPT solve(s) in the start)")
    best = None
    for name, runs in theirs.items():
        times = [t["seconds"] for t in runs]
        print(f"CasADi {ca.__version__} ({name}): {runs[0]['status']}, iterations {[t['iterations'] for t in runs]}, "
              f"objective {runs[0]['objective']:.10f}, solve {spread(times)} over {repeat} runs "
              f"(IPOPT's own t_wall_total median {statistics.median(t['ipopt_seconds'] for t in runs):.3f} s)")
        if best is None or statistics.median(times) < statistics.median(best[1]):
            best = (name, times)
    print(f"(building the CasADi solvers: {build_seconds:.2f} s, not counted)")
    name, their_times = best
    their_t = statistics.median(their_times)
    print(f"time ratio quadload / CasADi ({name}, the faster): {our_t / their_t:.2f} (medians; "
          f"per-run range {min(our_times) / max(their_times):.2f} .. {max(our_times) / min(their_times):.2f})")


if __name__ == "__main__":
    main()
