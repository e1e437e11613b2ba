"""The project's paper preset in one place: plant, friction, PI, rate, references.

The paper gives J, B (eq. 13) and the PI gains; it gives no friction values,
amplitudes or frequencies, and its 100 Hz rate is unstable with Kp = 4 under a
zero-order hold (docs/control-rate.md). The values below are the project's
documented choices (docs/paper-preset.md).
"""

from __future__ import annotations

from fricomp.controllers import PI
from fricomp.friction import Stribeck
from fricomp.plant import Plant, Sensor

__all__ = [
    "PERIOD",
    "paper_friction",
    "paper_plant",
    "paper_pi",
    "paper_sensor",
    "STEP_AMPLITUDE",
    "SINE_AMPLITUDE",
    "SINE_FREQUENCY",
    "paper_neurofuzzy_controller",
    "neurofuzzy_controller",
]

PERIOD = 0.001  # s: 1 kHz control (the paper's 100 Hz is unstable with Kp = 4)
STEP_AMPLITUDE = 1.0  # rad/s
SINE_AMPLITUDE = 1.0  # rad/s
SINE_FREQUENCY = 0.25  # Hz


def paper_friction() -> Stribeck:
    """Stribeck friction with stiction: F_c = 0.3 N·m, F_s = 0.5 N·m, w_s = 0.05 rad/s."""
    return Stribeck(coulomb=0.3, breakaway=0.5, stribeck_velocity=0.05, exponent=2.0)


def paper_plant(friction=None) -> Plant:
    """J = 0.0143 kg·m², B = 0.9385 N·m·s/rad (eq. 13), T_max = 10 N·m, 10 RK4 sub-steps."""
    return Plant(
        inertia=0.0143,
        damping=0.9385,
        torque_limit=10.0,
        substeps=10,
        friction=paper_friction() if friction is None else friction,
    )


def paper_pi() -> PI:
    """Kp = 4 N·m/(rad/s), Ki = 2 N·m/rad, |T| <= 10 N·m, anti-windup."""
    return PI(kp=4.0, ki=2.0, output_limit=10.0, anti_windup=True)


def paper_sensor(seed: int = 1, noise_std: float = 0.002) -> Sensor:
    """Ideal velocity plus seeded Gaussian noise of 0.002 rad/s."""
    return Sensor(kind="ideal", noise_std=noise_std, seed=seed)


# The paper's "3-6-9-1" read as 3 terms on e and on ∫e (6 membership nodes, 3 x 3 = 9
# rules) plus 2 terms on sgn(w), which the paper requires for the Coulomb term; see
# docs/learning.md for why and for the alternatives measured.
PAPER_NFN_TERMS = (3, 3, 2)

# Jacobian floor relative to the value the NNI identified in pre-training: the
# sign of dw/dT is physics (more torque, more speed), its size is not known a
# priori; online learning without excitation lets the estimate drift, down to the
# wrong sign (READING-NOTES), which turns the NFN's learning the wrong way.
JACOBIAN_FLOOR_FRACTION = 0.8


# At rest the paper's sgn(w) is 0 and tells the NFN nothing about the direction to
# break away in; with a noise-free sensor (an encoder at standstill reads exactly 0)
# that leaves 10x the dead zone (docs/learning.md). The preset feeds sgn(e) there,
# "at rest" meaning |w| <= 0.005 rad/s (2.5 sigma of the preset's sensor noise).
SIGN_DEADBAND = 0.005


def paper_neurofuzzy_controller(seed: int = 1, **changes):
    """The paper's neuro-fuzzy controller at the project preset (used with the protocol's pre-training).

    Paper values: NNI 4-5-1, tanh, no biases, raw signals, eta = 0.015; NFN
    learning rates eta_c = 0.015, eta_m = 0.01, eta_sigma = 0.012; PI Kp = 4, Ki = 2.
    Extensions (docs/learning.md): NFN terms (3, 3, 2), a floor on the Jacobian
    used by the NFN update (set by the protocol from pre-training), sgn(e) as the
    direction input at rest, sigma floor and weight projection.

    Parameters
    ----------
    seed : int
        Seeds the NNI initial weights and the dither.
    **changes
        Fields of :class:`fricomp.NeuroFuzzyController` to override.

    Notes
    -----
    This is the configuration behind Figs. 5, 6, 8 and the README's 20-seed table;
    it needs the NNI pre-training of :mod:`fricomp.protocol` (the Jacobian floor is
    set from it). :func:`neurofuzzy_controller` is the default for new plants.
    """
    from fricomp.controllers import NFN, NNI, NeuroFuzzyController

    ctrl = NeuroFuzzyController(
        pi=paper_pi(),
        nfn=NFN(terms=PAPER_NFN_TERMS),
        nni=NNI(seed=seed),
        dither_seed=seed,
        jacobian_floor_fraction=JACOBIAN_FLOOR_FRACTION,
        sign_at_rest_from_error=True,
        sign_deadband=SIGN_DEADBAND,
    )
    return ctrl.replace(**changes) if changes else ctrl


# The default controller's learning law (docs/learning.md, "Learning that holds across
# plants"): feedback-error learning, the PI output T1 teaching T2 while the shaft
# moves and the error at rest (the PI's integral part then still holds the previous
# direction's friction). It needs only the sign of the identified plant gain, so
# inertia, actuator lag and delay do not change its learning rate. Rates per N·m of
# teaching torque (a fully active rule's weight moves by DEFAULT_RATE_WEIGHT per
# sample and N·m: about 3 s to learn 0.3 N·m), measured with bench/ablation_family.py.
DEFAULT_LAW = "hybrid"
DEFAULT_RATE_WEIGHT = 3.3e-4
DEFAULT_RATE_CENTRE = 2.2e-4
DEFAULT_RATE_WIDTH = 2.64e-4
# The default NFN: one wide term on e and on I (scales 3 rad/s and 3 rad) and two
# narrow terms on the direction (width 1 at -1 and +1: each reaches the other
# direction at exp(-4) = 2 %). T2 is then a learned level per direction, barely
# shaped by e and I. Terms on e and I let feedback-error learning copy the PI's own
# gain into T2, which drove marginal loops (a few ms of lag plus a delay on a light
# plant) into oscillation; wide sgn terms let what is learned moving one way unlearn
# the other direction's breakaway on slow references.
DEFAULT_NFN_TERMS = (1, 1, 2)
DEFAULT_INPUT_SCALE = (3.0, 3.0, 1.0)
DEFAULT_SIGN_WIDTH = 1.0
# |w_k| <= this [N·m with s_o = 1]: several times any friction of the family, far below
# the torque limit; it bounds what an oscillating loop can teach.
DEFAULT_WEIGHT_LIMIT = 2.0
# Stuck for more than DEFAULT_REST_SAMPLES periods (20 ms: longer than a coarse
# encoder reads 0 while the shaft creeps), the error teaches with 10 x Kp: breaking
# away is learned in a few reversals instead of many.
DEFAULT_REST_GAIN_FACTOR = 10.0
DEFAULT_REST_SAMPLES = 20


def neurofuzzy_controller(seed: int = 1, **changes):
    """The default neuro-fuzzy controller: it commissions itself on any plant.

    Untrained, it excites and identifies the plant by itself (``commission``,
    fc_commission.h: 10 s of its own reference and dither), checks what it
    identified, then learns for 20 s on the caller's reference and compensates
    (30 s of plant time in all); a measurement the physics cannot explain is
    flagged and not learned from (``plausibility``, docs/commissioning.md). The
    NFN learns by :data:`DEFAULT_LAW`, which uses only the sign of the identified
    gain. Same PI and NNI as :func:`paper_neurofuzzy_controller`; the NFN grid is
    :data:`DEFAULT_NFN_TERMS` (a learned level per direction), with sgn(e) as the
    direction input at rest.

    Parameters
    ----------
    seed : int
        Seeds the NNI initial weights, the excitation and the dither.
    **changes
        Fields of :class:`fricomp.NeuroFuzzyController` to override.
    """
    from fricomp.controllers import NFN, NNI, Commission, NeuroFuzzyController, Plausibility

    terms = DEFAULT_NFN_TERMS
    widths = [[2.0 / (n - 1) if n > 1 else 1.0] * n for n in terms]
    widths[2] = [DEFAULT_SIGN_WIDTH] * terms[2]
    nfn = NFN(
        terms=terms,
        input_scale=DEFAULT_INPUT_SCALE,
        widths=widths,
        weight_limit=DEFAULT_WEIGHT_LIMIT,
        rate_weight=DEFAULT_RATE_WEIGHT,
        rate_centre=DEFAULT_RATE_CENTRE,
        rate_width=DEFAULT_RATE_WIDTH,
    )
    pi = paper_pi()
    ctrl = NeuroFuzzyController(
        pi=pi,
        nfn=nfn,
        nni=NNI(seed=seed),
        dither_seed=seed,
        law=DEFAULT_LAW,
        rest_gain=DEFAULT_REST_GAIN_FACTOR * pi.kp,
        rest_samples=DEFAULT_REST_SAMPLES,
        sign_at_rest_from_error=True,
        sign_deadband=SIGN_DEADBAND,
        commission=Commission(enable=True),
        plausibility=Plausibility(enable=True),
    )
    return ctrl.replace(**changes) if changes else ctrl
