"""Benchmark: speed-up of a Monte Carlo sweep on 2 cores over 1 core (target >= 1.8x).

The sweep is ``fricomp montecarlo``'s: CASES randomised paper plants x every
controller (PI, oracle, Coulomb FF, LuGre observer, Friedland-Park, neuro-fuzzy
with its pre-training and learning phase) x both sensors, on the Fig. 8 sine,
through :func:`fricomp.sweep.run_sweep` with its per-case JSON-lines writing.
"1 core" is ``workers=1`` (in this process, no pool); "2 cores" is
``workers=2`` (a ProcessPoolExecutor, its start-up included in the time). Each
timing starts from an empty results file; the median of REPEATS is reported,
and the two results are checked to be identical.

    .venv/bin/python bench/bench_sweep.py [--cases 20] [--repeats 5] [--dask]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import tempfile
import time

from fricomp import montecarlo
from fricomp.sweep import default_workers, run_sweep


def core_stamp() -> float:
    """mtime of the compiled core: fresh worker processes load whatever is on disk now."""
    import fricomp._core

    return os.stat(fricomp._core.__file__).st_mtime


def timed(specs, workers=None, scheduler=None):
    with tempfile.TemporaryDirectory() as d:
        start = time.perf_counter()
        out = run_sweep(
            specs,
            montecarlo.montecarlo_case,
            os.path.join(d, "cases.jsonl"),
            workers=workers,
            scheduler=scheduler,
            progress=False,
        )
        return time.perf_counter() - start, out.results


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=20)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--dask", action="store_true", help="also time a 2-process dask LocalCluster")
    args = ap.parse_args()
    stamp = core_stamp()  # the core this process loaded at import
    specs = montecarlo.montecarlo_specs(cases=args.cases, seed=1)
    cores = default_workers()
    print(
        f"Monte Carlo sweep: {len(specs)} cases ({args.cases} plants x 6 controllers x 2 sensors), "
        f"{args.repeats} repeats, {cores} cores available, {platform.processor() or platform.machine()}"
    )
    if cores < 2:
        print("only one core available: no speed-up to measure")
        return 0
    timed(specs[:12], workers=1)  # warm-up (imports, caches)
    one, two, ref = [], [], None
    for _ in range(args.repeats):
        t1, r1 = timed(specs, workers=1)
        t2, r2 = timed(specs, workers=2)
        if r1 != r2:
            print("MISMATCH: the 2-core results differ from the 1-core results")
            return 1
        ref = r1
        one.append(t1)
        two.append(t2)
    m1, m2 = statistics.median(one), statistics.median(two)
    print(f"1 core : median {m1:.2f} s  ({len(specs) / m1:.0f} cases/s)  runs: " + ", ".join(f"{t:.2f}" for t in one))
    print(f"2 cores: median {m2:.2f} s  ({len(specs) / m2:.0f} cases/s)  runs: " + ", ".join(f"{t:.2f}" for t in two))
    speedup = m1 / m2
    print(
        f"speed-up 2 cores / 1 core: {speedup:.2f}x (target >= 1.8x: {'met' if speedup >= 1.8 else 'NOT met'}); "
        "results identical"
    )
    if args.dask:
        from dask.distributed import Client, LocalCluster

        with (
            LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster,
            Client(cluster) as client,
        ):
            timed(specs[:12], scheduler=client)
            times = []
            for _ in range(args.repeats):
                t, r = timed(specs, scheduler=client)
                if r != ref:
                    if core_stamp() != stamp:
                        print(
                            "the C core was rebuilt while this ran (make install elsewhere): Dask workers "
                            "loaded the new one, so the comparison is void; run again"
                        )
                        return 0
                    print("MISMATCH: the Dask results differ from the local results")
                    return 1
                times.append(t)
        md = statistics.median(times)
        print(
            f"dask LocalCluster, 2 workers: median {md:.2f} s, speed-up over 1 core {m1 / md:.2f}x; results identical"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
