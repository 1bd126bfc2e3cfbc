"""`quadload sweep` writes its tables twice, as CSV and as Parquet (issue 14); pyarrow reads
results.parquet and timings.parquet and they must hold exactly what results.csv and
timings.csv (read with Python's csv module) hold: the same columns in the same order, the
same number of rows, every number equal after float parsing, and an empty CSV field where the
Parquet file has a null.

The sweep is tiny: the window scenario with F_min = 1 N, both controllers, a rotor limit
factor of 1 and of 0.1 (F_max 0.57 N, below F_min: the controller refuses it, so half the
runs are failed rows with nulls for their metrics) and one random start offset. It flies the
window plan of scripts/test.sh (target/plan-window/reference.csv and its corridor.csv, or
QUADLOAD_REFERENCE), with ``target/release/quadload`` (or the binary in QUADLOAD_EXE), which
finds the FMU libraries next to itself.
"""
import csv
import math
import os
import subprocess
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from conftest import REPO


def quadload_exe():
    env = os.environ.get("QUADLOAD_EXE")
    exe = Path(env) if env else REPO / "target" / "release" / "quadload"
    if not exe.is_file():
        pytest.fail(f"{exe} does not exist: run `cargo build --release --workspace` (or set "
                    "QUADLOAD_EXE to a quadload binary)", pytrace=False)
    return str(exe)


def reference_csv():
    env = os.environ.get("QUADLOAD_REFERENCE")
    path = Path(env) if env else REPO / "target" / "plan-window" / "reference.csv"
    if not path.is_file():
        pytest.fail(f"{path} does not exist: run `quadload plan scenarios/window.toml --out "
                    "target/plan-window` (scripts/test.sh does)", pytrace=False)
    return path


@pytest.fixture(scope="module")
def sweep_out(tmp_path_factory):
    work = tmp_path_factory.mktemp("sweep")
    window = (REPO / "scenarios" / "window.toml").read_text()
    assert "F_min = 0.0" in window
    scenario = work / "window_f_min.toml"
    scenario.write_text(window.replace("F_min = 0.0", "F_min = 1.0"))
    sweep = work / "tiny.toml"
    sweep.write_text(
        f'scenario = "{scenario}"\nreference = "{reference_csv()}"\n'
        'controllers = ["lqr", "mpc"]\nafter_reference = 0.5\n'
        "[grid]\nrotor_limit_factor = [1.0, 0.1]\n"
        "[random]\nruns = 1\nseed = 5\nstart_offset_y = [-0.05, 0.05]\n"
    )
    out = work / "out"
    run = subprocess.run([quadload_exe(), "sweep", str(sweep), "--out", str(out), "--threads",
                          "2", "--quiet"], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    return out


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def csv_value(text, arrow_type):
    """A CSV field as the Parquet column's type would hold it (empty: null)."""
    if text == "":
        return None
    if pa.types.is_int64(arrow_type):
        return int(text)
    if pa.types.is_float64(arrow_type):
        return float(text)
    if pa.types.is_boolean(arrow_type):
        assert text in ("true", "false"), text
        return text == "true"
    assert pa.types.is_string(arrow_type), arrow_type
    return text


def assert_same_table(out, stem):
    header, rows = read_csv(out / f"{stem}.csv")
    table = pq.read_table(out / f"{stem}.parquet")
    assert table.column_names == header
    assert table.num_rows == len(rows)
    for k, name in enumerate(header):
        arrow_type = table.schema.field(name).type
        got = table.column(name).to_pylist()
        want = [csv_value(row[k], arrow_type) for row in rows]
        assert got == want, name
        # Nulls, never NaN.
        assert not any(isinstance(v, float) and math.isnan(v) for v in got), name
    return table


def test_results_parquet_holds_results_csv(sweep_out):
    table = assert_same_table(sweep_out, "results")
    schema = table.schema
    assert schema.field("run").type == pa.int64()
    assert not schema.field("run").nullable and schema.field("sample").nullable
    assert schema.field("sample").type == pa.int64()
    assert schema.field("rotor_limit_factor").type == pa.float64()
    assert schema.field("rms_load_error").type == pa.float64()
    assert schema.field("success").type == pa.bool_()
    assert schema.field("controller").type == pa.string()
    assert schema.field("error").type == pa.string()
    rows = table.to_pylist()
    assert [r["run"] for r in rows] == [0, 1, 2, 3]
    assert [r["controller"] for r in rows] == ["lqr", "lqr", "mpc", "mpc"]
    # Rotor limit 0.1 is refused: failed rows, their metrics null and their message kept.
    failed = [r for r in rows if r["rotor_limit_factor"] == 0.1]
    assert len(failed) == 2
    for r in failed:
        assert r["success"] is False and r["completed"] is False
        assert r["rms_load_error"] is None and r["min_clearance"] is None
        assert r["error"]
    for r in rows:
        if r["rotor_limit_factor"] == 1.0:
            assert r["error"] is None and r["completed"] is True
            assert r["rms_load_error"] is not None and r["min_clearance"] is not None


def test_timings_parquet_holds_timings_csv(sweep_out):
    table = assert_same_table(sweep_out, "timings")
    assert table.schema.field("wall_seconds").type == pa.float64()
    rows = table.to_pylist()
    mpc_flown = [r for r in rows if r["controller"] == "mpc" and r["run"] == 2]
    assert mpc_flown[0]["qp_solve_median"] is not None
    assert all(r["qp_solve_median"] is None for r in rows if r["controller"] == "lqr")
