"""The quadload Python package does what the ``quadload`` command does, from Python: the same
files byte for byte (a plan, the FMUs' model descriptions, a simulation, a sweep's table), the
results as numpy structured arrays like fmpy's, and the library's errors as QuadloadError
naming what is wrong."""
import csv
import os
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest

import quadload
from package_testing import REPO, quadload_exe, reference_csv, write_sweep


def run_cli(*args):
    done = subprocess.run([quadload_exe(), *map(str, args)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done


def test_plan_writes_the_cli_s_reference_and_returns_it(tmp_path):
    scenario = REPO / "scenarios" / "window.toml"
    table = quadload.plan(scenario, tmp_path / "py", starts=1)
    run_cli("plan", scenario, "--out", tmp_path / "cli", "--starts", "1", "--workers", "1",
            "--quiet")
    assert (tmp_path / "py" / "reference.csv").read_bytes() == \
        (tmp_path / "cli" / "reference.csv").read_bytes()
    assert (tmp_path / "py" / "corridor.csv").is_file()
    assert table.dtype.names[:3] == ("time", "y_L", "z_L")
    with open(tmp_path / "cli" / "reference.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert len(table) == len(rows) - 1
    assert table["time"][0] == 0.0 and np.all(np.diff(table["time"]) > 0)
    assert table["z_L"][-1] == float(rows[-1][2])


def test_build_fmus_packages_every_fmu_with_the_bundled_libraries(tmp_path):
    paths = quadload.build_fmus(tmp_path, reference=reference_csv())
    names = sorted(p.rsplit("/", 1)[-1] for p in paths)
    assert names == sorted(["QuadLoadPlant.fmu", "QuadrotorPlant.fmu", "LqrTracker.fmu",
                            "MpcTracker.fmu", "QuadrotorLqr.fmu", "QuadrotorMpc.fmu",
                            "QuadLoadSensor.fmu", "QuadrotorSensor.fmu",
                            "QuadLoadEstimator.fmu", "QuadrotorEstimator.fmu"])
    run_cli("fmu", "--out", tmp_path / "cli", "--reference", reference_csv())
    for name in names:
        with zipfile.ZipFile(tmp_path / name) as ours, \
                zipfile.ZipFile(tmp_path / "cli" / name) as theirs:
            assert ours.read("modelDescription.xml") == theirs.read("modelDescription.xml")
            assert sorted(ours.namelist()) == sorted(theirs.namelist())
    with zipfile.ZipFile(tmp_path / "MpcTracker.fmu") as mpc:
        assert "resources/reference.csv" in mpc.namelist()


def plant_fmu():
    """QuadLoadPlant.fmu as scripts/test.sh packages it (QUADLOAD_FMU_DIR)."""
    folder = Path(os.environ.get("QUADLOAD_FMU_DIR", REPO / "target" / "fmus"))
    path = folder / "QuadLoadPlant.fmu"
    if not path.is_file():
        pytest.fail(f"{path} does not exist: scripts/test.sh packages it", pytrace=False)
    return path


def read_cli_result(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], [[float(v) if v not in ("true", "false") else float(v == "true")
                      for v in row] for row in rows[1:]]


@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
def test_simulate_equals_the_cli_with_inputs_and_start_values(tmp_path, fmi_type):
    fmu = plant_fmu()
    signals = np.array([(0.0, 2.9, 2.9), (0.5, 2.9, 2.95), (1.0, 2.8, 2.9)],
                       dtype=[("time", "f8"), ("F1", "f8"), ("F2", "f8")])
    result = quadload.simulate(fmu, stop_time=1.0, output_interval=0.01, input=signals,
                               start_values={"m_L": 0.1, "y_L": 0.25}, fmi_type=fmi_type)
    table = tmp_path / "input.csv"
    table.write_text("time,F1,F2\n0,2.9,2.9\n0.5,2.9,2.95\n1,2.8,2.9\n")
    cli = tmp_path / "cli.csv"
    run_cli("simulate", fmu, "--stop-time", "1", "--step", "0.01", "--input", table,
            "--start", "m_L=0.1", "--start", "y_L=0.25", "--output", cli, "--quiet",
            "--interface", "cs" if fmi_type == "CoSimulation" else "me")
    header, rows = read_cli_result(cli)
    assert list(result.dtype.names) == header
    assert result.dtype["cable_slack"] == np.bool_
    assert len(result) == len(rows) == 101
    for k, name in enumerate(header):
        np.testing.assert_array_equal(result[name].astype(float), [r[k] for r in rows],
                                      err_msg=name)
    assert result["y_L"][0] == 0.25
    # The heavier load and the thrust step move it: not the hover start.
    assert abs(result["z_L"][-1] - result["z_L"][0]) > 1e-3


def test_errors_name_what_is_wrong(tmp_path):
    with pytest.raises(quadload.QuadloadError, match="nowhere.fmu"):
        quadload.simulate(tmp_path / "nowhere.fmu")
    with pytest.raises(quadload.QuadloadError, match="no_such_variable"):
        quadload.simulate(plant_fmu(), start_values={"no_such_variable": 1.0})
    with pytest.raises(quadload.QuadloadError, match="input"):
        quadload.simulate(plant_fmu(), input=np.zeros(2, dtype=[("F1", "f8")]))
    bad = write_sweep(tmp_path, "bad", "[grid]\nload_mass_factor = [-1.0]\n")
    with pytest.raises(quadload.QuadloadError, match=r"grid\.load_mass_factor"):
        quadload.sweep(bad, tmp_path / "out", quiet=True)
    with pytest.raises(quadload.QuadloadError, match="missing.toml"):
        quadload.plan(tmp_path / "missing.toml", tmp_path / "plan")


def test_sweep_here_equals_the_cli_s_table(tmp_path):
    sweep = write_sweep(
        tmp_path, "small",
        'controllers = ["lqr", "mpc"]\nafter_reference = 0.5\n'
        "[grid]\nrotor_limit_factor = [1.0, 0.1]\n"
        "[random]\nruns = 3\nseed = 11\nstart_offset_y = [-0.05, 0.05]\n",
        f_min=1.0)
    table = quadload.sweep(sweep, tmp_path / "py", threads=2, quiet=True)
    run_cli("sweep", sweep, "--out", tmp_path / "cli", "--threads", "1", "--quiet")
    for name in ["results.csv", "results.parquet"]:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes()
    assert len(table) == 12
    assert list(table["run"]) == list(range(12))
    failed = table[table["rotor_limit_factor"] == 0.1]
    assert len(failed) == 6 and not failed["success"].any()
    assert all("F_max" in e for e in failed["error"])
    assert np.isnan(failed["rms_load_error"]).all()
    flown = table[table["rotor_limit_factor"] == 1.0]
    assert flown["completed"].all() and np.isfinite(flown["rms_load_error"]).all()
    assert set(table["controller"]) == {"lqr", "mpc"}
