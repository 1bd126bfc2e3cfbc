"""Open-loop hover-and-tilt flight of QuadLoadPlant.fmu under fmpy.

Hover for 1 s, a short differential-thrust pulse that tilts the quadrotor and swings the
load, the opposite pulse that levels it, then hover thrust again. Writes the results as CSV
and a figure, and prints where they went.

usage: python scripts/hover_and_tilt.py FMU OUT_DIR
"""
import sys
import time
from pathlib import Path

import numpy as np
from fmpy import simulate_fmu


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    fmu, out = Path(sys.argv[1]), Path(sys.argv[2])
    if not fmu.is_file():
        print(f"hover_and_tilt: {fmu} does not exist (run `quadload fmu --out {fmu.parent}` first)", file=sys.stderr)
        return 1
    out.mkdir(parents=True, exist_ok=True)

    m_q, m_l, g = 0.5, 0.08, 9.81
    hover = (m_q + m_l) * g / 2
    pulse = 0.05  # N of differential thrust: 8.6 rad/s^2 of pitch acceleration
    # Tilt (pulse, counter-pulse: about 11 degrees), fly tilted for 1 s, level again the same
    # way. Breakpoints with repeated times are step changes of the thrusts.
    seq = [(1.0, pulse), (1.15, -pulse), (1.3, 0.0), (2.3, -pulse), (2.45, pulse), (2.6, 0.0)]
    t_pts, d_pts = [0.0], [0.0]
    for t_switch, d in seq:
        t_pts += [t_switch, t_switch]
        d_pts += [d_pts[-1], d]
    t_pts.append(5.0)
    d_pts.append(0.0)
    signals = np.array(
        [(t, hover - d, hover + d) for t, d in zip(t_pts, d_pts)],
        dtype=[("time", np.float64), ("F1", np.float64), ("F2", np.float64)],
    )
    started = time.perf_counter()
    result = simulate_fmu(
        str(fmu),
        stop_time=5.0,
        step_size=0.01,
        output_interval=0.01,
        input=signals,
        relative_tolerance=1e-8,
    )
    elapsed = time.perf_counter() - started

    csv = out / "hover_and_tilt.csv"
    names = result.dtype.names
    np.savetxt(csv, np.column_stack([result[n].astype(float) for n in names]), delimiter=",",
               header=",".join(names), comments="")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    t = result["time"]
    axes[0].plot(t, np.degrees(result["phi_Q"]), label=r"$\phi_Q$ (quadrotor pitch)")
    axes[0].plot(t, np.degrees(result["phi_L"]), label=r"$\phi_L$ (cable angle)")
    axes[0].set_ylabel("angle (deg)")
    axes[0].legend()
    axes[1].plot(t, result["y_L"], label="$y_L$ load")
    axes[1].plot(t, result["y_Q"], "--", label="$y_Q$ quadrotor")
    axes[1].plot(t, result["z_L"], label="$z_L$ load")
    axes[1].plot(t, result["z_Q"], "--", label="$z_Q$ quadrotor")
    axes[1].set_ylabel("position (m)")
    axes[1].legend(ncol=2)
    axes[2].plot(t, result["T"], label="cable tension T")
    axes[2].axhline(m_l * g, color="grey", lw=0.8, ls=":", label="$m_L g$")
    axes[2].set_ylabel("tension (N)")
    axes[2].set_xlabel("time (s)")
    axes[2].legend()
    fig.suptitle("QuadLoadPlant.fmu under fmpy: hover, tilt, fly tilted, level (open loop)")
    fig.tight_layout()
    png = out / "hover_and_tilt.png"
    fig.savefig(png, dpi=110)

    slack = int(np.count_nonzero(result["cable_slack"]))
    print(f"hover_and_tilt: 500 steps of 10 ms under fmpy in {elapsed:.2f} s; "
          f"max |phi_L| = {np.degrees(np.abs(result['phi_L']).max()):.1f} deg, "
          f"min T = {result['T'].min():.3f} N, slack samples = {slack}")
    print(f"hover_and_tilt: wrote {csv}")
    print(f"hover_and_tilt: wrote {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
