"""Writes the seed corpus of core_fuzz.c into tests/fuzz/corpus/core/.

Each seed is a plausible closed-loop run in the harness's byte format (see
core_fuzz.c: mode, samples, edit count, controller kind, friction model, edits,
reference/load/measurement signals): every controller kind against every friction
model, through fc_sim and through fc_controller alone, so that fuzzing starts from
runs that pass init rather than from random bytes that init rejects.

    python3 tests/fuzz/make_core_seeds.py
"""

import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "corpus", "core")

# modes (core_fuzz.c)
CONTROLLER_ONLY, ALL_OUTPUTS, SET_PARAMS, MIDWAY, LOAD, RERUN, COMMISSION, RECOMMENDED = 1, 2, 4, 8, 16, 32, 64, 128
KINDS = {"pi": 0, "neurofuzzy": 1, "oracle": 2, "coulomb-ff": 3, "lugre-obs": 4, "friedland-park": 5}
MODELS = {"none": 0, "coulomb": 1, "stribeck": 2, "asym": 3, "lugre": 4, "dahl": 5, "tanh": 6, "table": 7}


def small(v):
    """decode_real tag 12: an int8 value."""
    return bytes([12, v & 0xFF])


def raw_real(x):
    """decode_real tag 9: raw double bits (the float build reads the first 4 bytes)."""
    return bytes([9]) + struct.pack("<d", x)


def signal(shape, amp, at):
    return bytes([shape]) + amp + bytes([at])


def field_edit(index, value, element=None):
    return bytes([index]) + (bytes([element]) if element is not None else b"") + value


def seed(mode, samples, kind, model, edits=(), ref=signal(1, small(10), 5), load=None, meas=None, extra=b""):
    body = bytes([mode, samples - 1, len(edits), KINDS[kind], MODELS[model]]) + b"".join(edits) + ref
    if mode & LOAD:
        body += load if load is not None else signal(0, small(1), 0)
    if mode & CONTROLLER_ONLY:
        body += meas if meas is not None else signal(3, small(5), 0) + bytes(range(0, 200, 3))
    return body + extra


def main():
    os.makedirs(OUT, exist_ok=True)
    for f in os.listdir(OUT):
        if not f.startswith("regress-"):  # reproducers of fixed findings stay
            os.remove(os.path.join(OUT, f))
    seeds = {}
    # indices into FIELDS[] of core_fuzz.c: 6 = friction.positive.coulomb, 7 = .breakaway,
    # 33 = sensor.kind (an int: decode_int tag 1 gives 1 = FC_SENSOR_ENCODER), 25 = plant.armature.mode
    friction = [field_edit(6, small(1)), field_edit(7, small(2))]
    for kind in KINDS:
        for model in MODELS:
            seeds[f"sim-{kind}-{model}"] = seed(
                RERUN if model in ("stribeck", "lugre") else 0, 32, kind, model, friction if model != "none" else ()
            )
    for kind in KINDS:
        seeds[f"ctrl-{kind}-garbage-measurement"] = seed(CONTROLLER_ONLY, 32, kind, "stribeck", friction)
    seeds["sim-neurofuzzy-all-outputs-load"] = seed(ALL_OUTPUTS | LOAD | RERUN, 32, "neurofuzzy", "lugre", friction)
    seeds["sim-neurofuzzy-midway-restart"] = seed(
        MIDWAY | RERUN, 32, "neurofuzzy", "stribeck", friction, ref=signal(2, small(3), 40)
    )
    seeds["sim-neurofuzzy-set-params"] = seed(
        SET_PARAMS, 32, "neurofuzzy", "coulomb", friction, extra=bytes([2, 3, 0, 13, 20, 9, 1, 12, 7])
    )
    seeds["sim-pi-encoder"] = seed(0, 32, "pi", "coulomb", friction + [field_edit(33, bytes([1]))])
    seeds["sim-pi-armature-current-pi"] = seed(0, 32, "pi", "coulomb", friction + [field_edit(25, bytes([1]))])
    seeds["sim-neurofuzzy-armature-voltage"] = seed(0, 32, "neurofuzzy", "none", [field_edit(25, bytes([5, 2]))])
    seeds["sim-pi-lag-delay"] = seed(
        0, 32, "pi", "stribeck", friction + [field_edit(23, bytes([13, (-12) & 0xFF])), field_edit(24, bytes([5, 3]))]
    )
    seeds["sim-raw-offset-edit"] = seed(0, 50, "neurofuzzy", "none", [bytes([0xF1, 10, 0]) + raw_real(1e300)])
    seeds["sim-pi-nan-reference"] = seed(0, 20, "pi", "none", ref=signal(0, bytes([4]), 0))
    for model in ("none", "stribeck", "lugre"):
        seeds[f"sim-neurofuzzy-commission-{model}"] = seed(
            COMMISSION, 32, "neurofuzzy", model, friction if model != "none" else ()
        )
    seeds["ctrl-neurofuzzy-commission-garbage"] = seed(COMMISSION | CONTROLLER_ONLY, 32, "neurofuzzy", "none")
    # the default controller a user gets (fc_controller_recommended_config), commissioning, then learning
    for model in ("stribeck", "asym"):
        seeds[f"sim-recommended-commission-{model}"] = seed(
            RECOMMENDED | COMMISSION | LOAD | RERUN, 64, "neurofuzzy", model, friction, ref=signal(2, small(3), 40)
        )
    seeds["ctrl-recommended-commission-garbage"] = seed(
        RECOMMENDED | COMMISSION | CONTROLLER_ONLY, 64, "neurofuzzy", "none"
    )
    seeds["sim-recommended-midway-set-params"] = seed(
        RECOMMENDED | MIDWAY | SET_PARAMS,
        32,
        "neurofuzzy",
        "stribeck",
        friction,
        extra=bytes([2, 3, 0, 13, 20, 9, 1, 12, 7]),
    )
    for name, data in seeds.items():
        with open(os.path.join(OUT, name), "wb") as fh:
            fh.write(data)
    print(f"{len(seeds)} seeds in {os.path.relpath(OUT)}")


if __name__ == "__main__":
    main()
