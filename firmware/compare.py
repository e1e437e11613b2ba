"""Compares the Cortex-M4F (QEMU) and host outputs of closed_loop.c; exit 1 on a mismatch.

    python3 firmware/compare.py firmware/build

What must match, and why:
- variant "ref" (expf from refmath.c on both sides, every other operation the core's own
  float arithmetic): every torque of the PI and of the neuro-fuzzy run bit for bit. IEEE-754
  single precision with round-to-nearest, no fused multiply-add (-ffp-contract=off), no
  -ffast-math: the M4's FPU and the host's SSE give the same bits, so the tolerance is 0.
- variant "libm" (the core as shipped, newlib's expf on the target, glibc's on the host):
  the PI run bit for bit (its expf calls, in the plant's friction, agree on their arguments);
  expf itself within 1 ulp of the other library on every probed argument (each is accurate
  to < 1 ulp, so that is the most they can differ by). The neuro-fuzzy run is reported, not
  required to match: its first torque that differs differs in the last bits, and the learning
  loop with stick-slip amplifies that into a different trajectory (both valid runs).
- both: every run ended with "result ok" (finite torques within the limit, and the
  controller replayed alone gave the closed loop's torques bit for bit); so did
  controller_only.c, the controller as a firmware links it.
"""
from __future__ import annotations

import os
import struct
import sys


def parse(path):
    torques, expf, stack, result = {}, {}, {}, None
    with open(path) as fh:
        for line in fh:
            f = line.split()
            if not f:
                continue
            if f[0] == "T":
                torques.setdefault(f[1], []).append(int(f[3], 16))
            elif f[0] == "E":
                expf[int(f[1])] = (int(f[2], 16), int(f[3], 16))
            elif f[0] == "stack":
                stack[f[1]] = int(f[2])
            elif f[0] == "result":
                result = " ".join(f[1:])
    return torques, expf, stack, result


def as_float(b):
    return struct.unpack("<f", struct.pack("<I", b))[0]


def ulps(a, b):
    """Distance in representable floats between two finite floats given as bit patterns."""
    def key(u):
        return u if u < 0x80000000 else 0x80000000 - u
    return abs(key(a) - key(b))


def first_difference(a, b):
    for k, (x, y) in enumerate(zip(a, b)):
        if x != y:
            return k
    return None if len(a) == len(b) else min(len(a), len(b))


def main(build):
    bad = []
    out = {}
    for variant in ("ref", "libm"):
        out[variant] = {side: parse(os.path.join(build, variant, f"{side}.out")) for side in ("target", "host")}
        for side in ("target", "host"):
            if out[variant][side][3] != "ok":
                bad.append(f"{variant} {side}: result {out[variant][side][3]!r}")

    t_ref, h_ref = out["ref"]["target"][0], out["ref"]["host"][0]
    for ctrl in ("pi", "neurofuzzy"):
        a, b = t_ref.get(ctrl, []), h_ref.get(ctrl, [])
        k = first_difference(a, b)
        if not a or k is not None:
            bad.append(f"ref {ctrl}: target and host differ from sample {k}")
        else:
            print(f"target-test ref  {ctrl:<10}: {len(a)} torques bit-identical on the Cortex-M4F (QEMU) and the host")

    t_lib, h_lib = out["libm"]["target"], out["libm"]["host"]
    a, b = t_lib[0].get("pi", []), h_lib[0].get("pi", [])
    if not a or first_difference(a, b) is not None:
        bad.append(f"libm pi: target and host differ from sample {first_difference(a, b)}")
    else:
        print(f"target-test libm pi        : {len(a)} torques bit-identical (newlib vs glibc expf)")
    a, b = t_lib[0].get("neurofuzzy", []), h_lib[0].get("neurofuzzy", [])
    k = first_difference(a, b)
    if k is None:
        print(f"target-test libm neurofuzzy: {len(a)} torques bit-identical (newlib vs glibc expf)")
    else:
        worst = max(abs(as_float(x) - as_float(y)) for x, y in zip(a, b))
        print(f"target-test libm neurofuzzy: identical up to sample {k}, which differs by {ulps(a[k], b[k])} ulp "
              f"({as_float(a[k]):.9g} vs {as_float(b[k]):.9g} N·m); after it the runs part "
              f"(largest difference {worst:.3g} N·m): expected, see the ref variant (reported, not required)")
    te, he = t_lib[1], h_lib[1]
    if not te or set(te) != set(he):
        bad.append("libm: the expf probes are missing or of different lengths")
    else:
        differ = [i for i in te if te[i] != he[i]]
        if any(te[i][0] != he[i][0] for i in te):
            bad.append("libm: the expf probe arguments differ")
        worst = max((ulps(te[i][1], he[i][1]) for i in differ), default=0)
        print(f"target-test libm expf      : newlib and glibc differ on {len(differ)} of {len(te)} arguments "
              f"in [-20, 5], by at most {worst} ulp")
        if worst > 1:
            bad.append(f"libm: expf differs by {worst} ulp (> 1)")

    alone = parse(os.path.join(build, "controller_only.out"))
    if alone[3] != "ok":
        bad.append(f"controller_only: result {alone[3]!r}")
    stack = dict(alone[2], **out["libm"]["target"][2])
    if stack:
        print("target-test stack high-water on the target (libm build, painted; bytes below the caller, "
              "libm included): " + ", ".join(f"{k} {v}" for k, v in stack.items()))
    else:
        bad.append("libm target: no stack measurement")
    for b_ in bad:
        print(f"target-test FAIL: {b_}")
    print(f"target-test: {'FAILED' if bad else 'ok'}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "build")))
