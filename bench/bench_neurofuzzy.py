"""Report: the neuro-fuzzy controller against PI on the paper preset, 20 seeds.

Each seed changes the NNI's initial weights, the pre-training dither and the
sensor noise. Protocol (fricomp.protocol): 10 s NNI pre-training under PI with a
1 N·m dither, 20 s of online NFN learning on the same kind of reference, then
evaluation from rest with learning on. Prints a Markdown table (median and
range over seeds) and the pass count against the issue's targets.

    .venv/bin/python bench/bench_neurofuzzy.py [--seeds 20]
"""

import argparse
import time

import numpy as np

from fricomp import presets, protocol


def table(rows) -> str:
    def col(path, scale=1.0):
        a = np.array([r[path[0]][path[1]] if len(path) == 2 else r[path[0]] for r in rows], float) * scale
        return a

    def cell(a, fmt):
        return f"{fmt.format(np.median(a))} ({fmt.format(a.min())} – {fmt.format(a.max())})"

    lines = ["| metric | PI | neuro-fuzzy | reduction | target |", "|---|---|---|---|---|"]
    lines.append(
        "| sine: stuck time per zero crossing [ms]"
        f" | {cell(col(('pi_sine', 'stuck_time_per_crossing'), 1e3), '{:.0f}')}"
        f" | {cell(col(('nf_sine', 'stuck_time_per_crossing'), 1e3), '{:.1f}')}"
        f" | {cell(col(('stuck_cut',), 100), '{:.0f}')} % | >= 70 % |"
    )
    lines.append(
        f"| sine: RMS tracking error [rad/s] | {cell(col(('pi_sine', 'rms_error')), '{:.3f}')}"
        f" | {cell(col(('nf_sine', 'rms_error')), '{:.3f}')} | {cell(col(('rms_cut',), 100), '{:.0f}')} % | >= 30 % |"
    )
    lines.append(
        f"| step: steady-state error [%] | {cell(col(('pi_step', 'steady_state_error')), '{:.2f}')}"
        f" | {cell(col(('nf_step', 'steady_state_error')), '{:.3f}')} | | <= 1 % |"
    )
    lines.append(
        f"| step: overshoot [%] | {cell(col(('pi_step', 'overshoot')), '{:.2f}')}"
        f" | {cell(col(('nf_step', 'overshoot')), '{:.2f}')} | | <= PI + 5 pp |"
    )
    lines.append(
        f"| step: rise time 10–90 % [s] | {cell(col(('pi_step', 'rise_time')), '{:.2f}')}"
        f" | {cell(col(('nf_step', 'rise_time')), '{:.3f}')} | | |"
    )
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    args = ap.parse_args()
    t0 = time.perf_counter()
    rows = protocol.compare_with_pi(presets.paper_neurofuzzy_controller, range(1, args.seeds + 1))
    wall = time.perf_counter() - t0
    print(f"Paper preset, {args.seeds} seeds: median (min – max)\n")
    print(table(rows))
    print(
        f"\n{sum(r['passed'] for r in rows)}/{args.seeds} seeds meet every target; "
        f"{wall:.1f} s wall for {4 * args.seeds} runs."
    )


if __name__ == "__main__":
    main()
