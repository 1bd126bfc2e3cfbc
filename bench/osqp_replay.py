"""OSQP on the MPC QPs of a replayed flight, for the ratio printed by
`cargo bench -p quadload-control --bench mpc_replay` (which writes the QPs and calls this).

Input: a JSON file {"qps": [{"n", "m", "P": {"colptr", "rowval", "nzval"}, "q",
"A": {...}, "b", "inputs", "exact"}]} (P upper triangle, CSC; rows A x <= b; "exact" the
fast path's solution of the input variables). One OSQP problem is set up on the first QP
(not timed); every QP is then an update of P, q, A, u and a warm-started solve (timed, the
best of three passes), as an MPC would use OSQP. Prints one JSON line per setting: median
and worst seconds, mean iterations, unsolved count, and the largest input difference from
the exact solution.
"""

import json
import statistics
import subprocess
import sys
import time


def ensure_osqp():
    try:
        import osqp  # noqa: F401
    except ImportError:
        print("osqp_replay: installing osqp into this Python", file=sys.stderr)
        subprocess.check_call([sys.executable, "-m", "pip", "install", "-q", "osqp"])


def main(path):
    ensure_osqp()
    import numpy as np
    import osqp
    import scipy.sparse as sp

    qps = json.load(open(path))["qps"]

    def csc(m, rows, cols):
        return sp.csc_matrix(
            (np.array(m["nzval"]), np.array(m["rowval"]), np.array(m["colptr"])),
            shape=(rows, cols),
        )

    for eps in (1e-3, 1e-5):
        first = qps[0]
        n, m = first["n"], first["m"]
        solver = osqp.OSQP()
        solver.setup(
            P=csc(first["P"], n, n),
            q=np.array(first["q"]),
            A=csc(first["A"], m, n),
            l=np.full(m, -np.inf),
            u=np.array(first["b"]),
            eps_abs=eps,
            eps_rel=eps,
            warm_starting=True,
            polishing=False,
            verbose=False,
        )
        best = [float("inf")] * len(qps)
        iterations, unsolved, diff = 0, 0, 0.0
        for attempt in range(3):
            for k, qp in enumerate(qps):
                px = np.array(qp["P"]["nzval"])
                ax = np.array(qp["A"]["nzval"])
                q = np.array(qp["q"])
                u = np.array(qp["b"])
                started = time.perf_counter()
                solver.update(q=q, u=u, Px=px, Ax=ax)
                result = solver.solve()
                best[k] = min(best[k], time.perf_counter() - started)
                if attempt == 0:
                    iterations += result.info.iter
                    if result.info.status_val not in (1, 2):
                        unsolved += 1
                    else:
                        x = result.x[: qp["inputs"]]
                        diff = max(diff, float(np.max(np.abs(x - np.array(qp["exact"])))))
        print(
            json.dumps(
                {
                    "eps": eps,
                    "median": statistics.median(best),
                    "worst": max(best),
                    "iterations": iterations / len(qps),
                    "unsolved": unsolved,
                    "max_diff": diff,
                }
            ),
            flush=True,
        )


if __name__ == "__main__":
    main(sys.argv[1])
