"""Fly a planned reference in closed loop under fmpy: QuadLoadPlant.fmu with LqrTracker.fmu and
with MpcTracker.fmu (Gauss-Seidel at 10 ms: plant outputs -> controller inputs -> thrusts ->
plant), at the plan's input limits and at tighter ones. Writes each run as CSV and a figure of
the load's path, and prints the RMS load-position errors.

usage: python scripts/closed_loop.py SCENARIO.toml PLAN_DIR FMU_DIR OUT_DIR
"""
import shutil
import sys
import tempfile
import tomllib
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

STATES = ["y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q"]


class Unit:
    def __init__(self, fmu_path, name, tmp):
        self.md = read_model_description(str(fmu_path))
        self.dir = extract(str(fmu_path), unzipdir=str(Path(tmp) / name))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()

    def real(self, names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def set_real(self, names, values):
        self.fmu.setReal([self.vr[n] for n in names], list(values))


def fly(fmu_dir, controller, reference, rod, f_max, seconds, tmp, tag):
    plant = Unit(fmu_dir / "QuadLoadPlant.fmu", f"plant-{tag}", tmp)
    ctrl = Unit(fmu_dir / f"{controller}.fmu", f"{controller}-{tag}", tmp)
    for u in (plant, ctrl):
        u.fmu.setupExperiment(tolerance=1e-8, startTime=0.0)
    plant.fmu.setBoolean([plant.vr["rigid_rod"]], [rod])
    ctrl.fmu.setString([ctrl.vr["reference"]], [str(reference)])
    ctrl.set_real(["F_max"], [f_max])
    plant.fmu.enterInitializationMode()
    ctrl.fmu.enterInitializationMode()
    plant.fmu.exitInitializationMode()
    ctrl.set_real(STATES, plant.real(STATES))
    ctrl.fmu.exitInitializationMode()
    h, t, rows = 0.01, 0.0, []
    for _ in range(int(round(seconds / h))):
        x = plant.real(STATES)
        ctrl.set_real(STATES, x)
        u = ctrl.real(["F1", "F2", "y_L_ref", "z_L_ref"])
        plant.set_real(["F1", "F2"], u[:2])
        rows.append([t] + x + u)
        ctrl.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        plant.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t += h
    for u in (plant, ctrl):
        u.fmu.terminate()
        u.fmu.freeInstance()
    return np.array(rows)


def main():
    if len(sys.argv) != 5:
        print(__doc__, file=sys.stderr)
        return 2
    scenario, plan_dir, fmu_dir, out = map(Path, sys.argv[1:])
    sc = tomllib.loads(scenario.read_text())
    rod = sc.get("vehicle", {}).get("link", "cable") == "rod"
    reference = (plan_dir / "reference.csv").resolve()
    ref = np.genfromtxt(reference, delimiter=",", names=True)
    f_plan = sc["bounds"]["F_max"]
    peak = float(max(ref["F1"].max(), ref["F2"].max()))
    f_tight = round(0.85 * peak, 2)
    seconds = float(ref["time"][-1]) + 2.0
    out.mkdir(parents=True, exist_ok=True)
    header = ",".join(["time"] + STATES + ["F1", "F2", "y_L_ref", "z_L_ref"])
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        for limit_name, f_max in (("nominal", f_plan), ("tight", f_tight)):
            for controller in ("LqrTracker", "MpcTracker"):
                data = fly(fmu_dir, controller, reference, rod, f_max, seconds, tmp, f"{limit_name}")
                path = out / f"{controller}_{limit_name}.csv"
                np.savetxt(path, data, delimiter=",", header=header, comments="")
                err = np.hypot(data[:, 1] - data[:, 11], data[:, 2] - data[:, 12])
                results[(controller, limit_name)] = (data, float(np.sqrt(np.mean(err ** 2))), float(data[:, 9:11].max()))
                print(f"closed_loop {sc['name']}: {controller:10s} {limit_name:7s} (F_max {f_max:.2f} N): "
                      f"RMS load error {results[(controller, limit_name)][1]:.4f} m, max thrust "
                      f"{results[(controller, limit_name)][2]:.3f} N -> {path}")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon

    fig, axes = plt.subplots(1, 2, figsize=(13, 5), sharey=True)
    for ax, limit_name in zip(axes, ("nominal", "tight")):
        for o in sc.get("obstacles", []):
            ax.add_patch(Polygon(o["vertices"], closed=True, facecolor="#999999", edgecolor="black"))
        ax.plot(ref["y_L"], ref["z_L"], "k--", label="reference")
        for controller, color in (("LqrTracker", "#d62728"), ("MpcTracker", "#1f77b4")):
            data, rms, _ = results[(controller, limit_name)]
            ax.plot(data[:, 1], data[:, 2], color=color, label=f"{controller[:3].upper()} (RMS {rms:.3f} m)")
        f = f_plan if limit_name == "nominal" else f_tight
        ax.set_title(f"{sc['name']}: load path, F_max = {f:.2f} N ({limit_name})")
        ax.set_xlabel("y (m)")
        ax.set_aspect("equal")
        ax.set_xlim(sc["bounds"]["world"]["y"])
        ax.set_ylim(sc["bounds"]["world"]["z"])
        ax.legend(loc="upper left")
    axes[0].set_ylabel("z (m)")
    fig.tight_layout()
    png = out / "load_paths.png"
    fig.savefig(png, dpi=100)
    print(f"closed_loop {sc['name']}: wrote {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
