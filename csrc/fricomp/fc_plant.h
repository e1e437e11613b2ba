/**
 * @file fc_plant.h
 * @brief The DC motor of eq. (1): @f$J\dot w = -B w + T - T_f - T_d@f$, @f$\dot\theta = w@f$,
 *        driven through an actuator: the ideal one of the paper, a first-order torque lag,
 *        or the armature circuit; optionally behind a transport delay.
 *
 * The command and the load T_d are held constant over each call of
 * fc_plant_step (zero-order hold); the plant is integrated inside it with
 * `substeps` classical RK4 steps. For friction models with stiction, a step
 * that would carry w through zero is cut at the crossing (located by bisection
 * on the RK4 flow), and the stick/slip decision is taken there with the exact
 * set-valued friction law, so stick-slip is integrated without the chattering
 * of a smoothed sign function.
 *
 * Fast path: where the friction is affine in w over a whole period -- no
 * friction, or a memoryless model moving faster than the velocity beyond which
 * its nonlinear part is below the rounding of fc_real_t (the critical velocity
 * of eq. 2; for Stribeck w_s (ln((F_s - F_c)/(eps F_s)))^(1/delta)) -- eq. (1) is
 * linear and the period is advanced by its exact solution,
 * @f$w(t) = w_\infty + (w_0 - w_\infty) e^{-(B + F_v) t / J}@f$; the solution is
 * monotone, so both ends inside the region prove the whole period is.
 *
 * Actuator (all optional; the defaults are the paper's ideal actuator, bit for bit):
 * - Transport delay of `delay` = n control periods: the command of step k acts in
 *   step k + n (a FIFO inside the plant, zeros after reset). fc_plant_step must be
 *   called once per control period for n to mean periods.
 * - Torque lag, `torque_lag` = tau > 0 [s]: the shaft torque follows the
 *   saturated command T_c with @f$\tau \dot T = T_c - T@f$. Over a period T_c is
 *   held, so @f$T(t) = T_c + (T(0) - T_c) e^{-t/\tau}@f$ is used in closed form
 *   at every RK4 stage (exact for any tau, no stiffness); the stick/slip test
 *   and the zero-crossing cut use this instantaneous torque (a stuck shaft breaks
 *   away at the located instant T(t) - T_d leaves the static band, T(t) being
 *   monotone over the period). The exact fast path stays exact: with the lag the
 *   linear ODE has the solution @f$w_\infty + A e^{-kt/J} + C e^{-t/\tau}@f$, whose
 *   derivative changes sign at most once, so equal signs of dw/dt at both ends
 *   plus both ends in the affine region prove the whole period is; otherwise
 *   (and when k/J is within 1e-2 of 1/tau, where A and C cancel) RK4 is used.
 * - Armature circuit (`armature.mode` != FC_ARMATURE_OFF): current i [A] with
 *   @f$L \dot i = V - R i - K_e w@f$, shaft torque @f$T = K_t i@f$, integrated with
 *   the mechanics by RK4 (no exact fast path). FC_ARMATURE_CURRENT_PI: the
 *   command is a torque [N·m], saturated to T_max, turned into the current
 *   reference i_ref = T_c / K_t of a continuous PI in the drive,
 *   V = sat(kp (i_ref - i) + x, +-V_max), @f$\dot x = k_i (i_{ref} - i)@f$ except while
 *   V is saturated and the error pushes further (conditional integration).
 *   FC_ARMATURE_VOLTAGE: the command is the voltage V [V] itself, saturated to
 *   +-V_max (T_max unused). At rest the stick test uses K_t i at the end of each
 *   sub-step (a torque excursion beyond the breakaway level shorter than one
 *   sub-step, that returns inside it, is not seen).
 *
 * Stiffness: the RK4 sub-step h is kept at lambda h <= 1, lambda a bound on the fastest
 * mode: (B + F_v + sigma_1)/J + sqrt(sigma_0/J) near rest (LuGre, Dahl:
 * J s^2 + (B + F_v + sigma_1) s + sigma_0), plus the bristle relaxation
 * sigma_0 |w| / F_c while sliding (evaluated every period at |w| plus the largest
 * change of w in that period), F_c/(eps J) for TANH, and for accuracy (the
 * transients follow every command change) 4/tau for the lag's sampled exponential
 * and 4 ((R + kp)/L + sqrt(k_i/L) + sqrt(K_t K_e/(L J))) for the armature. A period needing more than
 * `substeps` gets more (up to FC_MAX_SUBSTEPS); fc_plant_check_period refuses a
 * period whose near-rest bound needs more than FC_MAX_SUBSTEPS (FC_ERR_STIFF).
 *
 * Divergence: a step that leaves w non-finite or beyond FC_MAX_SPEED (or the
 * current non-finite) sets a sticky fault bit (FC_PLANT_FAULT_*); the plant
 * then keeps its last finite state and ignores further steps until reset.
 */
#ifndef FC_PLANT_H
#define FC_PLANT_H

#include "fc_friction.h"

#ifdef __cplusplus
extern "C" {
#endif

/** How the command reaches the shaft when the armature circuit is simulated. */
typedef enum {
    FC_ARMATURE_OFF = 0,        /**< no circuit: ideal actuator or torque lag */
    FC_ARMATURE_CURRENT_PI = 1, /**< torque command -> i_ref = T/K_t -> current PI with voltage limit */
    FC_ARMATURE_VOLTAGE = 2     /**< the command is the armature voltage [V] */
} fc_armature_mode_t;

/** Armature circuit L di/dt = V - R i - K_e w, T = K_t i (SI units). */
typedef struct {
    fc_armature_mode_t mode;
    fc_real_t inductance;      /**< L [H], > 0 */
    fc_real_t resistance;      /**< R [Ohm], >= 0 */
    fc_real_t torque_constant; /**< K_t [N·m/A], > 0 */
    fc_real_t emf_constant;    /**< K_e [V·s/rad], >= 0 (= K_t in SI for a DC motor) */
    fc_real_t voltage_limit;   /**< V_max [V], > 0 (INFINITY = none) */
    fc_real_t current_kp;      /**< drive current PI proportional gain [V/A], >= 0 (CURRENT_PI) */
    fc_real_t current_ki;      /**< drive current PI integral gain [V/(A·s)], >= 0 (CURRENT_PI) */
} fc_armature_config_t;

typedef struct {
    fc_real_t inertia;          /**< J [kg·m²], > 0; paper eq. (13): 0.0143 */
    fc_real_t damping;          /**< B [N·m·s/rad], >= 0; paper eq. (13): 0.9385 */
    fc_real_t torque_limit;     /**< actuator saturation T_max [N·m], > 0 (INFINITY = none) */
    int32_t substeps;           /**< RK4 steps per control period, 1..FC_MAX_SUBSTEPS */
    fc_real_t initial_velocity; /**< w(0) [rad/s] */
    fc_friction_config_t friction;
    fc_real_t torque_lag;          /**< tau [s] of a first-order torque (current-loop) lag, >= 0; 0 = none */
    int32_t delay;                 /**< transport delay [control periods], 0..FC_MAX_DELAY */
    fc_armature_config_t armature; /**< mode FC_ARMATURE_OFF = no circuit (excludes torque_lag > 0) */
} fc_plant_config_t;

/** Plant state. Fields are read-only for users; change them through the API. */
typedef struct {
    fc_plant_config_t cfg;
    fc_real_t velocity;                 /**< w [rad/s] */
    fc_real_t position;                 /**< theta [rad] */
    fc_real_t bristle;                  /**< z [rad] of LuGre/Dahl */
    int32_t stuck;                      /**< 1 while a stiction model holds the shaft at rest */
    fc_real_t friction_torque;          /**< T_f at the end of the last step [N·m] */
    fc_real_t applied_torque;           /**< the saturated command that reached the actuator in the last step, after
                                             the delay [N·m] ([V] in FC_ARMATURE_VOLTAGE) */
    fc_real_t shaft_torque;             /**< T on the shaft at the end of the last step [N·m] (= applied_torque
                                             for the ideal actuator) */
    fc_real_t current;                  /**< armature current i [A] */
    fc_real_t current_integral;         /**< the drive's current-PI integral state [V] */
    uint32_t faults;                    /**< FC_PLANT_FAULT_* bits, sticky until reset */
    int32_t fault_signal;               /**< FC_PLANT_SIGNAL_* of the state that diverged */
    int32_t delay_head;                 /**< next slot of delay_line */
    fc_real_t delay_line[FC_MAX_DELAY]; /**< commands in flight, oldest at delay_head */
    /* fast-path data, derived from cfg at init */
    fc_real_t linear_speed[2]; /**< |w| from which friction is affine, for w > 0 [0] and w < 0 [1]; < 0: never */
    fc_real_t cached_dt;       /**< the period the decay factors below are for [s] */
    fc_real_t decay[2];        /**< e = exp(-k dt / J) per direction, k = B + F_v */
    fc_real_t inv_k[2];        /**< 1/k (0 when k = 0) */
    fc_real_t lag[2];          /**< (J/k)(1 - e), the position gain of the transient */
    fc_real_t inv_inertia;     /**< 1/J */
    int32_t gaussian_stribeck; /**< 1: Stribeck/asymmetric with delta = 2 on both sides (inlined curve) */
    fc_real_t curve[2][4];     /**< per direction: F_c, F_s - F_c, 1/w_s, F_v of that curve */
    int32_t has_actuator;      /**< 1: torque lag or armature (the general integrator) */
    int32_t general; /**< 1: not the paper's fixed-sub-step ideal path (actuator, or LuGre/Dahl sub-steps by speed) */
    fc_real_t command_limit;          /**< torque_limit, or voltage_limit in FC_ARMATURE_VOLTAGE */
    fc_real_t stiff_rate;             /**< speed-independent bound of the fastest mode [1/s] */
    fc_real_t stiff_rate_per_speed;   /**< its growth with |w| (sliding bristles) [1/rad] */
    fc_real_t lag_decay;              /**< exp(-cached_dt/tau) */
    fc_real_t lag_h, lag_eh2, lag_eh; /**< a sub-step h and exp(-h/2tau), exp(-h/tau) */
    int32_t cached_substeps;          /**< RK4 sub-steps for cached_dt (speed-independent part) */
} fc_plant_t;

/** Paper preset: J = 0.0143, B = 0.9385, T_max = 10 N·m, 10 sub-steps, no friction,
 *  ideal actuator (no lag, no delay; armature off, with values ready to switch on:
 *  L = 2 mH, R = 1 Ohm, K_t = K_e = 0.5, V_max = 48 V, and a current PI tuned by
 *  pole-zero cancellation for a 500 Hz loop: kp = 2 pi 500 L = 6.283 V/A,
 *  ki = 2 pi 500 R = 3141.6 V/(A·s), i.e. a 0.32 ms current-loop lag). */
fc_plant_config_t fc_plant_default_config(void);

/**
 * Checks `cfg` (the friction and the actuator included); on an error names the member in
 * `field`, e.g. "friction.positive.coulomb" (fc_types.h, "validator reports"; field may be NULL).
 * @return FC_OK, FC_ERR_NULL, FC_ERR_NONFINITE, FC_ERR_INERTIA, FC_ERR_DAMPING,
 *         FC_ERR_LIMIT, FC_ERR_SUBSTEPS, FC_ERR_ACTUATOR or a friction error.
 */
fc_status_t fc_plant_validate(const fc_plant_config_t *cfg, const char **field);

/**
 * fc_plant_validate, then the test of fc_plant_check_period at control period `dt` [s] without
 * a plant: FC_ERR_PERIOD (dt not finite and > 0; `field` NULL) or FC_ERR_STIFF, `field` naming the
 * member whose term dominates the stiffness bound ("friction.stiffness", "friction.tanh_velocity",
 * "armature.inductance"), or NULL when it is the damping over the inertia: then dt is too long.
 */
fc_status_t fc_plant_validate_period(const fc_plant_config_t *cfg, fc_real_t dt, const char **field);

/**
 * fc_plant_validate, then copies `cfg` and puts the plant at rest at w(0).
 * @return as fc_plant_validate.
 */
fc_status_t fc_plant_init(fc_plant_t *plant, const fc_plant_config_t *cfg);

/**
 * Whether the plant can be integrated stably at control period `dt` [s] (see
 * "Stiffness" above; fc_sim_init calls it with the controller's period).
 * @return FC_OK, FC_ERR_PERIOD (dt not finite and > 0) or FC_ERR_STIFF.
 */
fc_status_t fc_plant_check_period(const fc_plant_t *plant, fc_real_t dt);

/** Back to the initial state (w(0), theta = 0, z = 0, i = 0, delay line empty, faults cleared). */
void fc_plant_reset(fc_plant_t *plant);

/**
 * Advances the plant by `dt` [s] under command T (a torque saturated to +-T_max,
 * or a voltage saturated to +-V_max in FC_ARMATURE_VOLTAGE; a non-finite T is
 * taken as 0) and load T_d, the command acting after `delay` periods.
 * @return the command that reached the actuator (= applied_torque).
 */
fc_real_t fc_plant_step(fc_plant_t *plant, fc_real_t torque, fc_real_t load, fc_real_t dt);

/**
 * Friction torque the plant would produce right now at its true state when the
 * net applied torque is u = T - T_d [N·m]: the kinetic/dynamic value when moving,
 * and at rest the static value that balances u (clipped to the breakaway level).
 * Used by the oracle compensator and for logging.
 */
fc_real_t fc_plant_friction_now(const fc_plant_t *plant, fc_real_t net_torque);

/**
 * The compensation an exact friction canceller adds right now (the T2 of the oracle
 * controller, which the simulation loop passes to fc_controller_step_ff): the friction at
 * the plant's true state, fc_plant_friction_now(plant, pi_torque). At rest under a model
 * with stiction the friction is set-valued; exact cancellation then means the breakaway
 * level in the direction the PI part `pi_torque` pushes (0 when it is 0).
 */
fc_real_t fc_plant_oracle_friction(const fc_plant_t *plant, fc_real_t pi_torque);

#ifdef __cplusplus
}
#endif

#endif /* FC_PLANT_H */
