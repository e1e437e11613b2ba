"""Ablation: what the neuro-fuzzy controller needs beyond the paper, measured.

Each row changes one thing from the project preset and counts the seeds (of 20)
that meet every target of the paper preset (bench/bench_neurofuzzy.py), with the
worst stuck-time and RMS cuts. Rows marked "paper" are closer to the paper.

    .venv/bin/python bench/ablation_neurofuzzy.py [--seeds 20]
"""

import argparse

from fricomp import presets, protocol
from fricomp.controllers import NFN, NNI

VARIANTS = [
    ("project preset: NFN (3,3,2), Jacobian floor 0.8 x pre-trained, sgn(e) at rest", {}),
    ("paper: no Jacobian floor", {"jacobian_floor_fraction": None}),
    ("Jacobian floor 0.3 x pre-trained", {"jacobian_floor_fraction": 0.3}),
    ("Jacobian floor 0.5 x pre-trained", {"jacobian_floor_fraction": 0.5}),
    ("NNI frozen after pre-training (not online)", {"learn_nni": False}),
    ("no floor, dither 0.05 N·m kept on during control", {"dither": 0.05, "jacobian_floor_fraction": None}),
    ("no floor, NNI online rate 0.0015 (paper / 10)", {"jacobian_floor_fraction": None, "nni_rate": 0.0015}),
    (
        "paper: sgn(w) = 0 at rest (no dead band), sensor noise 0.002",
        {"sign_at_rest_from_error": False, "sign_deadband": 0.0},
    ),
    (
        "paper: sgn(w) = 0 at rest, noise-free sensor",
        {"sign_at_rest_from_error": False, "sign_deadband": 0.0, "noise": 0.0},
    ),
    ("project preset, noise-free sensor", {"noise": 0.0}),
    ("e_c = w_d - w (plant) instead of w_d - w-hat", {"error_from_plant": True}),
    ("NFN (3,3,1): no sgn(w) input", {"terms": (3, 3, 1)}),
    ("NFN (2,2,2): 6 membership nodes, 8 rules", {"terms": (2, 2, 2)}),
    ("NFN (3,3,3): a 'stuck' term on sgn(w)", {"terms": (3, 3, 3)}),
]


def maker(change):
    change = dict(change)
    terms = change.pop("terms", None)
    nni_rate = change.pop("nni_rate", None)
    change.pop("noise", None)

    def make(seed):
        extra = dict(change)
        if terms is not None:
            extra["nfn"] = NFN(terms=terms)
        if nni_rate is not None:
            extra["nni"] = NNI(seed=seed, rate=nni_rate)
        return presets.paper_neurofuzzy_controller(seed, **extra)

    return make


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    args = ap.parse_args()
    print("| variant | seeds passing | worst stuck cut | worst RMS cut | worst e_ss [%] |")
    print("|---|---|---|---|---|")
    for label, change in VARIANTS:
        noise = change.get("noise", presets.paper_sensor().noise_std)
        rows = protocol.compare_with_pi(maker(change), range(1, args.seeds + 1), noise_std=noise)
        ok = [r for r in rows if "error" not in r]

        def worst(k, ok=ok):
            return min(r[k] for r in ok) * 100 if ok else float("nan")

        sse = max(r["nf_step"]["steady_state_error"] for r in ok) if ok else float("nan")
        print(
            f"| {label} | {sum(r['passed'] for r in rows)}/{len(rows)} | {worst('stuck_cut'):.0f} % "
            f"| {worst('rms_cut'):.0f} % | {sse:.2f} |"
        )


if __name__ == "__main__":
    main()
