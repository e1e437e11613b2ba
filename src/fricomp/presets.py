"""The project's paper preset in one place: plant, friction, PI, rate, references.

The paper gives J, B (eq. 13) and the PI gains; it gives no friction values,
amplitudes or frequencies, and its 100 Hz rate is unstable with Kp = 4 under a
zero-order hold (docs/control-rate.md). The values below are the project's
documented choices (docs/paper-preset.md).
"""

from __future__ import annotations

import numpy as np

from fricomp.controllers import PI
from fricomp.friction import Stribeck
from fricomp.marshal import read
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


# The default controller (docs/learning.md, "Learning that holds across plants") is the C
# core's fc_controller_recommended_config() (csrc/fricomp/fc_recommended.h), so rt/ and
# firmware get the same controller with nothing else to do; every value is read from it
# below, and each choice is measured with bench/ablation_family.py. In short:
# self-commissioning and plausibility on; the hybrid feedback-error law (the PI output
# T1 teaching T2 while the shaft moves, the error at rest, where the PI's integral part
# still holds the previous direction's friction), which needs only the sign of the
# identified gain, so inertia, actuator lag and delay do not change its learning rate;
# an NFN (1, 1, 2): one wide term on e and on I and two narrow direction terms (T2 is a
# learned level per direction); weights bounded (what an oscillating loop can teach);
# much stronger teaching after 10 ms stuck (beyond the at-rest dead band); commissioning retunes a PI
# loop close to oscillating (retune_radius).


def _recommended(seed: int):
    from fricomp._c import lib
    from fricomp.marshal import FieldError, _is_integer

    seed = seed[()] if isinstance(seed, np.ndarray) and seed.ndim == 0 else seed
    if not _is_integer(seed):  # not True, 1.5 or "1": the C core takes a uint32_t
        raise FieldError("seed", "must be an integer", seed)
    if not 0 <= seed <= 0xFFFFFFFF:  # a wrapped seed would be another controller's
        raise FieldError("seed", "out of the range of the C core's uint32_t", seed)
    return lib.fc_controller_recommended_config(int(seed))


def neurofuzzy_controller(seed: int = 1, **changes):
    """The default neuro-fuzzy controller: it commissions itself on any plant.

    It is the C core's ``fc_controller_recommended_config(seed)``
    (csrc/fricomp/fc_recommended.h), the controller ``rt/fricomp_rt`` and firmware
    get too. Untrained, it excites and identifies the plant by itself
    (``commission``, fc_commission.h: 10 s of its own reference and dither), checks
    what it identified, then learns for 20 s on the caller's reference and
    compensates (30 s of plant time in all); a measurement the physics cannot
    explain is flagged and not learned from (``plausibility``,
    docs/commissioning.md). The NFN learns by :data:`DEFAULT_LAW`, which uses only
    the sign of the identified gain. Same PI and NNI as
    :func:`paper_neurofuzzy_controller`; the NFN grid is :data:`DEFAULT_NFN_TERMS`
    (a learned level per direction), with sgn(e) as the direction input at rest.

    Parameters
    ----------
    seed : int
        Seeds the NNI initial weights, the excitation and the dither.
    **changes
        Fields of :class:`fricomp.NeuroFuzzyController` to override.
    """
    from fricomp.controllers import NeuroFuzzyController

    # read through the marshalling table: a field the C config gains needs only its row there
    ctrl = read(NeuroFuzzyController, _recommended(seed), "controller")
    return ctrl.replace(**changes) if changes else ctrl


# named values of the default, for studies that vary them (bench/ablation_*.py)
_DEFAULT = neurofuzzy_controller(1)
DEFAULT_LAW = _DEFAULT.law
DEFAULT_RATE_WEIGHT = _DEFAULT.nfn.rate_weight
DEFAULT_RATE_CENTRE = _DEFAULT.nfn.rate_centre
DEFAULT_RATE_WIDTH = _DEFAULT.nfn.rate_width
DEFAULT_NFN_TERMS = tuple(_DEFAULT.nfn.terms)
DEFAULT_INPUT_SCALE = tuple(_DEFAULT.nfn.input_scale)
DEFAULT_SIGN_WIDTH = float((_DEFAULT.nfn.widths or _DEFAULT.nfn.c_default().width)[2][0])
DEFAULT_WEIGHT_LIMIT = _DEFAULT.nfn.weight_limit
DEFAULT_REST_SAMPLES = _DEFAULT.rest_samples
DEFAULT_REST_GAIN_FACTOR = _DEFAULT.rest_gain / _DEFAULT.pi.kp
del _DEFAULT
