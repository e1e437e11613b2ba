/**
 * @file fc_plant.h
 * @brief The DC motor of eq. (1): @f$J\dot w = -B w + T - T_f - T_d@f$, @f$\dot\theta = w@f$.
 *
 * The torque T and the load T_d are held constant over each call of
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
 */
#ifndef FC_PLANT_H
#define FC_PLANT_H

#include "fc_friction.h"

typedef struct {
    fc_real_t inertia;         /**< J [kg·m²], > 0; paper eq. (13): 0.0143 */
    fc_real_t damping;         /**< B [N·m·s/rad], >= 0; paper eq. (13): 0.9385 */
    fc_real_t torque_limit;    /**< actuator saturation T_max [N·m], > 0 (INFINITY = none) */
    int32_t substeps;          /**< RK4 steps per control period, 1..FC_MAX_SUBSTEPS */
    fc_real_t initial_velocity;/**< w(0) [rad/s] */
    fc_friction_config_t friction;
} fc_plant_config_t;

/** Plant state. Fields are read-only for users; change them through the API. */
typedef struct {
    fc_plant_config_t cfg;
    fc_real_t velocity;        /**< w [rad/s] */
    fc_real_t position;        /**< theta [rad] */
    fc_real_t bristle;         /**< z [rad] of LuGre/Dahl */
    int32_t stuck;             /**< 1 while a stiction model holds the shaft at rest */
    fc_real_t friction_torque; /**< T_f at the end of the last step [N·m] */
    fc_real_t applied_torque;  /**< saturated T of the last step [N·m] */
    /* fast-path data, derived from cfg at init */
    fc_real_t linear_speed[2]; /**< |w| from which friction is affine, for w > 0 [0] and w < 0 [1]; < 0: never */
    fc_real_t cached_dt;       /**< the period the decay factors below are for [s] */
    fc_real_t decay[2];        /**< e = exp(-k dt / J) per direction, k = B + F_v */
    fc_real_t inv_k[2];        /**< 1/k (0 when k = 0) */
    fc_real_t lag[2];          /**< (J/k)(1 - e), the position gain of the transient */
    fc_real_t inv_inertia;     /**< 1/J */
    int32_t gaussian_stribeck; /**< 1: Stribeck/asymmetric with delta = 2 on both sides (inlined curve) */
    fc_real_t curve[2][4];     /**< per direction: F_c, F_s - F_c, 1/w_s, F_v of that curve */
} fc_plant_t;

/** Paper preset: J = 0.0143, B = 0.9385, T_max = 10 N·m, 10 sub-steps, no friction. */
fc_plant_config_t fc_plant_default_config(void);

/**
 * Validates `cfg`, copies it and puts the plant at rest at w(0).
 * @return FC_OK, FC_ERR_NULL, FC_ERR_NONFINITE, FC_ERR_INERTIA, FC_ERR_DAMPING,
 *         FC_ERR_LIMIT, FC_ERR_SUBSTEPS or a friction error.
 */
fc_status_t fc_plant_init(fc_plant_t *plant, const fc_plant_config_t *cfg);

/** Back to the initial state (w(0), theta = 0, z = 0). */
void fc_plant_reset(fc_plant_t *plant);

/**
 * Advances the plant by `dt` [s] under torque T (saturated to +-T_max; a
 * non-finite T is applied as 0) and load T_d.
 * @return the torque actually applied [N·m].
 */
fc_real_t fc_plant_step(fc_plant_t *plant, fc_real_t torque, fc_real_t load, fc_real_t dt);

/**
 * Friction torque the plant would produce right now at its true state when the
 * net applied torque is u = T - T_d [N·m]: the kinetic/dynamic value when moving,
 * and at rest the static value that balances u (clipped to the breakaway level).
 * Used by the oracle compensator and for logging.
 */
fc_real_t fc_plant_friction_now(const fc_plant_t *plant, fc_real_t net_torque);

#endif /* FC_PLANT_H */
