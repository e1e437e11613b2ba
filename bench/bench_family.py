"""Benchmark: wall time of the drives family (`fricomp montecarlo --family drives`) on 1 and 2 cores.

CASES drawn drives x the family's controllers (PI, Coulomb FF, LuGre observer,
Friedland-Park, neuro-fuzzy with its whole protocol), through
:func:`fricomp.sweep.run_sweep` exactly as the CLI runs them, from an empty
results file; the two results are checked to be identical.

    .venv/bin/python bench/bench_family.py [--cases 200] [--workers 1,2]
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time

from fricomp import montecarlo
from fricomp.sweep import default_workers, run_sweep


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--workers", default="1,2", help="comma-separated process counts to time")
    args = ap.parse_args()
    specs = montecarlo.family_specs(args.cases, args.seed)
    print(
        f"drives family: {args.cases} cases x {len(montecarlo.FAMILY_CONTROLLERS)} controllers = {len(specs)} "
        f"runs, {default_workers()} cores available, {platform.processor() or platform.machine()}, "
        f"load average {os.getloadavg()[0]:.1f}"
    )
    ref = None
    for w in (int(x) for x in args.workers.split(",")):
        with tempfile.TemporaryDirectory() as d:
            start = time.perf_counter()
            out = run_sweep(specs, montecarlo.family_case, os.path.join(d, "cases.jsonl"), workers=w, progress=False)
            dt = time.perf_counter() - start
        same = "" if ref is None else ("  (identical numbers)" if out.results == ref else "  (NUMBERS DIFFER)")
        ref = out.results if ref is None else ref
        print(f"workers={w}: {dt:.1f} s ({len(specs) / dt:.0f} runs/s, {args.cases / dt:.1f} cases/s){same}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
