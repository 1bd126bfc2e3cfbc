"""Draw a planned trajectory in the y-z plane: obstacles filled, the quadrotor and load boxes
at regular intervals with the link between them, and the paths of both bodies.

usage: python scripts/plot_plan.py SCENARIO.toml REFERENCE.csv OUT.png
"""
import sys
import tomllib
from pathlib import Path

import numpy as np


def box(center, angle, w, h):
    c, s = np.cos(angle), np.sin(angle)
    corners = np.array([[-w / 2, -h / 2], [w / 2, -h / 2], [w / 2, h / 2], [-w / 2, h / 2]])
    rot = np.array([[c, -s], [s, c]])
    return corners @ rot.T + center


def main() -> int:
    if len(sys.argv) != 4:
        print(__doc__, file=sys.stderr)
        return 2
    scenario_path, csv_path, png_path = map(Path, sys.argv[1:])
    sc = tomllib.loads(scenario_path.read_text())
    data = np.genfromtxt(csv_path, delimiter=",", names=True)
    length = sc.get("vehicle", {}).get("l", 1.0)
    qb, lb = sc["bodies"]["quadrotor"], sc["bodies"]["load"]
    t, yl, zl, phil, phiq = data["time"], data["y_L"], data["z_L"], data["phi_L"], data["phi_Q"]
    yq, zq = yl - length * np.sin(phil), zl + length * np.cos(phil)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon

    fig, ax = plt.subplots(figsize=(10, 6))
    for o in sc.get("obstacles", []):
        ax.add_patch(Polygon(o["vertices"], closed=True, facecolor="#888888", edgecolor="black", alpha=0.8))
    every = max(1, len(t) // 12)
    for k in range(0, len(t), every):
        ax.plot([yl[k], yq[k]], [zl[k], zq[k]], color="#444444", lw=0.8)
        ax.add_patch(Polygon(box([yq[k], zq[k]], phiq[k], qb["width"], qb["height"]), closed=True,
                             facecolor="#1f77b4", alpha=0.5, edgecolor="#1f77b4"))
        ax.add_patch(Polygon(box([yl[k], zl[k]], phil[k], lb["width"], lb["height"]), closed=True,
                             facecolor="#d62728", alpha=0.5, edgecolor="#d62728"))
    ax.plot(yq, zq, color="#1f77b4", label="quadrotor")
    ax.plot(yl, zl, color="#d62728", label="load")
    world = sc["bounds"]["world"]
    ax.set_xlim(world["y"])
    ax.set_ylim(world["z"])
    ax.set_aspect("equal")
    ax.set_xlabel("y (m)")
    ax.set_ylabel("z (m)")
    ax.set_title(f"{sc['name']}: planned trajectory, T = {t[-1]:.2f} s ({len(t) - 1} intervals)")
    ax.legend(loc="upper left")
    fig.tight_layout()
    fig.savefig(png_path, dpi=110)
    print(f"plot_plan: wrote {png_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
