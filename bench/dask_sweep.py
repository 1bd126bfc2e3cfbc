"""Sweep throughput on a dask.distributed cluster against this machine's threads, in one run
(the machine is shared: compare the ratio, not the seconds).

    .venv/bin/python bench/dask_sweep.py [REFERENCE.csv] [--workers 2] [--repeats 3]

Starts a scheduler and WORKERS single-threaded workers on 127.0.0.1, flies
scenarios/sweeps/window.toml (120 runs, LQR and MPC) with the given reference (default: the
window plan of scripts/test.sh, target/plan-window/reference.csv) locally on WORKERS threads
and on the cluster, alternately, and prints runs per second and the ratio; checks that both
tables are the same bytes.
"""
import argparse
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import distributed

import quadload

REPO = Path(__file__).resolve().parents[1]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("reference", nargs="?", default=str(REPO / "target/plan-window/reference.csv"))
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args()
    dask = str(Path(sys.executable).with_name("dask"))
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    quiet = dict(stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--no-dashboard"], **quiet)]
    procs += [subprocess.Popen([dask, "worker", address, "--nthreads", "1", "--no-dashboard"],
                               **quiet) for _ in range(args.workers)]
    try:
        client = distributed.Client(address, timeout="60s")
        client.wait_for_workers(args.workers, timeout=120)
        work = Path(tempfile.mkdtemp(prefix="quadload-dask-bench-"))
        text = (REPO / "scenarios/sweeps/window.toml").read_text()
        sweep = work / "window.toml"
        sweep.write_text(text.replace('"../window.toml"',
                                      f'"{REPO / "scenarios/window.toml"}"\n'
                                      f'reference = "{args.reference}"'))
        runs = None
        for rep in range(args.repeats):
            t = time.perf_counter()
            local = quadload.sweep(sweep, work / "local", threads=args.workers, quiet=True)
            t_local = time.perf_counter() - t
            t = time.perf_counter()
            quadload.sweep(sweep, work / "dask", client=client, quiet=True)
            t_dask = time.perf_counter() - t
            runs = len(local)
            same = (work / "local/results.csv").read_bytes() == \
                (work / "dask/results.csv").read_bytes()
            print(f"repeat {rep}: {runs} runs: local {args.workers} threads {runs / t_local:.1f} "
                  f"runs/s, dask {args.workers} workers {runs / t_dask:.1f} runs/s "
                  f"(dask/local rate {t_local / t_dask:.2f}); tables equal: {same}")
        client.close()
    finally:
        for proc in procs:
            os.killpg(proc.pid, signal.SIGKILL)


if __name__ == "__main__":
    main()
