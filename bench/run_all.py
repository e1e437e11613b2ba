"""Run every bench/bench_*.py in turn with this interpreter (what `make bench` calls).

Each benchmark prints its own report; this prints a header per script and, at the
end, which ones failed. The exit status is non-zero if any failed.

    .venv/bin/python bench/run_all.py
"""

from __future__ import annotations

import glob
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def main() -> int:
    scripts = sorted(glob.glob(os.path.join(HERE, "bench_*.py")))
    failed = []
    for path in scripts:
        name = os.path.basename(path)
        print(f"=== {name}", flush=True)
        start = time.perf_counter()
        rc = subprocess.run([sys.executable, path], cwd=os.path.dirname(HERE)).returncode
        print(
            f"=== {name}: {'ok' if rc == 0 else f'FAILED (exit {rc})'} in {time.perf_counter() - start:.1f} s\n",
            flush=True,
        )
        if rc != 0:
            failed.append(name)
    print(
        f"{len(scripts) - len(failed)} of {len(scripts)} benchmarks ran"
        + (f"; failed: {', '.join(failed)}" if failed else "")
    )
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
