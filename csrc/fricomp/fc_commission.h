/**
 * @file fc_commission.h
 * @brief Self-commissioning of the neuro-fuzzy controller (identify -> check ->
 *        learn -> compensate, like a drive's auto-tune) and plausibility checks
 *        of the measurement.
 *
 * A neuro-fuzzy controller with `commission.enable = 1` starts untrained in
 * FC_PHASE_EXCITE: for `excite_time` it ignores the caller's reference and
 * tracks its own (seeded velocity levels in +-excite_amplitude, each held
 * `excite_hold`) under its PI with a uniform torque dither of +-excite_dither;
 * its NNI learns (the NFN is frozen and T2 = 0), and a least-squares ARX model
 * of the torque -> velocity response is fitted recursively beside it:
 * @f$\Delta y(k) = c_1 y(k-1) + c_2 \Delta y(k-1) + \sum_{i=1}^{6} b_i u(k-i) + f\,\mathrm{sgn}(y(k-1)) + d@f$
 * (the difference form of ARX(2, 6): six torque lags cover a few ms of current-loop
 * lag, 0-2 periods of delay and the encoder's mean-velocity measurement). From
 * it come the impulse response h(i) = dw(k+i)/dT(k), its peak (the identified
 * one-step-equivalent gain, `fc_identification_t.gain`) and the step response
 * after the horizon. Then the checks, in this order, each with a reason code:
 * torque excitation, time moving, run-away (also during the excitation: the
 * excitation stops at once), a finite fit, the sign of the gain, its range and
 * its statistical uncertainty. Passed: FC_PHASE_LEARN (the NFN learns on the
 * caller's reference and compensates; the NFN update's Jacobian floor becomes
 * floor_fraction x gain) for `learn_time`, then FC_PHASE_COMPENSATE. Failed:
 * FC_PHASE_FAILED, the controller stays a PI (T2 = 0, nothing learns) and
 * raises FC_FAULT_IDENTIFICATION with the reason readable by a getter.
 *
 * Plausibility (`plausibility.enable = 1`): every measurement is checked
 * against the physics the controller runs on -- a velocity change per sample
 * beyond what the torque limit can produce through the identified gain
 * (FC_FAULT_IMPLAUSIBLE_ACCELERATION), a speed beyond `max_velocity`
 * (FC_FAULT_IMPLAUSIBLE_VELOCITY), a reading frozen at a non-zero value while the
 * command moved (FC_FAULT_FROZEN_MEASUREMENT), a velocity persistently opposite
 * to a large torque although the identified gain is positive
 * (FC_FAULT_SIGN_INCONSISTENT). Such a sample, and `hold_samples` after it, is
 * not learned from, so garbage never reaches the learned parameters. A reading
 * too far from the last plausible one (acceleration, speed), or a missing one
 * (NaN, inf) outside the excitation, is replaced by that last plausible reading
 * for up to `stand_in_time` in a row: one spike does not put a sample at the
 * torque limit, and T2 goes on. A flagged reading acted on as it is (frozen,
 * sign, a run of spikes beyond stand_in_time) gets T2 = 0 for it and the
 * `hold_samples` after it.
 */
#ifndef FC_COMMISSION_H
#define FC_COMMISSION_H

#include "fc_rng.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Phase of a neuro-fuzzy controller (fc_controller_phase). */
typedef enum {
    FC_PHASE_NONE = 0,       /**< no commissioning: runs as configured (the paper's path, PI and baselines) */
    FC_PHASE_EXCITE = 1,     /**< own excitation reference + dither, NNI and ARX identify, T2 = 0 */
    FC_PHASE_LEARN = 2,      /**< identification passed: NFN learns on the caller's reference and compensates */
    FC_PHASE_COMPENSATE = 3, /**< commissioned (or trained parameters loaded): learning as configured */
    FC_PHASE_FAILED = 4      /**< identification failed its checks: PI only, FC_FAULT_IDENTIFICATION */
} fc_phase_t;

/** Which identification check failed (fc_controller_commission_reason). */
typedef enum {
    FC_COMMISSION_OK = 0,             /**< no check failed (yet) */
    FC_COMMISSION_NO_EXCITATION = 1,  /**< torque standard deviation below min_torque_std, or too few samples to fit */
    FC_COMMISSION_NOT_MOVING = 2,     /**< |w| > moving_velocity in less than min_moving_fraction of the samples */
    FC_COMMISSION_RUNAWAY = 3,        /**< |w| > runaway_factor x (excite_amplitude + moving_velocity) for runaway_time
                                           on end, or for a quarter of the excitation after its first second, or for
                                           half of it at its end (e.g. inverted torque): the excitation stops at once.
                                           A run-away in both directions (the PI loop oscillating) with retune_radius
                                           > 0 starts the excitation again under Kp, Ki x 1/sqrt(2) instead, down to
                                           1/4 of the configured gains; this reason is given when that is spent */
    FC_COMMISSION_NONFINITE = 4,      /**< the fit or the NNI became non-finite */
    FC_COMMISSION_GAIN_SIGN = 5,      /**< the identified torque -> velocity gain is not positive and the torque did
                                           no work on the shaft (sum T w over the excitation at most 0.1 x
                                           sqrt(sum T^2 sum w^2)): the torque wired the wrong way round. Also
                                           checked every 0.5 s of the excitation, which stops at once */
    FC_COMMISSION_GAIN_RANGE = 6,     /**< the horizon gain is outside [gain_min, gain_max] */
    FC_COMMISSION_GAIN_UNCERTAIN = 7, /**< the gain's standard error exceeds max_gain_uncertainty x gain; or the
                                           gain is not positive while the torque did work on the shaft (the fit
                                           failed, not the wiring: a heavy plant behind a coarse encoder) */
    FC_COMMISSION_IMPLAUSIBLE = 8     /**< the measurement failed the plausibility checks: the same reading for
                                           FC_COMMISSION_FROZEN_FACTOR x frozen_time while the command moved (the
                                           excitation stops at once: it would drive the motor blind), or flagged
                                           in more samples than ran away when most were unusable */
} fc_commission_reason_t;

#define FC_ARX_TORQUE_LAGS 6             /**< b_1..b_6 */
#define FC_PLAUSIBILITY_RESIDUAL_TIME 1  /**< [s] the residual's RMS is over this long (residual_factor) */
#define FC_COMMISSION_FROZEN_FACTOR 10   /**< a reading frozen this x frozen_time stops the excitation */
#define FC_ARX_PARAMS 10                 /**< c_1, c_2, b_1..b_6, f, d */
#define FC_LAG_LAGS 16                   /**< lags of the dither's correlations the actuator lag is fitted on */
#define FC_LAG_STEPS 40                  /**< the lags tried are 0..FC_LAG_STEPS / 4 periods, in quarter periods */
#define FC_COMMISSION_HORIZON_MAX 1000   /**< samples of impulse response examined at most */
#define FC_COMMISSION_TIME_MAX 1000000   /**< [s] bound of excite_time, learn_time and frozen_time */
#define FC_PLAUSIBILITY_HOLD_MAX 1000000 /**< bound of hold_samples */
#define FC_PLAUSIBILITY_STAND_IN_MAX 1   /**< [s] bound of stand_in_time: longer, the drive would run blind */
/** Changes of the PI's output T1 between the two torque limits per second, with T1 at a limit for a quarter
 *  of the time, in two retune windows on end (0.25 s each) without a retune step between them, at which
 *  the PI loop is taken as oscillating and retried with gentler gains, as a run-away both ways is. A level
 *  change of the excitation saturates one way and overshoots at most once the other; T1 excludes the dither,
 *  which can swing a saturated command across a small torque limit at random. */
#define FC_COMMISSION_BANG_RATE 20

typedef struct {
    int32_t enable;             /**< 1 = an untrained controller commissions itself; 0 (default) = paper path */
    fc_real_t excite_time;      /**< excitation + identification [s], > 0; default 10 */
    fc_real_t excite_amplitude; /**< levels of the own reference in +-this [rad/s], >= 0; default 1.5 */
    fc_real_t excite_hold;      /**< hold time of each level [s], > 0; default 0.5 */
    fc_real_t excite_dither;    /**< uniform torque dither +-this during the excitation [N·m], >= 0; default 1 */
    fc_real_t learn_time;       /**< LEARN phase before COMPENSATE [s], >= 0; default 20 */
    fc_real_t
        floor_fraction;     /**< > 0: jacobian_min := this x identified gain on entering LEARN; 0 = keep; default 0.8 */
    fc_real_t horizon_time; /**< horizon of the step-response gain [s], > 0; default 0.02; at least
                                 FC_ARX_TORQUE_LAGS samples (below 300 Hz by default) */
    fc_real_t gain_min;     /**< accepted horizon gain [(rad/s)/(N·m)], > 0; default 1e-3 */
    fc_real_t gain_max;     /**< > gain_min; default 1e3 */
    fc_real_t max_gain_uncertainty; /**< standard error / gain at most, > 0; default 0.5 */
    fc_real_t min_torque_std;       /**< [N·m], >= 0; default 0.05 */
    fc_real_t moving_velocity;      /**< |w| above this counts as moving [rad/s], >= 0; default 0.05 */
    fc_real_t min_moving_fraction;  /**< [0, 1]; default 0.3 */
    fc_real_t runaway_factor;       /**< run-away speed = this x (excite_amplitude + moving_velocity), > 0; default 4 */
    fc_real_t runaway_time;         /**< [s], > 0; default 0.1 */
    fc_real_t retune_radius;        /**< in [0, 1); 0 = off; default 0.97. Identification passed, the identified
                                         plant under the PI's proportional gain is checked: if its slowest pole
                                         has a modulus above this (a light plant with a current-loop lag and a
                                         delay: a loop close to oscillating, which friction compensation, taking
                                         away the friction's damping, would push over), Kp and Ki are scaled by
                                         the largest of 1/sqrt(2)^n that brings it within (1/4 at
                                         most): a drive's auto-tune. A loop already growing is stepped down during
                                         the excitation, every 0.5 s; one that runs away in both directions
                                         has its excitation started again a step lower (RUNAWAY, retries).
                                         A failed identification, reset and
                                         recommission restore the configured gains. fc_identification_t says
                                         what it found and did (loop_radius, pi_scale). */
} fc_commission_config_t;

typedef struct {
    int32_t enable;             /**< 1 = check every measurement; 0 (default) = paper path */
    fc_real_t max_acceleration; /**< |dw/dt| bound [rad/s^2], > 0; INFINITY (default) = derived from commissioning:
                                     accel_margin x 2 T_limit x gain per sample + 10 x the fit's residual std */
    fc_real_t accel_margin;     /**< >= 1; default 2 */
    fc_real_t max_velocity;     /**< |w| bound [rad/s], > 0; INFINITY (default) = none */
    fc_real_t frozen_time;      /**< identical non-zero readings for this long [s] are frozen, > 0; default 0.05 */
    fc_real_t
        frozen_torque_fraction; /**< ... if the command moved by this x torque limit meanwhile, > 0; default 0.2 */
    fc_real_t sign_time;        /**< time constant of the sign-consistency average [s], > 0; default 0.2 */
    fc_real_t sign_threshold;   /**< average of sgn(w) sgn(T) below this is inconsistent, in (-1, 1); default -0.5 */
    fc_real_t sign_velocity;    /**< only samples with |w| above this [rad/s] count, >= 0; default 0.2 */
    fc_real_t sign_torque_fraction; /**< ... and |T| above this x torque limit, in [0, 1); default 0.1 */
    int32_t hold_samples;    /**< learning stays suspended this many samples after a flagged one, >= 0; default 3 */
    fc_real_t stand_in_time; /**< [s] a reading implausibly far from the last plausible one, or missing (NaN,
                                  inf; not during the excitation), is replaced by that last plausible one for
                                  up to this long in a row, in [0, FC_PLAUSIBILITY_STAND_IN_MAX]; default 0.005;
                                  0 = the PI acts on every finite reading and a missing one gives 0 N·m */
    /** > 0: a reading at rest (|w| <= 0.1 x commissioning's moving_velocity) for more than stall_time while the torque
     *  commanded one way exceeds stall_factor x the largest it has broken away under that way (the largest torque
     *  it stood under through a stick of stall_time that ended in motion that way for stall_time; since the last
     *  restart, outside the excitation) is FC_FAULT_FROZEN_MEASUREMENT:
     *  a sensor that reads 0 (a dropout that is not NaN) or a locked rotor, not friction to learn. Armed in each
     *  direction once the shaft has broken away that way. >= 0, finite; default 3; 0 = off. */
    fc_real_t stall_factor;
    fc_real_t stall_time; /**< see stall_factor [s], > 0, <= FC_COMMISSION_TIME_MAX; default 0.01 */
    /** > 0: a sudden stop, a reading at rest (as for stall_factor) farther from the NNI's one-step prediction
     *  than this x the RMS of its residual (over the last FC_PLAUSIBILITY_RESIDUAL_TIME of plausible readings)
     *  + accel_margin x g x (twice the largest breakaway torque the stall check has seen + the torque's recent
     *  swing), g the larger of the identified gain and the NNI's own answer to torque, is
     *  FC_FAULT_IMPLAUSIBLE_ACCELERATION and stood in for like a reading beyond the acceleration bound: a
     *  dropout that reads 0 from a moving shaft is caught at its first sample, not after stall_time. Armed
     *  outside the excitation once FC_PLAUSIBILITY_RESIDUAL_TIME of plausible readings and a breakaway have
     *  been seen since the last restart. >= 0, finite; default 8; 0 = off. */
    fc_real_t residual_factor;
} fc_plausibility_config_t;

/** What commissioning identified (all NAN/0 until it ran). */
typedef struct {
    int32_t valid; /**< 1 once the checks passed */
    fc_real_t
        gain; /**< peak of h(i) = dw(k+i)/dT(k), i = 1..horizon [(rad/s)/(N·m)]: the hand-off to the learning law */
    int32_t peak_lag;   /**< i at the peak (1 = no delay) */
    fc_real_t latency;  /**< [s] the first i at which h(i) reaches half the peak, times the period: how late the loop
                             answers a torque (a period, the delay, most of a current-loop lag) */
    fc_real_t gain_std; /**< standard error of gain (from the fit's covariance) */
    fc_real_t one_step_gain;     /**< h(1) */
    fc_real_t horizon_gain;      /**< sum of h(i) over the horizon: the step response after horizon_time */
    int32_t horizon;             /**< samples */
    fc_real_t nni_jacobian;      /**< mean NNI dw-hat/dT(k-1) over the last 20 % of the excitation */
    fc_real_t torque_std;        /**< [N·m] over the excitation */
    fc_real_t velocity_std;      /**< [rad/s] */
    fc_real_t moving_fraction;   /**< [-] */
    fc_real_t residual_std;      /**< one-step residual of the fit [rad/s] */
    fc_real_t max_velocity_step; /**< derived plausibility bound per sample [rad/s]; INFINITY if none */
    fc_real_t loop_radius;       /**< slowest pole modulus of the identified plant under the configured Kp */
    fc_real_t pi_scale;          /**< factor the retune applied to Kp and Ki (1 = none) */
    fc_real_t retuned_radius;    /**< the same modulus under the retuned Kp (= loop_radius without retune) */
    int32_t retries; /**< excitations started again after a run-away in both directions (retune_radius > 0) */
    fc_real_t lag;   /**< [s] the first-order lag between command and torque (a current loop) that the torque dither
                          shows: fitted to the open-loop response of the speed to the dither, which its correlations
                          with the speed and the torque give unbiased by the PI's feedback of the sensor's noise
                          (fc_commission.c); 0 = none shown; NAN before the excitation ended */
} fc_identification_t;

/** Plausibility state (private by convention). */
typedef struct {
    int32_t have_last;
    fc_real_t last_velocity; /**< last plausible measurement [rad/s] */
    int32_t since_last;      /**< samples since it */
    int64_t
        frozen_count; /**< identical readings in a row, saturating at FC_COMMISSION_FROZEN_FACTOR x frozen_samples */
    fc_real_t frozen_value, frozen_torque0, frozen_torque_dev;
    fc_real_t sign_avg;
    int32_t suspend;           /**< samples of learning still suspended */
    int32_t withhold;          /**< samples of T2 still withheld (a flagged reading acted on as it was) */
    int64_t stood_in;          /**< readings replaced by last_velocity since the budget last refilled */
    int64_t clean;             /**< plausible readings in a row, saturating at stand_in_samples */
    uint32_t flags;            /**< FC_FAULT_* plausibility bits raised by the last sample */
    int32_t still;             /**< readings at rest in a row (stall_factor) */
    int32_t stalled;           /**< ... of them under a torque beyond stall_factor x the breakaway torque that way */
    int32_t moving;            /**< readings moving the candidate breakaway's way since it left rest */
    fc_real_t break_candidate; /**< |T| it left rest under, until it has moved for stall_time; 0 = none */
    int32_t break_way;         /**< its direction: 1 forwards, 0 backwards */
    fc_real_t stick_torque[2]; /**< the largest |T| each way through the current stick [N·m] */
    fc_real_t break_torque[2]; /**< the largest |T| the shaft left rest under, backwards / forwards [N·m]; 0 = none */
    fc_real_t residual_ms;     /**< mean square of the NNI's one-step residual over plausible readings [(rad/s)^2] */
    int64_t residual_n;        /**< plausible readings in it, saturating at residual_samples */
    fc_real_t torque_prev;     /**< the torque commanded the sample before last_torque [N·m] */
    fc_real_t torque_swing;    /**< sum of |torque changes|, decaying over the identified latency [N·m] */
    fc_real_t swing_latency;   /**< the latency swing_decay was computed for [s] (NaN: none yet) */
    fc_real_t swing_decay;     /**< exp(-period / that latency) */
} fc_plausibility_t;

/** Commissioning state (private by convention; read it with the fc_controller_* getters). */
typedef struct {
    fc_commission_config_t cfg;
    fc_plausibility_config_t pcfg;
    fc_phase_t phase;
    fc_commission_reason_t reason;
    fc_identification_t ident;
    fc_plausibility_t plaus;
    fc_real_t period, torque_limit;
    int64_t excite_samples, learn_samples, done; /**< done: samples of the current run of the machine */
    int64_t run_start; /**< first sample of the current excitation (restart begins it again) */
    fc_rng_t level_rng;
    uint32_t seed;
    fc_real_t level;
    int64_t hold_samples, block;
    int64_t second_samples, runaway_samples, sign_check_samples, frozen_samples, retune_samples, stall_samples,
        stand_in_samples, residual_samples; /**< derived at init */
    /* fit and statistics of the excitation */
    fc_real_t theta[FC_ARX_PARAMS];
    fc_real_t p[FC_ARX_PARAMS][FC_ARX_PARAMS];
    fc_real_t u_past[FC_ARX_TORQUE_LAGS];
    fc_real_t y_past[2];
    int32_t history, skip;
    int64_t fit_n, stat_n, moving_n, runaway_n, runaway_total, implausible_total, jac_n;
    uint32_t runaway_signs;  /**< bit 0: beyond the run-away speed forwards, bit 1: backwards, this excitation */
    int64_t saturated_total; /**< samples of T1 at a torque limit this retune window */
    int64_t saturated_flips; /**< changes of that limit this retune window */
    int32_t saturated_sign;  /**< the limit (+1, -1) of T1's last saturated sample; 0 = none yet */
    int32_t bang_windows;    /**< retune windows on end in which T1 banged between the torque limits */
    fc_real_t res_sum2, t_mean, t_m2, w_mean, w_m2, jac_sum;
    fc_real_t tw; /**< sum of torque x speed over the same samples [N·m·rad/s]: the torque's work on the shaft */
    fc_real_t u_scale, y_scale;
    /* the dither's correlations for the lag: d(k-1)..d(k-FC_LAG_LAGS), sum dw(k) d(k-i), sum T(k) d(k-i),
     * sum dw^2 and sum d^2 over lag_n samples, and w(k-1) */
    fc_real_t dither_past[FC_LAG_LAGS];
    fc_real_t r_dw[FC_LAG_LAGS + 1], r_td[FC_LAG_LAGS + 1], dw2, d2, w_prev;
    int64_t lag_n;
    /* the fit of the lag, one lag of the grid a sample over the excitation's last samples: the response the
     * correlations gave (NAN: none to fit), its sum of squares, each lag's best residual, and the next lag to
     * fit (-1: the correlations still accumulate) */
    fc_real_t lag_g[FC_LAG_LAGS + 1], lag_gg, lag_sse[FC_LAG_STEPS + 1];
    int32_t lag_next;
} fc_commission_t;

/** Defaults as documented per field (enable = 0). */
fc_commission_config_t fc_commission_default_config(void);
/** Defaults as documented per field (enable = 0). */
fc_plausibility_config_t fc_plausibility_default_config(void);

/** Checks `cfg`; on an error names the member in `field` (fc_types.h, "validator reports"; field may be NULL).
 *  @return FC_OK, FC_ERR_NULL, FC_ERR_NONFINITE or FC_ERR_LIMIT. */
fc_status_t fc_commission_validate(const fc_commission_config_t *cfg, const char **field);
/** Checks `cfg`; on an error names the member in `field` (fc_types.h, "validator reports"; field may be NULL).
 *  @return FC_OK, FC_ERR_NULL, FC_ERR_NONFINITE or FC_ERR_LIMIT. */
fc_status_t fc_plausibility_validate(const fc_plausibility_config_t *cfg, const char **field);

/** Copies the (validated) configurations; phase EXCITE if enabled, else NONE. */
void fc_commission_init(fc_commission_t *m, const fc_commission_config_t *cfg, const fc_plausibility_config_t *pcfg,
                        fc_real_t period, fc_real_t torque_limit, uint32_t seed);
/** Starts over: phase EXCITE, identification cleared. */
void fc_commission_start(fc_commission_t *m);
/** A new run: in EXCITE the excitation starts again (time, fit, statistics); elsewhere nothing is lost. */
void fc_commission_restart(fc_commission_t *m);
/** Trained parameters were loaded: phase COMPENSATE unless the machine is off (NONE). */
void fc_commission_skip(fc_commission_t *m);

/** The excitation reference for this sample [rad/s] (phase EXCITE only). */
fc_real_t fc_commission_reference(fc_commission_t *m);

/**
 * Records sample k of the excitation: the measurement w(k), the torque T(k) just
 * commanded, the PI's own output T1(k) (before the dither and the torque limit),
 * the dither drawn for it and the NNI's Jacobian of this sample. Ends the excitation (checks, then phase
 * LEARN or FAILED) when its time is up or on a run-away. A run-away in both
 * directions, or T1 banging from one torque limit to the other for two retune
 * windows (FC_COMMISSION_BANG_RATE), with a retune step left starts the excitation again
 * instead, with ident.pi_scale one step lower; the steps spent, it fails
 * FC_COMMISSION_RUNAWAY.
 * @return 1 when the phase changed, 2 when the excitation started again (the caller
 *         applies ident.pi_scale to the configured gains and restarts its loop state)
 */
int32_t fc_commission_record(fc_commission_t *m, fc_real_t measured, fc_real_t torque, fc_real_t loop_torque,
                             fc_real_t dither, fc_real_t nni_jacobian);

/** Advances the LEARN timer by one sample; @return 1 when it moved on to COMPENSATE. */
int32_t fc_commission_tick(fc_commission_t *m);

/**
 * Checks the measurement w(k), read through `measured`, against the last plausible
 * one, the torque T(k-1) last commanded and `predicted`, the NNI's w-hat(k) (NaN: none),
 * with `gain`, how much that prediction moves per N·m (the larger of the identified gain and
 * the NNI's own), and the identified `latency` [s]; @return the FC_FAULT_* plausibility bits
 * of this sample (0 when plausible or when disabled; FC_FAULT_NONFINITE_INPUT for a
 * missing reading). An implausible or missing reading is replaced, through
 * `measured`, by the last plausible one within stand_in_time; a missing reading left
 * non-finite could not be stood in for. fc_commission_suspended() then says whether
 * this sample may be learned from.
 */
uint32_t fc_plausibility_check(fc_commission_t *m, fc_real_t *measured, fc_real_t last_torque, fc_real_t predicted,
                               fc_real_t gain, fc_real_t latency);
/** 1 while learning is suspended by a recent implausible sample. */
int32_t fc_commission_suspended(const fc_commission_t *m);
/** During the excitation: 1 when the reading w(k) would stay out of the fit (beyond the run-away speed, or
 *  within the samples after one whose regressors still hold it), so that the NNI does not learn it either. */
int32_t fc_commission_unusable(const fc_commission_t *m, fc_real_t measured);
/** 1 while T2 is withheld: a recent flagged reading that was acted on as it was (not stood in for). */
int32_t fc_commission_withheld(const fc_commission_t *m);
/** Clears the plausibility history (a new run). */
void fc_plausibility_restart(fc_commission_t *m);

/** 0..1: fraction of excite_time + learn_time done (1 in COMPENSATE/FAILED, 0 in NONE). */
fc_real_t fc_commission_progress(const fc_commission_t *m);
/** Plant time left until COMPENSATE [s] (0 in NONE, COMPENSATE and FAILED). */
fc_real_t fc_commission_time_left(const fc_commission_t *m);

/**
 * Largest pole modulus of the fitted ARX model (its linear part: c_1, c_2, b_1..b_6)
 * in closed loop with a proportional gain kp [N·m/(rad/s)], u(k) = -kp w(k): the
 * growth rate of its free response from an impulse, over samples 150..300 (a
 * power iteration). 0 for a response that dies out exactly; INFINITY if non-finite.
 */
fc_real_t fc_commission_loop_radius(const fc_commission_t *m, fc_real_t kp);

/**
 * The retune of fc_commission_config_t.retune_radius for a PI whose proportional
 * gain is kp now: returns the factor for Kp and Ki (1 when retune_radius = 0 or
 * nothing is needed). During the excitation (final = 0, when fc_commission_retune_due())
 * one step of 1/sqrt(2) when the identified loop grows (modulus > 1); at its
 * end (final = 1, the checks passed) as many steps as bring the modulus within
 * retune_radius. A step is taken only if it moves the modulus inward by at least
 * 0.1 x (1 - retune_radius): a slow mode that a lower Kp does not move (a heavy
 * inertia's, a cogging torque's, a resonance's) keeps the gains. Never below 1/4 of
 * the configured gains in all. Fills
 * ident.loop_radius (final fit, configured gains), ident.pi_scale (the product of
 * the factors) and ident.retuned_radius (the gains now).
 */
fc_real_t fc_commission_retune(fc_commission_t *m, fc_real_t kp, int32_t final);

/** During the excitation: whether the sample just recorded is one of the retune's checks
 * (every 0.25 s of the excitation, from its first 0.25 s). */
int32_t fc_commission_retune_due(const fc_commission_t *m);

/** "FC_PHASE_EXCITE", ... */
const char *fc_phase_name(fc_phase_t phase);
/** "FC_COMMISSION_GAIN_SIGN", ... */
const char *fc_commission_reason_name(fc_commission_reason_t reason);

#ifdef __cplusplus
}
#endif

#endif
