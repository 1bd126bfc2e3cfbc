"""A sweep's runs on a dask.distributed cluster: the driver of ``quadload.sweep(...,
client=...)`` and of ``quadload sweep --dask ADDRESS``.

The bundle (``Campaign.bundle()``: the sweep file, the scenario, the reference and the
closed-loop packages) goes to every worker once (``Client.scatter(..., broadcast=True)``);
the run indices are cut into chunks, about four per worker thread so the scheduler handles
few tasks and a slow chunk does not hold the end; each task flies its chunk with the
worker's :class:`quadload._native.Crew`, made once per worker process from the bundle (the
FMUs unpacked once, instantiated once per thread and reset between runs). A chunk whose
worker dies is run again by the scheduler; one that raises is retried ``retries`` times. A
run whose FMU fails is not an exception: it is an outcome with its message.

Command line (what ``quadload sweep --dask`` runs)::

    python -m quadload.dask_sweep --scheduler tcp://127.0.0.1:8786 \\
        --bundle OUT/bundle.zip --records OUT/records.bin --runs N [--chunk N] [--quiet]

writes every chunk's encoded outcomes to ``--records``, each preceded by its length as 8
bytes little-endian.
"""

from __future__ import annotations

import argparse
import hashlib
import math
import sys
import threading
import time
from typing import List, Optional

from . import _native

_crews = {}
_crews_lock = threading.Lock()


def _crew(bundle: bytes, digest: str) -> "_native.Crew":
    """This process's crew for the bundle ``digest`` (made on first use)."""
    with _crews_lock:
        crew = _crews.get(digest)
        if crew is None:
            crew = _native.Crew(bundle)
            _crews[digest] = crew
        return crew


def fly_chunk(indices: List[int], bundle: bytes, digest: str) -> bytes:
    """The task: the runs ``indices`` flown by this worker's crew; their encoded outcomes."""
    return _crew(bundle, digest).fly(indices)


def chunks_of(runs: int, chunk: Optional[int], threads: int) -> List[List[int]]:
    """Run indices ``0..runs`` cut into chunks of ``chunk`` (default: about four chunks per
    worker thread, at most 50 runs each)."""
    if chunk is None:
        chunk = max(1, min(50, math.ceil(runs / (4 * max(1, threads)))))
    if chunk < 1:
        raise _native.QuadloadError(f"chunk: at least 1 run, not {chunk}")
    return [list(range(i, min(i + chunk, runs))) for i in range(0, runs, chunk)]


def fly(
    client,
    bundle: bytes,
    runs: int,
    *,
    chunk: Optional[int] = None,
    retries: int = 3,
    progress: bool = True,
) -> List[bytes]:
    """Flies the ``runs`` runs of ``bundle`` on the cluster of ``client`` (a
    ``distributed.Client`` or a scheduler address); the chunks' encoded outcomes in run
    order."""
    from distributed import Client, as_completed

    own = isinstance(client, str)
    if own:
        client = Client(client, timeout="30s")
    try:
        threads = sum(client.nthreads().values())
        if threads == 0:
            client.wait_for_workers(1, timeout=60)
            threads = sum(client.nthreads().values())
        chunks = chunks_of(runs, chunk, threads)
        digest = hashlib.sha256(bundle).hexdigest()[:20]
        [shared] = client.scatter([bundle], broadcast=True)
        if progress:
            print(
                f"sweep: {runs} runs in {len(chunks)} chunks on {len(client.nthreads())} "
                f"dask workers ({threads} threads)",
                file=sys.stderr,
            )
        futures = client.map(
            fly_chunk,
            chunks,
            bundle=shared,
            digest=digest,
            key=[f"quadload-sweep-{digest}-{k}" for k in range(len(chunks))],
            retries=retries,
            pure=False,
        )
        started = time.perf_counter()
        last = started
        done = 0
        size = {f.key: len(c) for f, c in zip(futures, chunks)}
        for future in as_completed(futures):
            done += size[future.key]
            now = time.perf_counter()
            if progress and (now - last >= 1.0 or done == runs):
                last = now
                rate = done / max(now - started, 1e-9)
                print(
                    f"sweep: {done}/{runs} runs ({100 * done / runs:.0f} %), "
                    f"{rate:.1f} runs/s, about {(runs - done) / max(rate, 1e-9):.0f} s left",
                    file=sys.stderr,
                )
        return client.gather(futures)
    finally:
        if own:
            client.close()


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m quadload.dask_sweep",
        description="Fly a quadload sweep bundle's runs on a dask.distributed cluster.",
    )
    parser.add_argument("--scheduler", required=True, help="scheduler address, tcp://host:port")
    parser.add_argument("--bundle", required=True, help="the sweep's bundle.zip")
    parser.add_argument("--records", required=True, help="where the outcomes go")
    parser.add_argument("--runs", type=int, required=True, help="the sweep's run count")
    parser.add_argument("--chunk", type=int, default=None, help="runs per task")
    parser.add_argument("--retries", type=int, default=3, help="retries of a failing task")
    parser.add_argument("--quiet", action="store_true", help="no progress lines")
    args = parser.parse_args(argv)
    try:
        with open(args.bundle, "rb") as f:
            bundle = f.read()
        records = fly(
            args.scheduler,
            bundle,
            args.runs,
            chunk=args.chunk,
            retries=args.retries,
            progress=not args.quiet,
        )
        with open(args.records, "wb") as f:
            for r in records:
                f.write(len(r).to_bytes(8, "little"))
                f.write(r)
    except (OSError, _native.QuadloadError) as e:
        print(f"quadload.dask_sweep: {e}", file=sys.stderr)
        return 1
    except Exception as e:  # the cluster's errors (timeouts, killed workers) as one line
        print(f"quadload.dask_sweep: {type(e).__name__}: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    # Run as `python -m`, this file is `__main__`, whose functions dask would pickle by
    # value (with the module's lock); the package's own module is pickled by name.
    from quadload.dask_sweep import main as _main

    sys.exit(_main())
