"""Solve the window scenario's NLP with CasADi (its bundled IPOPT and MUMPS) and with quadload,
in one run, and print our solve time over CasADi's.

quadload exports the exact NLP it solves first (variable layout, bounds, collision blocks,
warm start) with `quadload plan --export-nlp`; this script rebuilds the same objective and
constraints symbolically in CasADi, so both IPOPTs start from the same point with the same
options. Both objectives are printed, to show it is the same problem.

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
    import casadi as ca

    n = d["n"]
    lay, rows = d["layout"], d["rows"]
    p = d["params"]
    z = ca.SX.sym("z", lay["n_vars"])
    h = z[0]
    x = lambda k: z[lay["x0"] + 8 * k: lay["x0"] + 8 * k + 8]
    u = lambda k: z[lay["u0"] + 2 * k: lay["u0"] + 2 * k + 2]
    mt = p["m_Q"] + p["m_L"]

    def f(s, v):
        F = v[0] + v[1]
        M = p["l_Q"] * (v[1] - v[0])
        a = (F * ca.cos(s[3] - s[2]) + p["m_Q"] * p["l"] * s[6] ** 2) / mt
        return ca.vertcat(s[4], s[5], s[6], s[7], -ca.sin(s[2]) * a, ca.cos(s[2]) * a - p["g"],
                          F * ca.sin(s[3] - s[2]) / (p["m_Q"] * p["l"]), M / p["J_Q"])

    def rk4(s, v):
        k1 = f(s, v)
        k2 = f(s + h / 2 * k1, v)
        k3 = f(s + h / 2 * k2, v)
        k4 = f(s + h * k3, v)
        return s + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)

    def tension(s, v):
        F = v[0] + v[1]
        return p["m_L"] * (F * ca.cos(s[3] - s[2]) + p["m_Q"] * p["l"] * s[6] ** 2) / mt

    g = [None] * rows["m"]
    for k in range(n):
        d_k = x(k + 1) - rk4(x(k), u(k))
        for i in range(8):
            g[rows["dynamics"] + 8 * k + i] = d_k[i]
    if rows["n_tension"]:
        pts = d["tension_points"]
        for k in range(n):
            for j, (wa, wb) in enumerate(pts):
                g[rows["tension"] + len(pts) * k + j] = tension(wa * x(k) + wb * x(k + 1), u(k))
    for k in range(1, n):
        s = x(k)
        g[rows["world"] + 2 * (k - 1)] = s[0] - p["l"] * ca.sin(s[2])
        g[rows["world"] + 2 * (k - 1) + 1] = s[1] + p["l"] * ca.cos(s[2])
    r = rows["obca"]
    for blk in d["blocks"]:
        s = 0
        for k, w in blk["knots"]:
            if w != 0.0:
                s = s + w * x(k)
        A, b, G, gg = blk["A"], blk["b"], blk["G"], blk["g"]
        nl = len(b)
        lam = z[blk["lambda"]: blk["lambda"] + nl]
        mu = z[blk["mu"]: blk["mu"] + 4]
        if blk["body"] == "quadrotor":
            t = ca.vertcat(s[0] - p["l"] * ca.sin(s[2]), s[1] + p["l"] * ca.cos(s[2]))
            th = s[3]
        else:
            t = ca.vertcat(s[0], s[1])
            th = s[2]
        Am = ca.DM(A)
        w = ca.mtimes(Am.T, lam)
        R = ca.vertcat(ca.horzcat(ca.cos(th), -ca.sin(th)), ca.horzcat(ca.sin(th), ca.cos(th)))
        g[r] = -ca.dot(ca.DM(gg), mu) + ca.dot(ca.mtimes(Am, t) - ca.DM(b), lam)
        eq = ca.mtimes(ca.DM(G).T, mu) + ca.mtimes(R.T, w)
        g[r + 1], g[r + 2] = eq[0], eq[1]
        g[r + 3] = ca.dot(w, w)
        r += 4
    assert all(e is not None for e in g), "a constraint row was not rebuilt"
    T = n * h
    hover = ca.DM(d["hover"])
    Rm = ca.DM(d["R"])
    obj = d["q1"] * T + d["q2"] * T ** 2
    for k in range(n):
        du = u(k) - hover
        obj = obj + ca.mtimes([du.T, Rm, du])
    return {"x": z, "f": obj, "g": ca.vertcat(*g)}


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

    ours, theirs = [], []
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        nlp_json = out / "nlp.json"
        for i in range(repeat):
            subprocess.run([str(exe), "plan", str(scenario), "--out", str(out), "--quiet",
                            "--export-nlp", str(nlp_json)], check=True, stdout=subprocess.DEVNULL)
            plan = json.loads((out / "plan.json").read_text())
            ours.append(plan)
        d = json.loads(nlp_json.read_text())
        nlp = build(d)
        opts = {"ipopt": {"tol": d["ipopt"]["tol"], "max_iter": d["ipopt"]["max_iter"],
                          "mu_strategy": "adaptive", "linear_solver": "mumps", "print_level": 0,
                          "sb": "yes", "nlp_lower_bound_inf": -1e19, "nlp_upper_bound_inf": 1e19},
                "print_time": False}
        build_started = time.perf_counter()
        solver = ca.nlpsol("window", "ipopt", nlp, opts)
        build_seconds = time.perf_counter() - build_started
        bounds = {k: d[k] for k in ("xl", "xu", "gl", "gu")}
        for i in range(repeat):
            t0 = time.perf_counter()
            sol = solver(x0=d["z0"], lbx=bounds["xl"], ubx=bounds["xu"], lbg=bounds["gl"], ubg=bounds["gu"])
            wall = time.perf_counter() - t0
            st = solver.stats()
            theirs.append({"seconds": wall, "iterations": st["iter_count"], "status": st["return_status"],
                           "objective": float(sol["f"])})
    our_t = statistics.median(p["solve_seconds"] for p in ours)
    their_t = statistics.median(t["seconds"] for t in theirs)
    print(f"scenario {d['scenario']}: {d['layout']['n_vars']} variables, {d['rows']['m']} constraints, N = {d['n']}")
    print(f"quadload: {ours[0]['status']}, {ours[0]['iterations']} iterations, objective {ours[0]['objective']:.8f}, "
          f"median solve {our_t:.3f} s over {repeat} runs ({ours[0]['solves']} IPOPT solve(s) per plan)")
    print(f"CasADi {ca.__version__}: {theirs[0]['status']}, {theirs[0]['iterations']} iterations, objective "
          f"{theirs[0]['objective']:.8f}, median solve {their_t:.3f} s over {repeat} runs "
          f"(building the solver: {build_seconds:.2f} s, not counted)")
    print(f"time ratio quadload / CasADi: {our_t / their_t:.2f}")


if __name__ == "__main__":
    main()
