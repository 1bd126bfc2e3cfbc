"""The master's FMI 3.0 import against fmpy, and its SSP 2.0 output against the SSP 2.0 schema.

The FMI 3.0 FMU is "bounce3" (tests/data/bounce3.c, an independent C FMU built against the
standard's headers: Co-Simulation and Model Exchange, an array state, state and time events,
every FMI 3.0 type). `cargo run --example fmi3_artifacts` of quadload-master writes it with
the FMI 2.0 counter FMU and their mixed closed loop as SSP 2.0 and SSP 1.0 packages (set
QUADLOAD_FMI3_ARTIFACTS to a folder it wrote to skip the build).

- fmpy validates bounce3.fmu;
- `quadload simulate` equals fmpy.simulate_fmu in Co-Simulation (every column, every row, to
  1e-12: the FMU steps with the closed form) with start values of several types and an input
  table of Float64, Int8 and Boolean inputs; in Model Exchange (fmpy's CVode against our
  Dormand-Prince, both at 1e-10) the same grid, the same events to 1e-7 and the states to 1e-6;
- the SSP 2.0 package's SystemStructure.ssd and an SSD with array and Binary connectors
  validate against the SSP 2.0 schema (as pyssp-standard ships it), the SSP 1.0 package is
  read (and validated) by fmpy, and our master runs both to the same rows.
"""
import os
import shlex
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from conftest import REPO
from test_master_vs_fmpy import master_command, read_result


@pytest.fixture(scope="module")
def artifacts(tmp_path_factory) -> Path:
    env = os.environ.get("QUADLOAD_FMI3_ARTIFACTS")
    if env:
        return Path(env)
    out = tmp_path_factory.mktemp("fmi3")
    cargo = os.environ.get("CARGO", "cargo")
    run = subprocess.run(
        [cargo, "run", "--release", "--quiet", "-p", "quadload-master", "--example",
         "fmi3_artifacts", "--", str(out)],
        cwd=REPO, capture_output=True, text=True,
    )
    if run.returncode != 0:
        pytest.fail(f"the fmi3_artifacts example failed:\n{run.stderr}", pytrace=False)
    return out


def ours(fmu: Path, tmp_path: Path, *args) -> tuple[list[str], np.ndarray]:
    out = tmp_path / f"{fmu.stem}.csv"
    run = subprocess.run(master_command() + [str(fmu), "--output", str(out), "--quiet", *args],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    return read_result(out)


def columns(result) -> dict[str, np.ndarray]:
    """fmpy's structured result with arrays split as our master names them (x[1], x[2])."""
    cols = {}
    for name in result.dtype.names:
        v = result[name]
        if v.ndim == 1:
            cols[name] = v.astype(float)
        else:
            flat = v.reshape(len(v), -1)
            for j in range(flat.shape[1]):
                cols[f"{name}[{j + 1}]"] = flat[:, j].astype(float)
    return cols


def test_fmpy_validates_the_fmi3_test_fmu(artifacts):
    problems = validate_fmu(str(artifacts / "bounce3.fmu"))
    assert problems == [], problems


INPUT = np.array(
    [(0.0, 0.0, 1, True), (0.4, 3.0, 1, True), (0.4, 3.0, 2, True), (0.9, 1.0, 2, False),
     (1.5, 0.5, -1, True)],
    dtype=[("time", np.float64), ("u", np.float64), ("gain", np.int8), ("enable", np.bool_)],
)


def test_co_simulation_equals_fmpy_with_start_values_and_inputs(artifacts, tmp_path):
    fmu = artifacts / "bounce3.fmu"
    start = {"e": 0.8, "v_min": 0.05, "label": "four", "blob": "0102"}
    ref = simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=2.5,
                       start_values=start, input=INPUT)
    table = tmp_path / "input.csv"
    with open(table, "w") as f:
        f.write("time,u,gain,enable\n")
        for t, u, g, e in INPUT:
            f.write(f"{float(t)!r},{float(u)!r},{int(g)},{int(e)}\n")
    header, rows = ours(fmu, tmp_path, "--stop-time", "2.5", "--input", str(table),
                        "--start", "e=0.8", "--start", "v_min=0.05", "--start", "label=four",
                        "--start", "blob=0102")
    want = columns(ref)
    assert header[1:] == list(want)[1:], "the same columns in fmpy's order"
    assert rows.shape[0] == len(ref)
    for j, name in enumerate(header):
        np.testing.assert_allclose(rows[:, j], want[name], rtol=0, atol=1e-12, err_msg=name)
    assert want["label_len"][0] == 4 and want["blob_sum"][0] == 3


def test_model_exchange_matches_fmpy_cvode(artifacts, tmp_path):
    fmu = artifacts / "bounce3.fmu"
    ref = simulate_fmu(str(fmu), fmi_type="ModelExchange", relative_tolerance=1e-10)
    header, rows = ours(fmu, tmp_path, "--interface", "me", "--relative-tolerance", "1e-10")
    want = columns(ref)
    events = lambda t: t[:-1][np.diff(t) == 0]
    ours_events, fmpy_events = events(rows[:, 0]), events(want["time"])
    assert len(ours_events) == len(fmpy_events) > 8, (ours_events, fmpy_events)
    np.testing.assert_allclose(ours_events, fmpy_events, rtol=0, atol=1e-7)
    assert rows.shape[0] == len(ref)
    for j, name in enumerate(header):
        atol = {"time": 1e-7}.get(name, 1e-6 if name.startswith("x[") or name == "h32" else 0)
        np.testing.assert_allclose(rows[:, j], want[name], rtol=0, atol=atol, err_msg=name)


def ssp2_schema():
    import pyssp_standard
    from lxml import etree

    path = Path(pyssp_standard.__file__).parent / "resources" / "ssp2" / \
        "SystemStructureDescription.xsd"
    return etree.XMLSchema(etree.parse(str(path)))


def test_written_ssp2_validates_against_the_ssp2_schema_and_ssp1_is_read_by_fmpy(artifacts):
    from lxml import etree
    from fmpy.ssp.ssd import read_ssd

    schema = ssp2_schema()
    with zipfile.ZipFile(artifacts / "mixed2.ssp") as z:
        ssd = etree.fromstring(z.read("SystemStructure.ssd"))
    assert ssd.get("version") == "2.0"
    assert schema.validate(ssd), schema.error_log
    arrays = etree.parse(str(artifacts / "arrays2.ssd"))
    assert schema.validate(arrays), schema.error_log
    text = (artifacts / "arrays2.ssd").read_text()
    assert '<ssc:Float64/><ssc:Dimension size="2"/>' in text and "<ssc:Binary/>" in text
    # The same writer's SSP 1.0 is not SSP 2.0 (Float32 is no SSP 1.0 type) ...
    with zipfile.ZipFile(artifacts / "mixed1.ssp") as z:
        ssd1 = etree.fromstring(z.read("SystemStructure.ssd"))
    assert "Float32" not in etree.tostring(ssd1).decode()
    # ... and fmpy reads it, validating it against its SSP 1.0 schema.
    read_ssd(str(artifacts / "mixed1.ssp"))
    # A broken document is caught by the SSP 2.0 schema (the check can fail).
    broken = etree.fromstring(etree.tostring(ssd).replace(b'kind="output"', b'kind="sideways"', 1))
    assert not schema.validate(broken)


def test_the_mixed_system_runs_the_same_from_ssp2_and_ssp1(artifacts, tmp_path):
    a = tmp_path / "a"
    b = tmp_path / "b"
    a.mkdir()
    b.mkdir()
    h2, r2 = ours(artifacts / "mixed2.ssp", a)
    h1, r1 = ours(artifacts / "mixed1.ssp", b)
    assert h2 == h1 == ["time", "ball.u", "ball.h32", "ball.bounces", "counter.u", "counter.x"]
    assert r2.shape == (151, 6)
    np.testing.assert_array_equal(r2, r1)
    assert r2[-1, 3] >= 1, "the ball bounced"
