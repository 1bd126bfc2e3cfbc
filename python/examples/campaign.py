# %% [markdown]
# # A robustness campaign from Python
#
# Notebook-style (`# %%` cells: open it in Jupyter with jupytext, VS Code or Spyder, or run
# it as a script: `.venv/bin/python python/examples/campaign.py`). It plans the window
# scenario, builds the FMUs, flies one closed loop, then sweeps load mass and start offsets
# for both trackers and plots what came out. Outputs go to `out/example` (or
# `QUADLOAD_EXAMPLE_OUT`).

# %%
import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import quadload

REPO = Path(__file__).resolve().parents[2] if "__file__" in globals() else Path.cwd()
OUT = Path(os.environ.get("QUADLOAD_EXAMPLE_OUT", REPO / "out" / "example"))
OUT.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# ## Plan: minimum time through the window (OBCA, IPOPT)
# The reference table comes back as a numpy structured array, one field per column.

# %%
reference = quadload.plan(REPO / "scenarios" / "window.toml", OUT / "plan", starts=1)
print(f"planned flight: {reference['time'][-1]:.3f} s, {len(reference)} knots")

# %% [markdown]
# ## The FMUs, and the plant alone under quadload's master
# `simulate` takes fmpy's `simulate_fmu` arguments; `fmi_type="ModelExchange"` integrates
# the plant's ME interface instead.

# %%
fmus = quadload.build_fmus(OUT / "fmus", reference=OUT / "plan" / "reference.csv")
hover = quadload.simulate(OUT / "fmus" / "QuadLoadPlant.fmu", stop_time=1.0,
                          start_values={"m_L": 0.1})
print(f"{len(fmus)} FMUs; a 25 % heavier load at hover thrust sinks "
      f"{hover['z_L'][0] - hover['z_L'][-1]:.3f} m in 1 s")

# %% [markdown]
# ## A sweep: load mass x random start offsets, LQR and MPC
# The same file runs unchanged on a dask cluster:
# `quadload.sweep(file, out, client=distributed.Client("tcp://scheduler:8786"))`.

# %%
campaign = OUT / "campaign.toml"
campaign.write_text(f"""
scenario = "{REPO / 'scenarios' / 'window.toml'}"
reference = "{OUT / 'plan' / 'reference.csv'}"
controllers = ["lqr", "mpc"]
[grid]
load_mass_factor = [1.0, 1.25, 1.5]
[random]
runs = 8
seed = 1
start_offset_y = [-0.1, 0.1]
start_offset_z = [-0.05, 0.05]
[success]
goal_tolerance = 0.05
min_clearance = 0.0
""")
table = quadload.sweep(campaign, OUT / "sweep", quiet=True)
for controller in ["lqr", "mpc"]:
    for factor in [1.0, 1.25, 1.5]:
        rows = table[(table["controller"] == controller) & (table["load_mass_factor"] == factor)]
        print(f"{controller} load x{factor}: {rows['success'].mean():.0%} succeed, "
              f"least clearance {np.nanmin(rows['min_clearance']):.3f} m")

# %% [markdown]
# ## One of those flights, and the campaign's clearances
# The sweep's closed-loop packages are SSP files: `simulate` flies one.

# %%
flight = quadload.simulate(OUT / "sweep" / "packages" / "QuadLoadMpc.ssp", gauss_seidel=True,
                           stop_time=float(reference["time"][-1]) + 1.0, output_interval=0.01)
fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
left.plot(reference["y_L"], reference["z_L"], "k--", label="planned load")
left.plot(flight["plant.y_L"], flight["plant.z_L"], label="flown load (MPC)")
left.plot(flight["plant.y_Q"], flight["plant.z_Q"], label="flown quadrotor")
left.set_xlabel("y (m)"), left.set_ylabel("z (m)"), left.legend(), left.axis("equal")
for controller in ["lqr", "mpc"]:
    rows = table[table["controller"] == controller]
    right.scatter(rows["load_mass_factor"], rows["min_clearance"], label=controller, alpha=0.7)
right.set_xlabel("load mass factor"), right.set_ylabel("least clearance (m)"), right.legend()
fig.tight_layout()
fig.savefig(OUT / "campaign.png", dpi=100)
print(f"figure: {OUT / 'campaign.png'}")
