"""Writes the seed corpus of params_fuzz.c into tests/fuzz/corpus/params/ (run from anywhere).

Valid files of several sizes (the default controller's, with biases, the largest network
with short numbers), the spellings the reader must accept (escapes, exponents, counts
written as reals, white space) and a few near misses; all below the harness's 4096 bytes.
Format /1 (the weights only) and /2 (with the section "commissioning", null for none).
"""

import json
import random
from pathlib import Path

OUT = Path(__file__).resolve().parent / "corpus" / "params"
FORMAT = "fricomp-neurofuzzy-params/1"
FORMAT_2 = "fricomp-neurofuzzy-params/2"


def params(rng, hidden, use_bias, terms, digits):
    def r(lo, hi):
        return round(rng.uniform(lo, hi), digits)

    rules = terms[0] * terms[1] * terms[2]
    return {
        "format": FORMAT,
        "nni": {
            "hidden": hidden,
            "use_bias": use_bias,
            "v": [[r(-3, 3) for _ in range(4)] for _ in range(hidden)],
            "b": [r(-1, 1) if use_bias else 0.0 for _ in range(hidden)],
            "w": [r(-2, 2) for _ in range(hidden)],
            "bo": r(-1, 1) if use_bias else 0.0,
        },
        "nfn": {
            "terms": terms,
            "centres": [[r(-3, 3) for _ in range(t)] for t in terms],
            "widths": [[r(0.05, 2) for _ in range(t)] for t in terms],
            "weights": [r(-100, 100) for _ in range(rules)],
        },
    }


def main():
    rng = random.Random(1)
    OUT.mkdir(parents=True, exist_ok=True)
    compact = {"separators": (",", ":")}
    default = params(rng, 5, False, [3, 3, 2], 17)
    seeds = {
        "valid-default.json": json.dumps(default, indent=1),
        "valid-default-compact.json": json.dumps(default, **compact),
        "valid-bias-small.json": json.dumps(params(rng, 2, True, [2, 1, 3], 6), **compact),
        "valid-minimal.json": json.dumps(params(rng, 1, True, [1, 1, 1], 3), **compact),
        "valid-largest-short-numbers.json": json.dumps(params(rng, 16, False, [5, 5, 5], 1), **compact),
        "valid-escapes.json": json.dumps(default, **compact)
        .replace('"nni"', '"\\u006e\\u006Ei"')
        .replace("params/1", "params\\/1"),
        "valid-exponents.json": json.dumps(default, **compact)
        .replace('"hidden":5', '"hidden":5e0')
        .replace('"bo":0.0', '"bo":-0E-400'),
        "near-hidden-5.9.json": json.dumps(default, **compact).replace('"hidden":5', '"hidden":5.9'),
        "near-weight-beyond-limit.json": json.dumps(
            {**default, "nfn": {**default["nfn"], "weights": [100.0000001] + default["nfn"]["weights"][1:]}}, **compact
        ),
        "near-repeated-key.json": json.dumps(default, **compact).replace('"bo":0.0', '"bo":0.0,"bo":0.0'),
        "near-nan.json": json.dumps(default, **compact).replace('"bo":0.0', '"bo":NaN'),
        "near-truncated.json": json.dumps(default, **compact)[:700],
    }
    rng2 = random.Random(2)  # apart, so that the /1 seeds above stay as they were
    recommended = params(rng2, 5, False, [1, 1, 2], 17)
    recommended["nfn"]["weights"] = [round(rng2.uniform(-2, 2), 17) for _ in range(2)]
    section = {
        "plant_gain": 0.0310,
        "pi_kp": 4.0,
        "pi_ki": 2.0,
        "jacobian_floor": 0.0248,
        "max_velocity_step": 2.5,
        "viscous": 0.0,
    }
    v2 = {**recommended, "format": FORMAT_2, "commissioning": section}
    none = {
        **default,
        "format": FORMAT_2,
        "commissioning": {**section, "jacobian_floor": None, "max_velocity_step": None},
    }
    seeds.update(
        {
            "valid-v2-recommended.json": json.dumps(v2, indent=1),
            "valid-v2-default-nulls.json": json.dumps(none, **compact),
            "near-v2-no-section.json": json.dumps({**default, "format": FORMAT_2}, **compact),
            "near-v1-with-section.json": json.dumps({**v2, "format": FORMAT}, **compact),
            "near-v2-kp-negative.json": json.dumps(v2, **compact).replace('"pi_kp":4.0', '"pi_kp":-4.0'),
            "near-v2-step-zero.json": json.dumps(v2, **compact).replace(
                '"max_velocity_step":2.5', '"max_velocity_step":0'
            ),
            # the optional latency (absent in the seeds above, as in files written before it)
            "valid-v2-latency.json": json.dumps({**v2, "commissioning": {**section, "latency": 0.03}}, **compact),
            "near-v2-latency-negative.json": json.dumps(
                {**v2, "commissioning": {**section, "latency": -0.03}}, **compact
            ),
            # the optional actuator lag (lag_lead), likewise
            "valid-v2-lag.json": json.dumps(
                {**v2, "commissioning": {**section, "latency": 0.003, "lag": 0.0025}}, **compact
            ),
            "near-v2-lag-negative.json": json.dumps({**v2, "commissioning": {**section, "lag": -0.0025}}, **compact),
        }
    )
    for name, text in seeds.items():
        (OUT / name).write_text(text)


if __name__ == "__main__":
    main()
