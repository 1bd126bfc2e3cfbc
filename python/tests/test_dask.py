"""Sweeps on a real dask.distributed cluster on 127.0.0.1 (``dask scheduler`` and two
``dask worker`` processes of this venv): a 200-run sweep gives the same table there as on
this machine's threads, through ``quadload.sweep(..., client=...)`` and through
``quadload sweep --dask``; and a sweep whose worker is killed in the middle still gets every
row, equal to the local ones.

The sweep: the window plan with the LQR, a rotor limit factor of 1 and of 0.1 (F_max below
F_min = 1 N: the controller refuses the run, a failed row with its message) times 100 random
start offsets.
"""
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import quadload
from package_testing import quadload_exe, write_sweep

distributed = pytest.importorskip("distributed")

BODY = ('controllers = ["lqr"]\nafter_reference = 0.5\n'
        "[grid]\nrotor_limit_factor = [1.0, 0.1]\n"
        "[random]\nruns = 100\nseed = 2024\n"
        "start_offset_y = [-0.1, 0.1]\nstart_offset_z = [-0.05, 0.05]\n")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Cluster:
    """A scheduler and workers, each its own process group (a worker's nanny and the
    worker are killed together)."""

    def __init__(self, folder: Path, workers: int):
        dask = str(Path(sys.executable).with_name("dask"))
        port = free_port()
        self.address = f"tcp://127.0.0.1:{port}"
        self.logs = []
        self.workers = []
        self.client = None
        # Scratch space (dask's, the crews' folders) inside the test's folder: a killed
        # worker leaves nothing in /tmp.
        self.env = dict(os.environ, TMPDIR=str(folder))
        self.scheduler = self._start(folder, "scheduler",
                                     [dask, "scheduler", "--host", "127.0.0.1", "--port",
                                      str(port), "--no-dashboard"])
        try:
            self.workers = [
                self._start(folder, f"worker{k}",
                            [dask, "worker", self.address, "--nthreads", "1", "--nworkers",
                             "1", "--no-dashboard", "--name", f"w{k}",
                             "--local-directory", str(folder / f"worker{k}")])
                for k in range(workers)
            ]
            self.client = distributed.Client(self.address, timeout="60s")
            self.client.wait_for_workers(workers, timeout=120)
        except BaseException:
            self.close()
            raise

    def _start(self, folder, name, command):
        log = open(folder / f"{name}.log", "w")
        self.logs.append(log)
        return subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT,
                                start_new_session=True, env=self.env)

    def kill(self, process):
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()

    def close(self):
        if self.client is not None:
            self.client.close()
        for p in self.workers + [self.scheduler]:
            if p.poll() is None:
                self.kill(p)
        for log in self.logs:
            log.close()


@pytest.fixture(scope="module")
def local(tmp_path_factory):
    """The sweep flown on this machine's threads."""
    folder = tmp_path_factory.mktemp("local")
    sweep = write_sweep(folder, "campaign", BODY, f_min=1.0)
    table = quadload.sweep(sweep, folder / "out", threads=2, quiet=True)
    return sweep, folder / "out", table


@pytest.fixture
def cluster(tmp_path):
    c = Cluster(tmp_path, workers=2)
    yield c
    c.close()


def assert_same_outputs(a: Path, b: Path):
    for name in ["results.csv", "results.parquet"]:
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


def test_a_200_run_sweep_on_dask_equals_the_local_one(local, cluster, tmp_path):
    sweep, local_out, local_table = local
    assert len(local_table) == 200
    failed = local_table[~local_table["completed"]]
    assert len(failed) == 100 and all("F_max" in e for e in failed["error"])
    assert local_table[local_table["rotor_limit_factor"] == 1.0]["success"].all()

    table = quadload.sweep(sweep, tmp_path / "dask", client=cluster.client, quiet=True)
    assert_same_outputs(local_out, tmp_path / "dask")
    for name in local_table.dtype.names:
        np.testing.assert_array_equal(table[name], local_table[name], err_msg=name)
    # Both workers flew chunks, each from its one crew.
    per_worker = cluster.client.run(
        lambda: len(__import__("quadload.dask_sweep").dask_sweep._crews))
    assert sorted(per_worker.values()) == [1, 1], per_worker

    env = dict(os.environ, QUADLOAD_PYTHON=sys.executable)
    done = subprocess.run([quadload_exe(), "sweep", str(sweep), "--out", str(tmp_path / "cli"),
                           "--dask", cluster.address, "--chunk", "7", "--quiet"],
                          capture_output=True, text=True, env=env)
    assert done.returncode == 0, done.stderr
    assert_same_outputs(local_out, tmp_path / "cli")


def test_an_unreachable_scheduler_is_an_error_naming_it_before_anything_is_planned(local,
                                                                                 tmp_path):
    sweep, _, _ = local
    address = f"tcp://127.0.0.1:{free_port()}"
    with pytest.raises(quadload.QuadloadError, match=address):
        quadload.sweep(sweep, tmp_path / "out", client=address, quiet=True)
    assert not (tmp_path / "out").exists()
    with pytest.raises(quadload.QuadloadError, match="chunk"):
        quadload.sweep(sweep, tmp_path / "out", client=address, chunk=0, quiet=True)
    with pytest.raises(quadload.QuadloadError, match="threads"):
        quadload.sweep(sweep, tmp_path / "out", threads=0, quiet=True)


def test_a_worker_killed_mid_sweep_loses_no_row(local, cluster, tmp_path):
    sweep, local_out, _ = local
    outcome = {}

    def fly():
        try:
            outcome["table"] = quadload.sweep(sweep, tmp_path / "dask", client=cluster.address,
                                              chunk=4, quiet=True)
        except BaseException as e:  # reported by the assertion below
            outcome["error"] = e

    flying = threading.Thread(target=fly, daemon=True)
    flying.start()

    def finished_chunks(dask_scheduler):
        return sum(1 for key, ts in dask_scheduler.tasks.items()
                   if str(key).startswith("quadload-sweep-") and ts.state == "memory")

    deadline = time.monotonic() + 300
    while (done := cluster.client.run_on_scheduler(finished_chunks)) < 5:
        assert flying.is_alive() and time.monotonic() < deadline, outcome
        time.sleep(0.05)
    cluster.kill(cluster.workers[0])
    # Killed mid-sweep: most of the 50 chunks were still to come (and the ones the dead
    # worker held are lost with it).
    assert done < 25, done
    flying.join(timeout=600)
    assert not flying.is_alive()
    assert "error" not in outcome, outcome.get("error")
    assert len(outcome["table"]) == 200
    assert len(cluster.client.nthreads()) == 1
    assert_same_outputs(local_out, tmp_path / "dask")
