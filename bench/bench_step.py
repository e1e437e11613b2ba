"""Benchmark: one full neuro-fuzzy controller step in C (target <= 300 ns, double).

Compiles bench/bench_step.c against csrc/fricomp with the flags of a release
firmware/PC build (-O2) and runs it, in double and in float.

    python bench/bench_step.py
"""

import glob
import os
import subprocess
import sys
import sysconfig
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
CSRC = os.path.join(HERE, "..", "csrc", "fricomp")


def build_and_run(extra_flags, repeats=15):
    cc = (os.environ.get("CC") or sysconfig.get_config_var("CC") or "cc").split()[0]
    with tempfile.TemporaryDirectory() as tmp:
        exe = os.path.join(tmp, "bench_step")
        cmd = [
            cc,
            "-std=c99",
            "-O2",
            *extra_flags,
            "-I",
            CSRC,
            os.path.join(HERE, "bench_step.c"),
            *sorted(glob.glob(os.path.join(CSRC, "*.c"))),
            "-lm",
            "-o",
            exe,
        ]
        subprocess.run(cmd, check=True)
        return subprocess.run([exe, str(repeats)], check=True, capture_output=True, text=True).stdout


if __name__ == "__main__":
    for flags in ([], ["-DFC_USE_FLOAT"]):
        sys.stdout.write(build_and_run(flags))
