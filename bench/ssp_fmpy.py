"""The closed loop plant + LQR and plant + MPC SSP packages (`quadload ssp`, the FMUs' own limits)
over 10 s at a 10 ms step under fmpy's `simulate_ssp` (Jacobi), with the parameter values of the
SSD's bindings as its parameter_set: prints the wall time of each run (median of several), to
compare with `cargo bench -p quadload-master --bench closed_loop`.

usage: .venv/bin/python bench/ssp_fmpy.py [REFERENCE.csv]   (default target/plan-window/reference.csv)
"""
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd

REPO = Path(__file__).resolve().parents[1]
RUNS = 5


def parameter_set_of(ssp):
    ps = ParameterSet(name="bindings")
    for component in read_ssd(str(ssp)).system.elements:
        for binding in component.parameterBindings:
            for values in binding.parameterValues:
                for p in values.parameters:
                    ps.parameters.append(Parameter(name=f"{component.name}.{p.name}", type=p.type, value=p.value))
    return ps


def main():
    reference = Path(sys.argv[1]) if len(sys.argv) > 1 else REPO / "target" / "plan-window" / "reference.csv"
    quadload = REPO / "target" / "release" / "quadload"
    with tempfile.TemporaryDirectory() as tmp:
        print(f"fmpy {__import__('fmpy').__version__} simulate_ssp: closed loop over 10 s at 10 ms (Jacobi), median of {RUNS} runs")
        for controller in ("lqr", "mpc"):
            subprocess.run([str(quadload), "ssp", "--controller", controller, "--reference", str(reference), "--out", tmp],
                           check=True, stdout=subprocess.DEVNULL)
            ssp = Path(tmp) / f"QuadLoad{controller.capitalize()}.ssp"
            ps = parameter_set_of(ssp)
            walls = []
            for _ in range(RUNS):
                t0 = time.perf_counter()
                result = simulate_ssp(str(ssp), stop_time=10.0, step_size=0.01, parameter_set=ps)
                walls.append(time.perf_counter() - t0)
            print(f"plant + {controller}: {len(result)} steps, wall {statistics.median(walls) * 1e3:.2f} ms")


if __name__ == "__main__":
    main()
