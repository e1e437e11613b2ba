"""Benchmark: timing of the real-time loop rt/fricomp_rt on this machine.

Builds the loop (``make -C rt``) and runs it on the simulated-motor port for
SECONDS at 1 kHz and at 100 Hz with the neuro-fuzzy controller learning online
on a sine (the heaviest per-sample work the loop does). Prints, per rate, the
loop's own report figures: the period between sample starts, the compute time
(encoder read + controller + torque write) and the wake-up latency (start after
the deadline), each as median / p99 / max, the period jitter (period - Ts) and
the deadline misses (a start more than one period late), plus how the process
was scheduled (SCHED_FIFO or not, memory locked or not).

It also prints the loop's start-up check (the controller step time measured on a
copy of the controller, the timer's wake-up latency in a 50 ms trial) and, over a
ladder of rates, which ones that check keeps and which it refuses: the highest rate
this machine can run the loop at.

The deadline-miss policy is switched off here (--max-misses 0 --max-miss-ratio 1):
the benchmark measures the misses instead of stopping at them.

The figures are this machine's, under its load at the time: a shared or
virtualised machine without PREEMPT_RT shows tails that a dedicated real-time
kernel does not.

    .venv/bin/python bench/bench_realtime.py [--seconds 10] [--controller neurofuzzy]
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXE = os.path.join(ROOT, "rt", "build", "fricomp_rt")
RATES = (1000.0, 100.0)
LADDER = (1000, 2000, 5000, 10000, 20000, 50000, 100000)
NO_POLICY = ["--max-misses", "0", "--max-miss-ratio", "1"]


def parse_report(text: str) -> dict:
    out = {}
    for name in ("period", "compute", "latency"):
        m = re.search(rf"^{name}\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)\s*$", text, re.M)
        if m:
            out[name] = tuple(float(x) for x in m.groups())
    m = re.search(r"deadline misses: (\d+) of (\d+)", text)
    out["misses"], out["samples"] = (int(m.group(1)), int(m.group(2))) if m else (None, None)
    m = re.search(
        r"^start-up check: controller step ([\d.]+) us .*wake-up latency median ([\d.]+) us, "
        r"max ([\d.]+) us",
        text,
        re.M,
    )
    if m:
        out["step"], out["wake_median"], out["wake_max"] = (float(x) for x in m.groups())
    for key in ("scheduling", "memory", "controller faults"):
        m = re.search(rf"^{key}: (.*)$", text, re.M)
        out[key] = m.group(1) if m else "?"
    return out


def run(rate: float, seconds: float, controller: str) -> dict:
    proc = subprocess.run(
        [
            EXE,
            "--rate",
            str(rate),
            "--seconds",
            str(seconds),
            "--controller",
            controller,
            "--reference",
            "sine",
            *NO_POLICY,
        ],
        capture_output=True,
        text=True,
    )
    if proc.returncode != 0:
        raise SystemExit(f"fricomp_rt failed at {rate} Hz (exit {proc.returncode}): {proc.stderr.strip()}")
    return parse_report(proc.stdout)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--controller", choices=("pi", "neurofuzzy"), default="neurofuzzy")
    args = ap.parse_args()
    subprocess.run(["make", "-C", os.path.join(ROOT, "rt"), "--quiet"], check=True)
    rt_kernel = (
        "PREEMPT_RT"
        if "PREEMPT_RT" in platform.version() or os.path.exists("/sys/kernel/realtime")
        else "not PREEMPT_RT"
    )
    print(f"machine: {platform.machine()}, {os.cpu_count()} CPUs, Linux {platform.release()} ({rt_kernel})")
    print(f"loop: {args.controller} controller, sine reference, simulated motor, {args.seconds:g} s per rate")
    for rate in RATES:
        r = run(rate, args.seconds, args.controller)
        ts_us = 1e6 / rate
        print(
            f"\n{rate:g} Hz (Ts = {ts_us:g} us): {r['samples']} samples; scheduling {r['scheduling']}; "
            f"memory {r['memory']}"
        )
        print(f"  {'[us]':<22}{'median':>11}{'p99':>11}{'max':>11}")
        for key, label in (("period", "period"), ("compute", "compute"), ("latency", "wake-up latency")):
            if key in r:
                print(f"  {label:<22}" + "".join(f"{v:11.2f}" for v in r[key]))
        if "period" in r:
            med, p99, mx = r["period"]
            print(
                f"  {'jitter |period - Ts|':<22}{abs(med - ts_us):11.2f}{abs(p99 - ts_us):11.2f}{mx - ts_us:11.2f}"
                "   (from the period quantiles; max = longest period - Ts)"
            )
        print(f"  deadline misses: {r['misses']} of {r['samples']}; controller faults: {r['controller faults']}")
        if "step" in r:
            print(
                f"  start-up check: controller step {r['step']:.3f} us (median of batch means), "
                f"wake-up latency median {r['wake_median']:.1f} us, max {r['wake_max']:.1f} us"
            )
    print(f"\nstart-up check over rates ({args.controller}, default deadline policy):")
    for rate in LADDER:
        proc = subprocess.run(
            [EXE, "--rate", str(rate), "--seconds", "0.01", "--controller", args.controller],
            capture_output=True,
            text=True,
        )
        if proc.returncode == 3:
            why = re.search(r"the timer woke ([\d.e+]+) us late \(median.*?step takes ([\d.e+]+) us", proc.stderr)
            print(
                f"  {rate:>7g} Hz: refused"
                + (
                    f" (wake-up {why.group(1)} us median, step {why.group(2)} us)"
                    if why
                    else f": {proc.stderr.strip()}"
                )
            )
        else:
            r = parse_report(proc.stdout)
            print(
                f"  {rate:>7g} Hz: kept (wake-up {r.get('wake_median', float('nan')):.1f} us median; "
                f"the 10 ms run then exited {proc.returncode})"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
