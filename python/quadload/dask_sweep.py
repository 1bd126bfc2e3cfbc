"""A sweep's runs on a dask.distributed cluster: the driver of ``quadload.sweep(...,
client=...)`` and of ``quadload sweep --dask ADDRESS``.

The bundle (``Campaign.bundle()``: the sweep file, the scenario, the reference and the
closed-loop packages) goes to every worker once (``Client.scatter(..., broadcast=True)``);
the run indices are cut into chunks, about four per worker thread so the scheduler handles
few tasks and a slow chunk does not hold the end; each task flies its chunk with the
worker's :class:`quadload._native.Crew`, made once per worker process from the bundle (the
FMUs unpacked once per thread that flies; instantiated once per chunk, reset between its
runs). A chunk whose
worker dies is run again by the scheduler (up to its ``allowed-failures``, 3 by default);
one that raises is retried ``retries`` times. A run whose FMU fails is not an exception: it
is an outcome with its message.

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
import uuid
from typing import List, Optional

from . import _native

_crews = {}
_crews_lock = threading.Lock()
# Crews kept per worker process: the sweep at hand and the one before (two clients may
# share a cluster); an older one is dropped, freeing its FMUs and its scratch folder.
_KEEP = 2


def _crew(bundle: bytes, digest: str) -> "_native.Crew":
    """This process's crew for the bundle ``digest`` (made on first use)."""
    with _crews_lock:
        crew = _crews.pop(digest, None)
        if crew is None:
            crew = _native.Crew(bundle)
        _crews[digest] = crew  # the most recently used last
        while len(_crews) > _KEEP:
            _crews.pop(next(iter(_crews)))
        return crew


def fly_chunk(indices: List[int], bundle: bytes, digest: str) -> bytes:
    """The task: the runs ``indices`` flown by this worker's crew; their encoded outcomes."""
    return _crew(bundle, digest).fly(indices)


def _check_chunk(chunk) -> None:
    if chunk is not None and (not isinstance(chunk, int) or chunk < 1):
        raise _native.QuadloadError(f"chunk: a whole number of runs >= 1, not {chunk!r}")


def connect(client):
    """``client``, or a new ``distributed.Client`` of the scheduler address ``client`` (a
    :class:`QuadloadError` naming the address when it cannot be reached), with a worker."""
    from distributed import Client

    if isinstance(client, str):
        try:
            client = Client(client, timeout="30s")
        except (OSError, TimeoutError) as e:
            raise _native.QuadloadError(
                f"dask scheduler {client}: not reachable within 30 s ({e})"
            ) from None
    if not client.nthreads():
        try:
            client.wait_for_workers(1, timeout=60)
        except TimeoutError:
            raise _native.QuadloadError(
                f"dask scheduler {client.scheduler.address}: no worker joined within 60 s"
            ) from None
    return client


def chunks_of(runs: int, chunk: Optional[int], threads: int) -> List[List[int]]:
    """Run indices ``0..runs`` cut into chunks of ``chunk`` (default: about four chunks per
    worker thread, at most 50 runs each)."""
    if chunk is None:
        chunk = max(1, min(50, math.ceil(runs / (4 * max(1, threads)))))
    _check_chunk(chunk)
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
    from distributed import as_completed

    _check_chunk(chunk)
    if runs == 0:
        return []
    own = isinstance(client, str)
    client = connect(client)
    try:
        threads = sum(client.nthreads().values())
        chunks = chunks_of(runs, chunk, threads)
        digest = hashlib.sha256(bundle).hexdigest()[:20]
        call = uuid.uuid4().hex[:12]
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
            # Unique to this call: the scheduler merges tasks of equal keys, and another
            # sweep of the same bundle may be running with other chunks.
            key=[f"quadload-sweep-{digest}-{call}-{k}" for k in range(len(chunks))],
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
        return 2 if "dask scheduler" in str(e) else 1
    except Exception as e:  # the cluster's errors (timeouts, killed workers) as one line
        print(f"quadload.dask_sweep: {type(e).__name__}: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    # Run as `python -m`, this file is `__main__`, whose functions dask would pickle by
    # value (with the module's lock); the package's own module is pickled by name.
    from quadload.dask_sweep import main as _main

    sys.exit(_main())
