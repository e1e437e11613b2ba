/**
 * @file fc_controller.h
 * @brief Velocity controllers: the PI of eq. (7) plus a friction compensator.
 *
 * Every kind is @f$T = \mathrm{sat}(T_1 + T_2 + d)@f$ with the same PI part T1
 * (the paper's fairness rule), a compensation torque T2 that depends on the kind,
 * and an optional seeded dither d (identification excitation). The controller
 * owns saturation, anti-windup, fault flags and the non-finite fallback: if T2 or
 * any learned parameter becomes NaN/Inf the compensator is switched off for good
 * (sticky FC_FAULT_NONFINITE_STATE) and the PI output is used, so the returned
 * torque is always finite.
 */
#ifndef FC_CONTROLLER_H
#define FC_CONTROLLER_H

#include "fc_pi.h"
#include "fc_nni.h"
#include "fc_nfn.h"
#include "fc_baselines.h"
#include "fc_commission.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    FC_CONTROLLER_PI = 0,             /**< T2 = 0 */
    FC_CONTROLLER_NEUROFUZZY = 1,     /**< T2 from the NFN trained through the NNI (the paper) */
    FC_CONTROLLER_ORACLE = 2,         /**< T2 = the feed-forward input, which a simulation sets to the true friction
                                           (fc_plant_oracle_friction): an upper bound, see fc_controller_step_ff */
    FC_CONTROLLER_COULOMB_FF = 3,     /**< T2 = fixed Coulomb feedforward (fc_baselines.h (c)) */
    FC_CONTROLLER_LUGRE_OBSERVER = 4, /**< T2 = LuGre observer estimate (fc_baselines.h (d)) */
    FC_CONTROLLER_FRIEDLAND_PARK = 5  /**< T2 = Friedland-Park adaptive Coulomb (fc_baselines.h (e)) */
} fc_controller_kind_t;

/** The NFN's learning law: how the teaching signal g of fc_nfn_learn is formed (docs/learning.md). */
typedef enum {
    FC_NFC_LAW_INDIRECT = 0,       /**< g = e_c * clamp(dw-hat/dT): the paper's eqs. (9)-(12) (default) */
    FC_NFC_LAW_SIGN = 1,           /**< g = sgn(gain) * e_c: the identified gain's sign only [rad/s] */
    FC_NFC_LAW_NORMALISED = 2,     /**< g = e_c / gain: the step divided by the identified gain [N·m] */
    FC_NFC_LAW_FEEDBACK_ERROR = 3, /**< g = sgn(gain) * T1: feedback-error learning, the PI output teaches T2 [N·m] */
    /** g = sgn(gain) * T1 while moving, sgn(gain) * Kp e at rest (|w| <= sign_deadband) [N·m]: at rest the
     *  PI's integral part still holds the previous direction's friction and would teach the wrong way */
    FC_NFC_LAW_HYBRID = 4
} fc_nfc_law_t;

/** Neuro-fuzzy compensator settings (NFN, NNI and the learning law). */
typedef struct {
    fc_nfn_config_t nfn;
    fc_nni_config_t nni;
    int32_t learn_nfn;      /**< 1 = NFN learns online */
    int32_t learn_nni;      /**< 1 = NNI learns online (series-parallel) */
    fc_real_t jacobian_min; /**< lower clamp of dw-hat/dT in the NFN update [(rad/s)/(N·m)]; -INFINITY = none (paper) */
    fc_real_t jacobian_max; /**< upper clamp, > 0; INFINITY = none (paper) */
    fc_real_t sign_deadband; /**< sgn(w) = 0 while |w| <= this [rad/s], >= 0; 0 = paper */
    /** 0: the third NFN input is sgn(w) (paper; 0 at rest). 1: sgn(w) while moving and
     *  sgn(e) at rest (|w| <= sign_deadband), the direction the shaft must break away in. */
    int32_t sign_at_rest_from_error;
    /** With sign_at_rest_from_error, the third input at rest is rest_sign_level * sgn(e); finite, > 0;
     *  1 = the moving rules' value. A level apart from 1 (e.g. 2 with terms at -2, -1, 1, 2) gives
     *  breaking away its own rules, which learn the breakaway level apart from the kinetic one. */
    fc_real_t rest_sign_level;
    /** > 0: while moving, the third input is sgn(w) * (1 + max(0, 1 - |w|/low_speed_velocity)) [rad/s]:
     *  +-1 at speed, rising to +-2 towards rest, so that rules at +-2 can learn the friction rise
     *  at low speed (Stribeck) and breaking away, taught while moving slowly as well as at rest.
     *  0 = sgn(w) (paper). >= 0, finite. */
    fc_real_t low_speed_velocity;
    int32_t error_from_plant;              /**< 0: e_c = w_d - w-hat (paper eq. 9); 1: e_c = w_d - w */
    fc_commission_config_t commission;     /**< self-commissioning (fc_commission.h); off by default (paper) */
    fc_plausibility_config_t plausibility; /**< measurement plausibility (fc_commission.h); off by default (paper) */
    int32_t law;                           /**< fc_nfc_law_t; FC_NFC_LAW_INDIRECT = paper */
    /** Identified plant gain [(rad/s)/(N·m)], finite; 0 = not identified: the laws other than
     *  FC_NFC_LAW_INDIRECT then leave the NFN untouched. Copied into fc_nfc_t.gain at reset;
     *  commissioning may overwrite the state's copy. */
    fc_real_t gain;
    /** NLMS normalisation for the laws other than INDIRECT: g is divided by
     *  (normalise + s_o^2 sum_k phi_k^2) when > 0; 0 = none. >= 0. */
    fc_real_t normalise;
    /** FC_NFC_LAW_HYBRID at rest: g = sgn(gain) * rest_gain * e [N·m/(rad/s)] once the shaft has been at
     *  rest for more than rest_samples samples (a coarse encoder reads 0 between counts while the shaft
     *  creeps); before that, and with 0, the PI's Kp. >= 0. */
    fc_real_t rest_gain;
    int32_t rest_samples; /**< see rest_gain; >= 0 */
    /** > 0: while the reference is at rest (|w_d| <= hold_deadband) T2 = 0 and nothing is learned from that
     *  sample or the next. A reference at rest asks for no motion: friction then helps hold or stop the shaft,
     *  and the direction of T2 would follow the sensor's noise (sgn(e) at rest, sgn(w) on a noise sample beyond
     *  sign_deadband), kicking the shaft with +-the learned level at random. 0 = off (paper). >= 0, finite
     *  [rad/s]. */
    fc_real_t hold_deadband;
    /** 1: while the shaft moves against the reference (sgn(w) != sgn(w_d), the reference outside
     *  hold_deadband), the third input is sgn(w_d) instead of sgn(w), so T2 brakes a shaft that moves the
     *  wrong way instead of driving it on. With sgn(w) a learned level above the friction plus the PI's
     *  counter-torque is positive feedback: the shaft kept going the wrong way for 0.1-0.25 s at up to
     *  0.06 rad/s after a start or a reversal on the paper plant (docs/learning.md). 0 = off (paper). */
    int32_t reference_direction;
    /** > 0: T2 also holds a learned viscous feedforward b * w_d(k) on the reference velocity, taught by the
     *  same g as the NFN while the shaft moves (laws FEEDBACK_ERROR and HYBRID): b += viscous_rate * g *
     *  w_d(k-1), within [0, viscous_limit]. Without it the NFN's per-direction level absorbs B * |w| and
     *  overshoots at every reversal (docs/learning.md). Feedforward on w_d, not feedback of the measured
     *  w: it cannot destabilise the loop. 0 = none (paper). >= 0, finite [per N·m of g per rad/s]. */
    fc_real_t viscous_rate;
    fc_real_t viscous_limit; /**< upper bound of b [N·m·s/rad]; >= 0, finite */
    /** > 0: the control period [s] the per-sample settings of the learning law were chosen at. At another
     *  period the controller rescales them when it is initialised, so that they learn as fast per second and
     *  wait as long: every teaching step of the laws other than INDIRECT (the NFN's rates and viscous_rate)
     *  times period / tuned_period, rest_samples times tuned_period / period (rounded; at least 1 when
     *  rest_samples >= 1). Without it the recommended settings, chosen at 1 kHz, learned 10 x slower per
     *  second at the paper's 100 Hz and waited 100 ms, not 10, before teaching a stuck shaft (stuck 40 ms
     *  per crossing instead of 10, docs/learning.md). The NNI's rate stays per sample (its LMS stability
     *  bound is per step). 0 = every setting per sample as given (paper). 0 or within 1000 x of period in
     *  either direction, finite. */
    fc_real_t tuned_period;
    /** > 0: the PI output limit [N·m] (the drive's torque limit) the torque-valued settings were chosen for.
     *  fc_controller_init rescales them by s = pi.output_limit / tuned_torque_limit, so that a drive with s x
     *  the torques (friction, inertia, damping, gains and limit all x s) is controlled exactly as this one:
     *  times s the NFN's weight_limit and initial weights, rest_gain, viscous_limit, the NNI's torque_scale,
     *  commissioning's excite_dither and min_torque_std; divided by s gain, jacobian_min, jacobian_max and
     *  commissioning's gain_min and gain_max. The controller's stored configuration (fc_controller_config)
     *  holds the rescaled values, with tuned_torque_limit = pi.output_limit, so it initialises another
     *  controller to the same. Without it the recommended settings, chosen at 10 N·m, capped T2 at 2 N·m:
     *  a drive with 10 x the paper's torques kept 55 % of PI's stuck time (docs/learning.md). 0 = as given
     *  (paper). 0 or within 1e6 x of pi.output_limit in either direction, finite. */
    fc_real_t tuned_torque_limit;
    /** > 0 (with tuned_period and commissioning): the latest response [s] the per-second pace of tuned_period
     *  was chosen for. When commissioning identifies a loop that answers later (fc_identification_t.latency:
     *  a delay of whole periods, a slow current loop, a slow rate), the learning law is paced as if tuned at
     *  tuned_period x latency / tuned_latency: its teaching steps smaller and its rest wait longer in that
     *  proportion. At the paper's 100 Hz with a period of delay the per-second pace of 1 kHz overshot (max
     *  error 0.63 rad/s against 0.40 paced; docs/learning.md). Loading trained parameters restores the pace
     *  they were learned at (fc_nfc_params_t.latency); reset and recommission undo it. 0 = never (paper).
     *  0 or >= period / 1000, finite. */
    fc_real_t tuned_latency;
    /** > 0 (with commissioning): a lead on the command against the actuator's lag. When commissioning identifies
     *  a first-order lag tau between command and torque (fc_identification_t.lag: a current loop), the PI's part
     *  goes out as T1 + a (T1 - T1_prev), a = lag_lead x tau / period (at most 3; the added term at most 0.1 x
     *  the torque limit), in LEARN and COMPENSATE: the PI's answer to the shaft's kick after a breakaway reaches
     *  it sooner (a lead on T2 as well multiplied its step at every reversal). On the drives family the kick
     *  through a current-loop lag was the cause of most cases worse than PI (docs/learning.md). Loading trained
     *  parameters restores it (fc_nfc_params_t.lag); reset and recommission undo it. 0 = none (paper). Within
     *  [0, 1], finite. */
    fc_real_t lag_lead;
} fc_nfc_config_t;

typedef struct {
    fc_controller_kind_t kind;
    fc_real_t period; /**< control period Ts [s], > 0 */
    fc_pi_config_t pi;
    fc_real_t dither; /**< amplitude of uniform dither in +-dither [N·m], >= 0 */
    uint32_t dither_seed;
    fc_nfc_config_t neurofuzzy;    /**< used by FC_CONTROLLER_NEUROFUZZY */
    fc_baseline_config_t baseline; /**< used by FC_CONTROLLER_COULOMB_FF, _LUGRE_OBSERVER, _FRIEDLAND_PARK */
} fc_controller_config_t;

/** Neuro-fuzzy compensator state (private: read it through the fc_controller_* getters). Its settings
 *  are the controller's cfg.neurofuzzy, stored once; here is only what changes at run time. */
typedef struct {
    fc_nni_t nni;
    fc_nfn_t nfn;
    fc_nfn_trace_t trace;       /**< activations that produced the last torque */
    int32_t history;            /**< samples of (T, w) history available, 0..2 */
    fc_real_t torque_past[2];   /**< T(k-1), T(k-2) applied [N·m] */
    fc_real_t velocity_past[2]; /**< w(k-1), w(k-2) measured [rad/s] */
    fc_real_t nni_output;       /**< w-hat(k) [rad/s] */
    fc_real_t jacobian;         /**< dw-hat(k)/dT(k-1) of the NNI [(rad/s)/(N·m)] */
    fc_commission_t comm;       /**< phase, identification and plausibility state */
    fc_real_t gain;             /**< identified plant gain the learning law uses (cfg.gain at reset; kept by restart) */
    int32_t rest_count;         /**< consecutive samples at rest (|w| <= sign_deadband), saturating */
    fc_real_t viscous;          /**< learned viscous feedforward b [N·m·s/rad] (viscous_rate; kept by restart) */
    fc_real_t reference_past;   /**< w_d(k-1), the reference the last b * w_d was formed from [rad/s] */
    fc_real_t rate_scale;       /**< period / tuned_period: the teaching steps' factor (1 without tuned_period) */
    int32_t rest_samples;       /**< rest_samples rescaled to the period (tuned_period), set at init */
    fc_real_t latency;          /**< the response latency [s] the two above were paced for (tuned_latency); 0 =
                                     none */
    int32_t held;               /**< 1 when the last T2 was 0 by hold_deadband: the next sample learns nothing */
    int32_t nni_ready;          /**< 1 when this sample's NNI forward pass is done (the plausibility check ran it) */
    int32_t saturated; /**< 1 when the last command hit the limit: the laws other than INDIRECT skip that sample */
    fc_real_t jacobian_floor; /**< lower clamp of dw-hat/dT in force: cfg jacobian_min, or what commissioning set */
    int32_t learn_nfn;        /**< online learning switches (cfg at init; fc_controller_set_learning) */
    int32_t learn_nni;
    fc_real_t lag;       /**< the actuator lag [s] the lead was set for (lag_lead); 0 = none */
    fc_real_t lead;      /**< a of the lead: lag_lead x lag / period, at most FC_NFC_LEAD_MAX; 0 = none */
    fc_real_t lead_prev; /**< T1 of the last sample [N·m] */
    int32_t lead_primed; /**< 1 once lead_prev holds a T1 of this run */
} fc_nfc_t;

/**
 * A controller instance. Its members are private (as in Fusion): code outside the core
 * reads the state through the fc_controller_* getters below, so that the layout can change
 * (as it did when the configuration came to be stored once). The configuration is `cfg`,
 * the only copy of the neuro-fuzzy settings; the parts below keep only run-time state
 * (and the small settings of the PI, NNI, commissioning and baseline they own).
 */
typedef struct {
    fc_controller_config_t cfg;
    fc_pi_t pi;
    fc_rng_t dither_rng;
    fc_nfc_t nfc;
    fc_baseline_t baseline; /**< state of the baseline kinds 3-5 */
    uint32_t faults;        /**< sticky FC_FAULT_* bits */
    int32_t compensating;   /**< 0 once a non-finite state switched T2 off */
    fc_real_t t1;           /**< last PI part [N·m] */
    fc_real_t t2;           /**< last compensation [N·m] */
    fc_real_t torque;       /**< last command [N·m] */
} fc_controller_t;

/** Learned parameters of the neuro-fuzzy compensator, for save/load and deployment. */
typedef struct {
    int32_t hidden;
    int32_t use_bias;
    fc_real_t nni_v[FC_NNI_MAX_HIDDEN][FC_NNI_INPUTS];
    fc_real_t nni_b[FC_NNI_MAX_HIDDEN];
    fc_real_t nni_w[FC_NNI_MAX_HIDDEN];
    fc_real_t nni_bo;
    int32_t terms[FC_NFN_INPUTS];
    fc_real_t centre[FC_NFN_INPUTS][FC_NFN_MAX_TERMS];
    fc_real_t width[FC_NFN_INPUTS][FC_NFN_MAX_TERMS];
    fc_real_t weight[FC_NFN_MAX_RULES];
    /* What commissioning identified and tuned (the file's "commissioning" section, format /2): without
     * it a loaded controller would run the configured PI and, with gain 0, a law other than INDIRECT
     * would never learn again. fc_controller_get_params always fills it (has_commissioning = 1). */
    int32_t has_commissioning;   /**< 0: the values below are not part of the set (a /1 file): set_params keeps
                                      the controller's own */
    fc_real_t plant_gain;        /**< the gain the learning law uses [(rad/s)/(N·m)], finite; 0 = not identified:
                                      the laws other than FC_NFC_LAW_INDIRECT (the hybrid default) then do not learn */
    fc_real_t pi_kp;             /**< the PI gains in force (commissioning's retune applied) [N·m/(rad/s)], >= 0 */
    fc_real_t pi_ki;             /**< [N·m/rad], >= 0 */
    fc_real_t jacobian_floor;    /**< the Jacobian floor in force [(rad/s)/(N·m)]; -INFINITY = none; not NaN or
                                      +INFINITY, <= the configured jacobian_max */
    fc_real_t max_velocity_step; /**< the plausibility bound of one sample's velocity change [rad/s]
                                      (fc_identification_t.max_velocity_step); INFINITY = none; > 0, not NaN */
    fc_real_t viscous; /**< the learned viscous feedforward b [N·m·s/rad] (fc_nfc_config_t.viscous_rate), within
                            [0, the configured viscous_limit] */
    fc_real_t latency; /**< the response latency [s] the learning law was paced for (fc_nfc_config_t.tuned_latency);
                            0 = none; finite, >= 0 */
    fc_real_t lag;     /**< the actuator lag [s] the command's lead was set for (fc_nfc_config_t.lag_lead); 0 = none;
                            finite, >= 0 */
} fc_nfc_params_t;

/** PI with the paper's gains at 1 kHz; neuro-fuzzy settings at the project preset. */
fc_controller_config_t fc_controller_default_config(void);

/**
 * Checks `cfg` and the parts its kind uses; on an error names the member in `field`, e.g.
 * "neurofuzzy.nfn.terms" or "baseline.lugre.stiffness" (fc_types.h, "validator reports";
 * field may be NULL).
 * @return FC_OK, FC_ERR_NULL, FC_ERR_NONFINITE, FC_ERR_PERIOD, FC_ERR_CONTROLLER,
 *         FC_ERR_LIMIT, FC_ERR_GAIN, FC_ERR_SIZE, FC_ERR_RATE or a baseline's error.
 */
fc_status_t fc_controller_validate(const fc_controller_config_t *cfg, const char **field);

/**
 * fc_controller_validate, then copies `cfg` and initialises every part.
 * @return FC_OK, FC_ERR_NULL, FC_ERR_NONFINITE, FC_ERR_PERIOD, FC_ERR_CONTROLLER,
 *         FC_ERR_LIMIT, FC_ERR_GAIN, FC_ERR_SIZE or FC_ERR_RATE.
 */
fc_status_t fc_controller_init(fc_controller_t *c, const fc_controller_config_t *cfg);

/**
 * Everything back to the configuration, learned parameters included; faults cleared.
 * With commissioning enabled that is an untrained controller again: phase EXCITE,
 * identification cleared, jacobian_min back to its configured value.
 */
void fc_controller_reset(fc_controller_t *c);

/**
 * A new run with the learned parameters kept: integrator, histories and dither
 * restart. The phase, the identification and the Jacobian floor it set are kept;
 * in phase EXCITE the excitation starts over (its time, fit and statistics; the
 * NNI keeps its weights); the LEARN timer continues.
 */
void fc_controller_restart(fc_controller_t *c);

/**
 * Starts commissioning over (also when `commission.enable` is 0, with those
 * settings): phase EXCITE, identification, reason and FC_FAULT_IDENTIFICATION
 * cleared, jacobian_min back to its configured value, a new run
 * (fc_controller_restart). The NNI and NFN weights are kept as the starting point.
 * @return FC_OK, FC_ERR_NULL or FC_ERR_CONTROLLER (not neuro-fuzzy)
 */
fc_status_t fc_controller_recommission(fc_controller_t *c);

/**
 * One control period, no external torque.
 * FC_CONTROLLER_ORACLE is refused here: its T2 is the plant's true friction, which only a
 * simulation knows (fc_controller_step_ff). It commands 0 N·m (T1 = T2 = 0, state untouched)
 * and sets the sticky FC_FAULT_NO_FEEDFORWARD instead of running as a plain PI.
 * @param reference  w_d(k) [rad/s]
 * @param measured   measured w(k) [rad/s]
 * @return the torque command T(k) [N·m], always finite and within the limit
 */
fc_real_t fc_controller_step(fc_controller_t *c, fc_real_t reference, fc_real_t measured);

/**
 * As fc_controller_step, with an external torque `extra` [N·m] added to T1 + T2
 * before saturation (so anti-windup and the learning histories see the command
 * actually applied): for an outer compensator such as a learning agent. A
 * non-finite `extra` is ignored and sets FC_FAULT_NONFINITE_INPUT; the T2 getter stays
 * the built-in compensator's part. FC_CONTROLLER_ORACLE is refused as by fc_controller_step.
 */
fc_real_t fc_controller_step_extra(fc_controller_t *c, fc_real_t reference, fc_real_t measured, fc_real_t extra);

/**
 * As fc_controller_step_extra, with the feed-forward torque `feedforward` [N·m] that is the
 * T2 of FC_CONTROLLER_ORACLE: the controller does not know the plant, the simulation loop
 * computes the true friction at the true state and passes it (fc_sim.c, fc_env.c:
 * fc_plant_oracle_friction of fc_controller_pi_preview). Every other kind computes its own
 * T2 and does not read `feedforward`. A non-finite feedforward gives T2 = 0 for that
 * sample and sets FC_FAULT_NONFINITE_INPUT (an input, not the controller's state).
 */
fc_real_t fc_controller_step_ff(fc_controller_t *c, fc_real_t reference, fc_real_t measured, fc_real_t feedforward,
                                fc_real_t extra);

/**
 * The PI part T1 that the next step with (reference, measured) computes, without changing
 * anything: what a feed-forward source that depends on the direction the PI pushes (the
 * oracle at rest under stiction) reads before fc_controller_step_ff. Exact for every kind
 * but a neuro-fuzzy controller in phase EXCITE (which replaces the reference with its own);
 * NaN or infinite when an input is.
 */
fc_real_t fc_controller_pi_preview(const fc_controller_t *c, fc_real_t reference, fc_real_t measured);

/** 1 for the kinds whose T2 comes from the caller (FC_CONTROLLER_ORACLE): step them with fc_controller_step_ff. */
int32_t fc_controller_needs_feedforward(const fc_controller_t *c);

/** Switches online learning on or off (freeze/unfreeze) without touching the parameters. */
void fc_controller_set_learning(fc_controller_t *c, int32_t learn_nfn, int32_t learn_nni);

uint32_t fc_controller_faults(const fc_controller_t *c);
/** Clears the fault bits; a compensator switched off by a non-finite state stays off until reset, and a
 *  failed commissioning stays FC_PHASE_FAILED (a PI) until fc_controller_recommission or reset. */
void fc_controller_clear_faults(fc_controller_t *c);

/** Why fc_controller_check_params refused a parameter set. */
typedef enum {
    FC_PARAMS_OK = 0,
    FC_PARAMS_MISMATCH =
        1, /**< a size (or use_bias) differs from the configuration; `low` = `high` = the configured one */
    FC_PARAMS_NONFINITE = 2, /**< NaN or infinite (in a float build also a double beyond the float range) */
    /** outside [low, high]: the projection of the learning law (NFN), 0 for biases without use_bias,
     *  [0, INFINITY] for the PI gains, [-INFINITY, jacobian_max] for the Jacobian floor, [0, viscous_limit]
     *  for the viscous feedforward */
    FC_PARAMS_RANGE = 3,
    FC_PARAMS_NOT_POSITIVE = 4 /**< not > 0 (`low` = 0, `high` = INFINITY): commissioning.max_velocity_step */
} fc_params_fault_kind_t;

/** The first value fc_controller_check_params refused, named as in the parameter file. */
typedef struct {
    fc_params_fault_kind_t kind;
    const char *field;   /**< "nni.hidden", "nni.use_bias", "nni.v", "nni.b", "nni.w", "nni.bo", "nfn.terms",
                              "nfn.centres", "nfn.widths", "nfn.weights", "commissioning.plant_gain",
                              "commissioning.pi_kp", "commissioning.pi_ki", "commissioning.jacobian_floor",
                              "commissioning.max_velocity_step", "commissioning.viscous" or
                              "commissioning.latency"; NULL when accepted */
    int32_t index[2];    /**< the element: index[0] into the field, index[1] into its row; -1 = not used */
    fc_real_t value;     /**< the refused value */
    fc_real_t low, high; /**< the accepted closed range (high may be INFINITY) */
} fc_params_fault_t;

/** The sizes and value ranges that fc_controller_set_params accepts for this controller. */
typedef struct {
    int32_t hidden, use_bias, terms[FC_NFN_INPUTS];
    fc_real_t weight_limit; /**< |nfn.weights[k]| <= weight_limit */
    fc_real_t centre_limit; /**< |nfn.centres[i][j]| <= centre_limit */
    fc_real_t width_floor;  /**< nfn.widths[i][j] >= width_floor */
} fc_nfc_params_shape_t;

/* ---- getters (use these rather than the struct members) ---- */
/** The phase; FC_PHASE_NONE for every kind but a commissioning neuro-fuzzy controller. */
fc_phase_t fc_controller_phase(const fc_controller_t *c);
/** Which identification check failed (FC_COMMISSION_OK while none has). */
fc_commission_reason_t fc_controller_commission_reason(const fc_controller_t *c);
/** Fraction of excitation + learning done, 0..1 (1 when COMPENSATE or FAILED, 0 when NONE). */
fc_real_t fc_controller_commission_progress(const fc_controller_t *c);
/** Plant time until COMPENSATE [s] (0 when there is none left). */
fc_real_t fc_controller_commission_time_left(const fc_controller_t *c);
/** What commissioning identified (valid = 0 until its checks passed); NULL unless neuro-fuzzy. */
const fc_identification_t *fc_controller_identification(const fc_controller_t *c);
/** The identified gain (fc_identification_t.gain) [(rad/s)/(N·m)]; NAN if none. */
fc_real_t fc_controller_identified_gain(const fc_controller_t *c);
/** FC_FAULT_* plausibility bits of the last sample (0 when it was plausible). */
uint32_t fc_controller_plausibility_flags(const fc_controller_t *c);
/** The NNI's prediction w-hat(k) of the last sample [rad/s]; 0 unless neuro-fuzzy. */
fc_real_t fc_controller_nni_output(const fc_controller_t *c);
/** The NNI's dw-hat(k)/dT(k-1) of the last sample [(rad/s)/(N·m)]; 0 unless neuro-fuzzy. */
fc_real_t fc_controller_jacobian(const fc_controller_t *c);
/** The Jacobian floor in force in the NFN update (jacobian_min, or the one commissioning set). */
fc_real_t fc_controller_jacobian_floor(const fc_controller_t *c);
/** The learned viscous feedforward b [N·m·s/rad] (fc_nfc_config_t.viscous_rate); 0 for other kinds. */
fc_real_t fc_controller_viscous(const fc_controller_t *c);
/** The configuration the controller was initialised with (what commissioning changes is state, not here). */
const fc_controller_config_t *fc_controller_config(const fc_controller_t *c);
/** The activations of the NFN's last forward pass, the ones the next update pairs with; NULL unless neuro-fuzzy. */
const fc_nfn_trace_t *fc_controller_nfn_trace(const fc_controller_t *c);
/** The rules of the NFN (the product of its terms); 0 unless neuro-fuzzy. */
int32_t fc_controller_nfn_rules(const fc_controller_t *c);
/** The baseline observer's estimate [N·m]: LuGre F-hat, Friedland-Park a-hat; 0 for Coulomb feed-forward and the
 *  kinds that are no baseline. */
fc_real_t fc_controller_baseline_estimate(const fc_controller_t *c);
/** The PI part T1, the compensation T2 and the command T of the last sample [N·m]. */
fc_real_t fc_controller_t1(const fc_controller_t *c);
fc_real_t fc_controller_t2(const fc_controller_t *c);
fc_real_t fc_controller_torque(const fc_controller_t *c);

/** Copies the learned parameters out, with what commissioning identified and tuned (has_commissioning = 1;
 *  a controller that has not identified gives its configured values: plant_gain = neurofuzzy.gain, 0 by
 *  default). @return FC_OK, FC_ERR_NULL or FC_ERR_CONTROLLER (not neuro-fuzzy). */
fc_status_t fc_controller_get_params(const fc_controller_t *c, fc_nfc_params_t *params);
/** The shape and limits a parameter set must have. @return FC_OK, FC_ERR_NULL or FC_ERR_CONTROLLER. */
fc_status_t fc_controller_params_shape(const fc_controller_t *c, fc_nfc_params_shape_t *shape);
/**
 * Checks a parameter set against the controller without loading it: sizes equal to the
 * configuration, every value finite, NFN weights, centres and widths within the limits
 * the learning law's projection keeps them in, biases 0 without use_bias; with
 * has_commissioning also plant_gain finite, pi_kp and pi_ki finite and >= 0 (as fc_pi's
 * validator), jacobian_floor -INFINITY or finite and <= jacobian_max, max_velocity_step
 * INFINITY or finite and > 0, viscous within [0, viscous_limit].
 * @param fault  receives the first refused value (may be NULL)
 * @return FC_OK, FC_ERR_NULL, FC_ERR_CONTROLLER or FC_ERR_PARAMS.
 */
fc_status_t fc_controller_check_params(const fc_controller_t *c, const fc_nfc_params_t *params,
                                       fc_params_fault_t *fault);
/**
 * Loads learned parameters after fc_controller_check_params accepted them; a refused
 * set changes nothing. @return FC_OK, FC_ERR_NULL, FC_ERR_CONTROLLER or FC_ERR_PARAMS.
 * A commissioning controller then skips commissioning: phase COMPENSATE,
 * FC_FAULT_IDENTIFICATION cleared (phase NONE stays NONE). With has_commissioning the
 * learning law's gain, the PI's Kp and Ki, the Jacobian floor and the plausibility bound
 * become the set's, as commissioning would have left them (the bound goes into
 * fc_identification_t.max_velocity_step; the rest of that report stays cleared, valid = 0:
 * this controller identified nothing), and the learned viscous feedforward becomes the
 * set's too. Without has_commissioning all of
 * them stay as they are. restart keeps them; reset and recommission put the gain, the PI
 * gains, the floor and the bound back to the configuration (recommission keeps the viscous
 * feedforward, as it keeps the weights).
 */
fc_status_t fc_controller_set_params(fc_controller_t *c, const fc_nfc_params_t *params);

#ifdef __cplusplus
}
#endif

#endif
