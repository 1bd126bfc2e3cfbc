"""quadload from Python: plan, build the FMUs, simulate, and sweep.

The same Rust library as the ``quadload`` command (``quadload._native``), with results as
numpy structured arrays like fmpy's::

    import quadload
    ref = quadload.plan("scenarios/window.toml", "out/plan")        # the reference table
    fmus = quadload.build_fmus("out/fmus", reference="out/plan/reference.csv")
    r = quadload.simulate("out/fmus/QuadLoadPlant.fmu", stop_time=1.0)
    r["z_L"][-1]
    table = quadload.sweep("scenarios/sweeps/window.toml", "out/sweep")   # every core
    table = quadload.sweep(..., client=dask.distributed.Client("tcp://host:8786"))

Errors of the library (a bad file, option or value; an FMU or solver that failed) raise
:class:`QuadloadError` with a message naming the file, the field and what was expected.
See ``python/README.md`` and ``python/examples/campaign.py``.
"""

from __future__ import annotations

import csv
import math
import os
import time
import warnings
from pathlib import Path
from typing import Iterable, Mapping, Optional, Sequence, Union

import numpy as np

from . import _native
from ._native import QuadloadError

__all__ = [
    "QuadloadError",
    "plan",
    "build_fmus",
    "simulate",
    "sweep",
    "read_table",
    "read_results",
]

PathLike = Union[str, os.PathLike]

_BUNDLED_LIBS = Path(__file__).with_name("_fmu_libs")


def _lib_dir(lib_dir: Optional[PathLike]) -> Optional[str]:
    """The FMU libraries: the argument, ``QUADLOAD_LIB_DIR``, else the package's own copy."""
    if lib_dir is not None:
        return os.fspath(lib_dir)
    if os.environ.get("QUADLOAD_LIB_DIR"):
        return os.environ["QUADLOAD_LIB_DIR"]
    if _BUNDLED_LIBS.is_dir():
        return os.fspath(_BUNDLED_LIBS)
    return None


def read_table(path: PathLike) -> np.ndarray:
    """A numeric CSV table with a header (``reference.csv``, a result file) as a structured
    array with one float64 field per column."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise QuadloadError(f"{path}: empty table (expected a header line)")
    names = [n.strip() for n in rows[0]]
    dtype = np.dtype([(n, np.float64) for n in names])
    out = np.empty(len(rows) - 1, dtype=dtype)
    for i, row in enumerate(rows[1:]):
        if len(row) != len(names):
            raise QuadloadError(
                f"{path}: line {i + 2}: {len(row)} fields, expected {len(names)}"
            )
        out[i] = tuple(float(v) if v != "" else math.nan for v in row)
    return out


def plan(
    scenario: PathLike, out: PathLike, *, quiet: bool = True, starts: Optional[int] = None
) -> np.ndarray:
    """Plans ``scenario`` (TOML) with the OBCA planner and IPOPT, writes ``reference.csv``,
    ``corridor.csv`` and ``plan.json`` into ``out``, and returns the reference table
    (``time``, the states, the inputs, the tension)."""
    reference = _native.plan(
        os.fspath(scenario), os.fspath(out), quiet=quiet, starts=starts
    )
    return read_table(reference)


def build_fmus(
    out: PathLike,
    *,
    reference: Union[None, PathLike, Sequence[PathLike]] = None,
    lib_dir: Optional[PathLike] = None,
) -> list:
    """Writes every FMU of the project into ``out`` (the controllers embed ``reference``:
    one table per vehicle, the corridor beside it when there is one); returns their paths."""
    if reference is None:
        references = []
    elif isinstance(reference, (str, os.PathLike)):
        references = [os.fspath(reference)]
    else:
        references = [os.fspath(r) for r in reference]
    paths = _native.build_fmus(
        os.fspath(out), lib_dir=_lib_dir(lib_dir), references=references
    )
    return [os.fspath(p) for p in paths]


_DTYPES = {"Real": np.float64, "Integer": np.int32, "Boolean": np.bool_}


def _value_text(value) -> str:
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    return str(value)


def _input_table(signals: np.ndarray):
    names = signals.dtype.names
    if not names or names[0] != "time":
        raise QuadloadError(
            "input: a structured array whose first field is 'time' (as fmpy's), "
            f"not fields {names}"
        )
    time_ = [float(t) for t in signals["time"]]
    columns = [[float(v) for v in signals[n]] for n in names[1:]]
    return (list(names[1:]), time_, columns)


def simulate(
    path: PathLike,
    *,
    start_time: Optional[float] = None,
    stop_time: Optional[float] = None,
    output_interval: Optional[float] = None,
    relative_tolerance: Optional[float] = None,
    start_values: Optional[Mapping[str, object]] = None,
    input: Optional[np.ndarray] = None,
    output: Optional[Iterable[str]] = None,
    fmi_type: Optional[str] = None,
    gauss_seidel: bool = False,
) -> np.ndarray:
    """Simulates an FMU with quadload's master as ``fmpy.simulate_fmu`` does (the same
    argument names and defaults), or an SSP system (``.ssp``/``.ssd``: stepped Jacobi as
    fmpy's ``simulate_ssp``, or ``gauss_seidel=True``). Returns a structured array: ``time``
    and one field per recorded variable (float64, int32 or bool by type)."""
    names, types, data, notes, discarded = _native.simulate(
        os.fspath(path),
        start_time=start_time,
        stop_time=stop_time,
        step=output_interval,
        relative_tolerance=relative_tolerance,
        start_values=[(k, _value_text(v)) for k, v in (start_values or {}).items()],
        input=None if input is None else _input_table(input),
        output=None if output is None else list(output),
        interface=fmi_type,
        gauss_seidel=gauss_seidel,
    )
    for w in notes:
        warnings.warn(w)
    flat = np.frombuffer(data, dtype="<f8").reshape(-1, len(names) + 1)
    dtype = np.dtype(
        [("time", np.float64)] + [(n, _DTYPES.get(t, np.float64)) for n, t in zip(names, types)]
    )
    result = np.empty(flat.shape[0], dtype=dtype)
    result["time"] = flat[:, 0]
    for k, n in enumerate(names):
        result[n] = flat[:, k + 1]
    if discarded is not None:
        warnings.warn(f"the FMU returned fmi2Discard: the run ended at t = {discarded}")
    return result


_RESULT_INTS = {"run", "sample"}
_RESULT_BOOLS = {"success", "completed"}
_RESULT_TEXT = {"controller": "U8", "estimation": "U8", "error": "O"}


def read_results(path: PathLike) -> np.ndarray:
    """A sweep's ``results.csv`` as a structured array: integers (``sample`` -1 without
    random samples), booleans, floats (NaN where the CSV is empty: a failed run's metrics,
    a clearance without obstacles), the controller's name, what it flew on (``estimation``:
    estimate, readings or truth) and the error message."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    names = rows[0]

    def kind(n):
        if n in _RESULT_INTS:
            return np.int64
        if n in _RESULT_BOOLS:
            return np.bool_
        return _RESULT_TEXT.get(n, np.float64)

    dtype = np.dtype([(n, kind(n)) for n in names])
    out = np.empty(len(rows) - 1, dtype=dtype)
    for i, row in enumerate(rows[1:]):
        values = []
        for n, v in zip(names, row):
            if n in _RESULT_INTS:
                values.append(int(v) if v != "" else -1)
            elif n in _RESULT_BOOLS:
                values.append(v == "true")
            elif n in _RESULT_TEXT:
                values.append(v)
            else:
                values.append(float(v) if v != "" else math.nan)
        out[i] = tuple(values)
    return out


def sweep(
    sweep_file: PathLike,
    out: PathLike,
    *,
    threads: Optional[int] = None,
    client=None,
    chunk: Optional[int] = None,
    retries: int = 3,
    lib_dir: Optional[PathLike] = None,
    quiet: bool = False,
) -> np.ndarray:
    """Runs the robustness campaign of ``sweep_file`` (TOML, ``scenarios/sweeps/README.md``)
    and writes its outputs into ``out`` (``results.csv``, ``summary.md``, figures...), as
    ``quadload sweep`` does; returns the results table (:func:`read_results`).

    Without ``client`` the runs fly in this process on ``threads`` threads (default: every
    core). With ``client`` (a ``dask.distributed.Client``, or a scheduler address) they fly on
    that cluster in chunks of ``chunk`` runs, each worker unpacking the FMUs once; a lost
    worker's chunks are run again by the scheduler, a chunk that raises is retried
    ``retries`` times, and the table equals the local one row for row."""
    if threads is not None and (not isinstance(threads, int) or threads < 1):
        raise QuadloadError(f"threads: a whole number >= 1, not {threads!r}")
    own = isinstance(client, str)
    if client is not None:
        from . import dask_sweep

        # Before planning: a scheduler that cannot be reached fails at once.
        dask_sweep._check_chunk(chunk)
        client = dask_sweep.connect(client)
    try:
        campaign = _native.Campaign(
            os.fspath(sweep_file), os.fspath(out), lib_dir=_lib_dir(lib_dir), quiet=quiet
        )
        started = time.perf_counter()
        if client is None:
            n = threads or os.cpu_count() or 1
            records = [campaign.fly_here(n, progress=not quiet)]
        else:
            records = dask_sweep.fly(
                client,
                campaign.bundle(),
                campaign.runs,
                chunk=chunk,
                retries=retries,
                progress=not quiet,
            )
        results = campaign.finish(records, time.perf_counter() - started)
    finally:
        if own:
            client.close()
    return read_results(results)
